//! The luminance estimators a map or camera can run (docs/method.md §3), each
//! with its block in the map's tally (tally/layout.rs `map`) and its name in
//! the outputs. Which ones run is the plan's rule (`plan::map_geometry`).

use crate::geometry::aabox::{AaBox, BoxFace};

/// One luminance estimator. The discriminant is its block in the layout;
/// outputs name it in lower case (`name`).
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum Estimator {
    /// Point–point: deposits at forward collisions (eq. 3).
    Point = 0,
    /// Point–beam: deposits along forward segments (eq. 4).
    Beam = 1,
    /// Forward-only: escapes through the map's face within a cone.
    Forward = 2,
    /// Column: forward collisions joined to the map face along the specular
    /// chain toward the observer (kernel-free, tally/scorers/column.rs).
    Column = 3,
    /// Ray: forward collisions within R of the observer's rays, the ray as
    /// the query (eq. 3b, tally/ray_queries.rs).
    Ray = 4,
}

impl Estimator {
    /// Every estimator, in layout order.
    pub const ALL: [Estimator; 5] = [
        Estimator::Point,
        Estimator::Beam,
        Estimator::Forward,
        Estimator::Column,
        Estimator::Ray,
    ];

    /// Its block among a map's estimator blocks.
    #[inline]
    pub fn slot(self) -> usize {
        self as usize
    }

    /// Its name in file names, CSV columns and summary.json.
    pub fn name(self) -> &'static str {
        match self {
            Estimator::Point => "point",
            Estimator::Beam => "beam",
            Estimator::Forward => "forward",
            Estimator::Column => "column",
            Estimator::Ray => "ray",
        }
    }
}

/// The forward-only estimator's acceptance cone about a map's view direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cone {
    /// cos of the half-angle.
    pub cos_half: f64,
    /// Its solid angle 2π(1 − cos), sr.
    pub omega_sr: f64,
    /// The half-angle as given, degrees.
    pub half_angle_deg: f64,
}

impl Cone {
    pub fn from_half_angle_deg(deg: f64) -> Cone {
        let cos_half = deg.to_radians().cos();
        Cone {
            cos_half,
            omega_sr: 2.0 * std::f64::consts::PI * (1.0 - cos_half),
            half_angle_deg: deg,
        }
    }
}

/// The estimators one map or camera runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EstimatorSet {
    pub point: bool,
    pub beam: bool,
    /// Ray queries (eq. 3b): only where every medium the observer's rays
    /// can meet fills a box holding no other body (`Scene::ray_unfit`).
    pub ray: bool,
    /// The forward-only estimate and its cone (face maps only).
    pub forward: Option<Cone>,
    /// The column estimator and what it needs of the scene (face maps of a
    /// box with a medium only).
    pub column: Option<ColumnView>,
}

impl EstimatorSet {
    pub fn runs(&self, e: Estimator) -> bool {
        match e {
            Estimator::Point => self.point,
            Estimator::Beam => self.beam,
            Estimator::Forward => self.forward.is_some(),
            Estimator::Column => self.column.is_some(),
            Estimator::Ray => self.ray,
        }
    }

    /// Those that run, in layout order.
    pub fn running(&self) -> impl Iterator<Item = Estimator> + '_ {
        Estimator::ALL.into_iter().filter(|e| self.runs(*e))
    }

    /// Whether the backward pass must leave query points for this observer.
    pub fn needs_queries(&self) -> bool {
        self.point || self.beam || self.ray
    }

    /// The estimator whose map the uniformity figures use: the column
    /// estimator when it runs (no kernel, no bias), else the ray estimator
    /// (no smoothing along the view), else point–beam, else point–point,
    /// else the forward-only estimate.
    pub fn primary(&self) -> Estimator {
        if self.column.is_some() {
            Estimator::Column
        } else if self.ray {
            Estimator::Ray
        } else if self.beam {
            Estimator::Beam
        } else if self.point {
            Estimator::Point
        } else {
            Estimator::Forward
        }
    }
}

/// What the column estimator of one map needs of the scene (plan::column_view).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ColumnView {
    pub bx: AaBox,
    /// The map's face.
    pub face: BoxFace,
    /// Global id of the box's face 0 (its finishes: `face_base + local`).
    pub face_base: u32,
    /// The box's region (its medium and index) and the region around it.
    pub region: u32,
    pub outside: u32,
    pub medium: usize,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slots_are_the_layout_order_and_the_cone_is_a_cap() {
        for (i, e) in Estimator::ALL.iter().enumerate() {
            assert_eq!(e.slot(), i);
        }
        // A 90° half-angle is the hemisphere, 2π sr.
        let c = Cone::from_half_angle_deg(90.0);
        assert!((c.omega_sr - 2.0 * std::f64::consts::PI).abs() < 1e-12);
        let set = EstimatorSet {
            point: true,
            beam: false,
            ray: false,
            forward: Some(c),
            column: None,
        };
        assert_eq!(set.primary(), Estimator::Point);
        assert_eq!(
            set.running().collect::<Vec<_>>(),
            vec![Estimator::Point, Estimator::Forward]
        );
    }
}
