//! Illuminance maps (docs/method.md §3, "Illuminance"): the flux of forward
//! rays arriving at a rectangle, per cell, over the cell's area — the
//! surface-crossing (current) tally of transport codes, kernel-free:
//!
//!   E_cell = (1/A_cell) Σ_j Φ_j  over the rays j arriving in the cell,
//!
//! in W/m² (irradiance) and lm/m² = lx (illuminance), with X and Z beside
//! for colour. On a box face a ray counts when it meets the face from
//! outside the body (before Fresnel, mirror or absorption: all the light
//! that arrives); on a free rectangle when its path crosses the rectangle
//! travelling against the normal (onto the lit side).

use glam::DVec3;

use crate::device::IlluminanceMapDef;

#[derive(Clone, Debug)]
pub struct IlluminanceTarget {
    pub name: String,
    pub origin: DVec3,
    /// Unit axes and extent (mm) of the rectangle.
    pub u_hat: DVec3,
    pub v_hat: DVec3,
    pub size: [f64; 2],
    /// Unit normal of the lit side.
    pub normal: DVec3,
    /// Global face id where the rectangle is a box face (None: free).
    pub face: Option<u32>,
    /// Where it lies, for the outputs: the face's name, or "rectangle".
    pub surface: String,
    pub cells: [usize; 2],
}

impl IlluminanceTarget {
    /// `face`: the global id of the box face the map lies on, if it does,
    /// and `surface` its name ("rectangle" for a free one).
    pub fn new(def: &IlluminanceMapDef, face: Option<u32>, surface: String) -> IlluminanceTarget {
        let size = [def.u.length(), def.v.length()];
        IlluminanceTarget {
            name: def.name.clone(),
            origin: def.origin,
            u_hat: def.u / size[0],
            v_hat: def.v / size[1],
            size,
            normal: def.normal,
            face,
            surface,
            cells: def.cells,
        }
    }

    pub fn n_cells(&self) -> usize {
        self.cells[0] * self.cells[1]
    }

    /// Area of one cell, mm².
    pub fn cell_area(&self) -> f64 {
        self.size[0] * self.size[1] / self.n_cells() as f64
    }

    /// The cell (j·nu + i) holding a point of the rectangle's plane, if any.
    #[inline]
    pub fn cell_at(&self, p: DVec3) -> Option<usize> {
        let d = p - self.origin;
        let (s, t) = (
            d.dot(self.u_hat) / self.size[0],
            d.dot(self.v_hat) / self.size[1],
        );
        if !(0.0..1.0).contains(&s) || !(0.0..1.0).contains(&t) {
            return None;
        }
        let [nu, nv] = self.cells;
        let i = ((s * nu as f64) as usize).min(nu - 1);
        let j = ((t * nv as f64) as usize).min(nv - 1);
        Some(j * nu + i)
    }

    /// The cell where the path pos + s·dir, s ∈ (0, len], crosses a free
    /// rectangle onto its lit side (dir·normal < 0).
    #[inline]
    pub fn crossing(&self, pos: DVec3, dir: DVec3, len: f64) -> Option<usize> {
        let cos = dir.dot(self.normal);
        if cos >= 0.0 || cos.is_nan() {
            return None;
        }
        let s = (self.origin - pos).dot(self.normal) / cos;
        if !(s > 0.0 && s <= len) {
            return None;
        }
        self.cell_at(pos + s * dir)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn target() -> IlluminanceTarget {
        IlluminanceTarget {
            name: "t".into(),
            origin: DVec3::new(-10.0, -5.0, 0.0),
            u_hat: DVec3::X,
            v_hat: DVec3::Y,
            size: [20.0, 10.0],
            normal: DVec3::Z,
            face: None,
            surface: "rectangle".into(),
            cells: [4, 2],
        }
    }

    #[test]
    fn rays_cross_onto_the_lit_side_only() {
        let t = target();
        // Down through (1, 2, 0): cell i = 2 (x ∈ [0, 5)), j = 1.
        let down = DVec3::new(0.0, 0.0, -1.0);
        assert_eq!(t.crossing(DVec3::new(1.0, 2.0, 3.0), down, 10.0), Some(6));
        // Too short, or travelling up (from the unlit side): no crossing.
        assert_eq!(t.crossing(DVec3::new(1.0, 2.0, 3.0), down, 2.9), None);
        assert_eq!(t.crossing(DVec3::new(1.0, 2.0, -3.0), -down, 10.0), None);
        // Outside the rectangle.
        assert_eq!(t.crossing(DVec3::new(11.0, 2.0, 3.0), down, 10.0), None);
        // An infinite path (an escape) crosses too.
        assert_eq!(
            t.crossing(DVec3::new(-9.0, -4.0, 1.0), down, f64::INFINITY),
            Some(0)
        );
        assert!((t.cell_area() - 25.0).abs() < 1e-12);
    }
}
