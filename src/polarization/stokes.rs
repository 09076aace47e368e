//! A Stokes vector with its reference frame (see mod.rs for the conventions).

use glam::DVec3;

use super::PlaneMueller;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stokes {
    /// (I, Q, U, V), normalized to I = 1 by the tracer.
    pub s: [f64; 4],
    /// e∥ of the frame (unit, ⊥ to the ray direction).
    pub par: DVec3,
}

/// A unit vector ⊥ d, preferring the projection of `hint`.
pub fn perpendicular(d: DVec3, hint: DVec3) -> DVec3 {
    let p = hint - hint.dot(d) * d;
    if p.length_squared() > 1e-12 {
        return p.normalize();
    }
    crate::geometry::Frame::from_normal(d).s
}

impl Stokes {
    pub fn unpolarized(d: DVec3) -> Stokes {
        Stokes {
            s: [1.0, 0.0, 0.0, 0.0],
            par: crate::geometry::Frame::from_normal(d).s,
        }
    }

    /// e⊥ = e∥ × d.
    #[inline]
    pub fn perp(&self, d: DVec3) -> DVec3 {
        self.par.cross(d)
    }

    /// Degree of polarization √(Q²+U²+V²)/I.
    pub fn dop(&self) -> f64 {
        (self.s[1].powi(2) + self.s[2].powi(2) + self.s[3].powi(2)).sqrt() / self.s[0]
    }

    /// Degree of linear polarization √(Q²+U²)/I.
    pub fn dolp(&self) -> f64 {
        (self.s[1].powi(2) + self.s[2].powi(2)).sqrt() / self.s[0]
    }

    /// Refer to a new e∥ (⊥ d): BH eq. 2.87 with cos φ = par·new, sin φ = perp·new.
    #[inline]
    pub fn rotate_to(&mut self, new_par: DVec3, d: DVec3) {
        let c = self.par.dot(new_par);
        let s = self.perp(d).dot(new_par);
        // cos 2φ and sin 2φ without trigonometry (the pair is normalized first).
        let r2 = c * c + s * s;
        if r2 > 0.0 {
            let (c2, s2) = ((c * c - s * s) / r2, 2.0 * c * s / r2);
            let (q, u) = (self.s[1], self.s[2]);
            self.s[1] = c2 * q + s2 * u;
            self.s[2] = -s2 * q + c2 * u;
        }
        self.par = new_par;
    }

    /// Apply a plane interaction already referred to its plane, then move the
    /// frame to `new_par`; keeps I = 1 and returns the intensity factor.
    #[inline]
    pub fn apply(&mut self, m: &PlaneMueller, new_par: DVec3) -> f64 {
        let out = m.apply(self.s);
        let i = out[0];
        if i > 0.0 {
            self.s = [1.0, out[1] / i, out[2] / i, out[3] / i];
        } else {
            self.s = [1.0, 0.0, 0.0, 0.0];
        }
        // Rounding can push the degree of polarization a hair above 1.
        let p2 = self.s[1] * self.s[1] + self.s[2] * self.s[2] + self.s[3] * self.s[3];
        if p2 > 1.0 {
            let k = 1.0 / p2.sqrt();
            for c in &mut self.s[1..] {
                *c *= k;
            }
        }
        self.par = new_par;
        i
    }

    /// Fraction of I passed by an ideal linear analyser with transmission axis
    /// `axis` (projected ⊥ d): Malus, (1 + Q')/2 with Q' referred to the axis.
    pub fn analyser_pass(&self, axis: DVec3, d: DVec3) -> f64 {
        let mut t = *self;
        t.rotate_to(perpendicular(d, axis), d);
        0.5 * (t.s[0] + t.s[1])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn malus_law() {
        let d = DVec3::Z;
        let st = Stokes {
            s: [1.0, 1.0, 0.0, 0.0],
            par: DVec3::X,
        };
        for deg in [0.0f64, 30.0, 45.0, 60.0, 90.0, 135.0] {
            let a = deg.to_radians();
            let axis = DVec3::new(a.cos(), a.sin(), 0.0);
            assert!(
                (st.analyser_pass(axis, d) - a.cos().powi(2)).abs() < 1e-14,
                "{deg}°"
            );
        }
    }

    #[test]
    fn rotation_is_a_frame_change_not_a_physical_change() {
        let d = DVec3::new(0.3, -0.2, 0.9).normalize();
        let par = perpendicular(d, DVec3::X);
        let mut st = Stokes {
            s: [1.0, 0.3, -0.5, 0.4],
            par,
        };
        let before: Vec<f64> = (0..8)
            .map(|k| st.analyser_pass(DVec3::new((k as f64).cos(), (k as f64).sin(), 0.1), d))
            .collect();
        st.rotate_to(perpendicular(d, DVec3::new(0.2, 1.0, 0.0)), d);
        let after: Vec<f64> = (0..8)
            .map(|k| st.analyser_pass(DVec3::new((k as f64).cos(), (k as f64).sin(), 0.1), d))
            .collect();
        for (a, b) in before.iter().zip(&after) {
            assert!((a - b).abs() < 1e-13);
        }
        assert!((st.dop() - (0.09f64 + 0.25 + 0.16).sqrt()).abs() < 1e-13);
    }
}
