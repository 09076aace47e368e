//! Device errors: one message naming the file, the JSON path (or line and
//! column) of the culprit, and what is wrong.

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}: {location}: {message}")]
pub struct DeviceError {
    pub file: String,
    /// A JSON path such as `bodies[1].medium`, or `line 3 column 7`.
    pub location: String,
    pub message: String,
}
