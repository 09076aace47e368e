//! A luminance map's or camera's estimator as the device file names it
//! (`forward` and `column`: face maps only) — one type for the file and the
//! validated device.

/// Which volume estimators a luminance map runs (docs/method.md §3, eqs. 3–4).
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum EstimatorChoice {
    Auto,
    Point,
    Beam,
    Both,
    /// The forward-only cone estimate alone: no backward pass for this map.
    Forward,
    /// The column estimator (kernel-free, face maps of a box with a medium):
    /// no backward pass for this map.
    Column,
    /// The observer's rays as queries (eq. 3b): where every medium its rays
    /// meet fills a box holding no other body.
    Ray,
}
