//! Shapes, rectangles and axes as a device file writes them.
//! Nothing here is checked beyond types (device/validate/).

use schemars::JsonSchema;
use serde::Deserialize;

pub type Vec3 = [f64; 3];

#[derive(Debug, Deserialize, JsonSchema)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum RawShape {
    Box {
        center: Vec3,
        size: Vec3,
    },
    Mesh {
        file: String,
        #[serde(default)]
        scale: Option<f64>,
        #[serde(default)]
        translate: Option<Vec3>,
    },
}

/// The closed choices of the device file, as serde enums: the schema lists
/// their values, and a wrong one is refused by the parser naming the field.
///
/// A free rectangle: centre, size along u and v (mm), the normal of its lit
/// side, and its first axis (default: x, or y where the normal is along x,
/// projected into the plane).
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawRectangle {
    pub center: Vec3,
    pub size: [f64; 2],
    pub normal: Vec3,
    #[serde(default)]
    pub u_axis: Option<Vec3>,
}

/// A world axis (a concentration profile's).
#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum RawWorldAxis {
    X,
    Y,
    Z,
}

/// One of a box face's two axes (a coverage table along one of them).
#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum RawFaceAxis {
    U,
    V,
}
