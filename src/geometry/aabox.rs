//! Axis-aligned box with six addressable faces (+x, −x, +y, −y, +z, −z).
//! Exit from inside picks each axis's plane by the sign of the direction, so
//! a ray leaving a face can never re-hit it: no offset epsilon is needed.

use glam::DVec3;

use super::rounding::rounding_bound;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BoxFace {
    PosX = 0,
    NegX = 1,
    PosY = 2,
    NegY = 3,
    PosZ = 4,
    NegZ = 5,
}

impl BoxFace {
    pub const ALL: [BoxFace; 6] = [
        BoxFace::PosX,
        BoxFace::NegX,
        BoxFace::PosY,
        BoxFace::NegY,
        BoxFace::PosZ,
        BoxFace::NegZ,
    ];
    pub const NAMES: [&'static str; 6] = ["+x", "-x", "+y", "-y", "+z", "-z"];

    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }

    pub fn from_name(s: &str) -> Option<BoxFace> {
        Self::NAMES
            .iter()
            .position(|&n| n == s)
            .map(|i| Self::ALL[i])
    }

    #[inline]
    fn from_axis(axis: usize, positive: bool) -> BoxFace {
        Self::ALL[2 * axis + usize::from(!positive)]
    }

    /// Outward unit normal.
    #[inline]
    pub fn normal(self) -> DVec3 {
        match self {
            BoxFace::PosX => DVec3::X,
            BoxFace::NegX => DVec3::NEG_X,
            BoxFace::PosY => DVec3::Y,
            BoxFace::NegY => DVec3::NEG_Y,
            BoxFace::PosZ => DVec3::Z,
            BoxFace::NegZ => DVec3::NEG_Z,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AaBox {
    pub min: DVec3,
    pub max: DVec3,
}

impl AaBox {
    /// The two axes across a face whose normal is along `axis`, in x, y, z
    /// order (a face's u and v, `face_frame`).
    pub fn tangent_axes(axis: usize) -> [usize; 2] {
        match axis {
            0 => [1, 2],
            1 => [0, 2],
            _ => [0, 1],
        }
    }

    /// The rectangle of face `local` (BoxFace order: ±x, ±y, ±z) as origin +
    /// s·u + t·v, s, t ∈ [0, 1]: u and v run along the two other box axes in
    /// x, y, z order (the axes of luminance maps and dot patterns).
    pub fn face_frame(&self, local: usize) -> (DVec3, DVec3, DVec3) {
        let axis_n = local / 2;
        let [a0, a1] = AaBox::tangent_axes(axis_n);
        let size = self.size();
        let mut origin = self.min;
        // BoxFace order puts + before −: even local ids are the max side.
        let plus = crate::geometry::BoxFace::ALL[local].normal()[axis_n] > 0.0;
        origin[axis_n] = if plus {
            self.max[axis_n]
        } else {
            self.min[axis_n]
        };
        let mut u = DVec3::ZERO;
        u[a0] = size[a0];
        let mut v = DVec3::ZERO;
        v[a1] = size[a1];
        (origin, u, v)
    }

    pub fn from_center_size(center: DVec3, size: DVec3) -> AaBox {
        AaBox {
            min: center - 0.5 * size,
            max: center + 0.5 * size,
        }
    }

    pub fn size(&self) -> DVec3 {
        self.max - self.min
    }

    pub fn volume(&self) -> f64 {
        let s = self.size();
        s.x * s.y * s.z
    }

    /// Distance from p to the box (0 inside).
    pub fn distance(&self, p: DVec3) -> f64 {
        (self.min - p).max(p - self.max).max(DVec3::ZERO).length()
    }

    pub fn contains(&self, p: DVec3) -> bool {
        p.cmpge(self.min).all() && p.cmple(self.max).all()
    }

    pub fn contains_box(&self, other: &AaBox) -> bool {
        self.contains(other.min) && self.contains(other.max)
    }

    /// Intersection volume > 0 (touching faces do not count).
    pub fn overlaps(&self, other: &AaBox) -> bool {
        self.min.cmplt(other.max).all() && other.min.cmplt(self.max).all()
    }

    fn scale(&self, o: DVec3) -> f64 {
        o.abs()
            .max_element()
            .max(self.min.abs().max_element())
            .max(self.max.abs().max_element())
    }

    /// Distance to the exit face of a ray that is inside (|d| = 1).
    #[inline]
    pub fn exit(&self, o: DVec3, d: DVec3) -> (f64, BoxFace) {
        let mut best = (f64::INFINITY, BoxFace::PosZ);
        for a in 0..3 {
            let da = d[a];
            if da > 0.0 {
                let t = (self.max[a] - o[a]) / da;
                if t < best.0 {
                    best = (t, BoxFace::from_axis(a, true));
                }
            } else if da < 0.0 {
                let t = (self.min[a] - o[a]) / da;
                if t < best.0 {
                    best = (t, BoxFace::from_axis(a, false));
                }
            }
        }
        (best.0.max(0.0), best.1)
    }

    /// First entry of a ray from outside, within a rounding tolerance so that
    /// a ray starting on the face of a touching neighbour still enters.
    #[inline]
    pub fn entry(&self, o: DVec3, d: DVec3) -> Option<(f64, BoxFace)> {
        let tol = rounding_bound(self.scale(o));
        let mut t_near = f64::NEG_INFINITY;
        let mut face = BoxFace::PosZ;
        let mut t_far = f64::INFINITY;
        for a in 0..3 {
            let da = d[a];
            if da == 0.0 {
                if o[a] < self.min[a] - tol || o[a] > self.max[a] + tol {
                    return None;
                }
                continue;
            }
            let inv = 1.0 / da;
            let (t0, t1) = ((self.min[a] - o[a]) * inv, (self.max[a] - o[a]) * inv);
            let (near, far, near_face) = if da > 0.0 {
                (t0, t1, BoxFace::from_axis(a, false))
            } else {
                (t1, t0, BoxFace::from_axis(a, true))
            };
            if near > t_near {
                t_near = near;
                face = near_face;
            }
            t_far = t_far.min(far);
        }
        if t_near > t_far || t_far < 0.0 || t_near < -tol || !t_near.is_finite() {
            return None;
        }
        Some((t_near.max(0.0), face))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit() -> AaBox {
        AaBox {
            min: DVec3::ZERO,
            max: DVec3::ONE,
        }
    }

    #[test]
    fn exit_and_entry_find_the_right_faces() {
        let b = unit();
        let (t, f) = b.exit(DVec3::splat(0.5), DVec3::Z);
        assert_eq!((t, f), (0.5, BoxFace::PosZ));
        let (t, f) = b.entry(DVec3::new(0.5, 0.5, 3.0), -DVec3::Z).unwrap();
        assert_eq!((t, f), (2.0, BoxFace::PosZ));
        assert!(b.entry(DVec3::new(2.0, 0.5, 3.0), -DVec3::Z).is_none());
        assert!(b.entry(DVec3::new(0.5, 0.5, 3.0), DVec3::Z).is_none());
    }

    #[test]
    fn ray_starting_on_a_face_or_corner_exits_without_rehitting_it() {
        let b = unit();
        // On the +z face, reflected downward: exits through −z, not +z.
        let (t, f) = b.exit(DVec3::new(0.3, 0.1, 1.0), DVec3::new(0.0, 0.6, -0.8));
        assert_eq!(f, BoxFace::NegZ);
        assert!((t - 1.25).abs() < 1e-12);
        // Exactly at a corner, heading inward along the diagonal.
        let d = DVec3::new(-1.0, -1.0, -1.0).normalize();
        let (t, _) = b.exit(DVec3::ONE, d);
        assert!((t - 3f64.sqrt()).abs() < 1e-12);
        // Grazing along a face plane from outside: enters within tolerance.
        assert!(b.entry(DVec3::new(-1.0, 0.5, 1.0), DVec3::X).is_some());
    }

    #[test]
    fn far_from_origin_and_tiny() {
        let b = AaBox::from_center_size(DVec3::splat(1e4), DVec3::splat(1e-3));
        let o = DVec3::new(1e4, 1e4, 1e4 + 1.0);
        let (t, f) = b.entry(o, -DVec3::Z).unwrap();
        assert_eq!(f, BoxFace::PosZ);
        assert!((t - (1.0 - 0.5e-3)).abs() < 1e-9);
    }
}
