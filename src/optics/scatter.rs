//! The scattering finishes, one dispatch point: the ABg model (abg.rs) and
//! a measured BRDF table (bsdf_table.rs). Both are opaque reflectors that
//! keep TIS(θ_in) + specular of the light arriving along d, send the
//! specular part as a mirror and scatter the rest into their lobe; both are
//! reciprocal, so the backward pass samples them as the forward one does.

use glam::DVec3;

use super::abg::Abg;
use super::bsdf_table::BsdfTable;
use crate::sampling::Rng;

#[derive(Clone, Debug)]
pub enum Scatter {
    Abg(Abg),
    Table(BsdfTable),
}

impl Scatter {
    /// The fraction kept (reflected) of a ray arriving along `d` at a face of
    /// normal `n`: the scatter's TIS there plus the specular part.
    #[inline]
    pub fn kept(&self, d: DVec3, n: DVec3) -> f64 {
        match self {
            Scatter::Abg(m) => m.tis_along(d, n) + m.specular,
            Scatter::Table(t) => t.tis_along(d, n),
        }
    }

    /// The mirror-reflected fraction besides the scatter.
    #[inline]
    pub fn specular(&self) -> f64 {
        match self {
            Scatter::Abg(m) => m.specular,
            Scatter::Table(_) => 0.0,
        }
    }

    /// A scattered direction (`n` on the arriving side), None if none drawn.
    #[inline]
    pub fn scatter(&self, d: DVec3, n: DVec3, rng: &mut Rng) -> Option<DVec3> {
        match self {
            Scatter::Abg(m) => m.scatter(d, n, rng),
            Scatter::Table(t) => t.scatter(d, n, rng),
        }
    }

    pub fn describe(&self) -> String {
        match self {
            Scatter::Abg(m) => m.describe(),
            Scatter::Table(t) => t.describe(),
        }
    }
}
