//! Mueller matrices of plane interactions (see mod.rs for the conventions).

use num_complex::Complex64 as C;

/// The block-diagonal Mueller matrix of an interaction in a plane:
/// [[m11, m12, 0, 0], [m12, m11, 0, 0], [0, 0, m33, m34], [0, 0, −m34, m33]].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlaneMueller {
    pub m11: f64,
    pub m12: f64,
    pub m33: f64,
    pub m34: f64,
}

impl PlaneMueller {
    /// An ideal mirror in its plane of incidence (r_p = 1, r_s = −1).
    pub const MIRROR: PlaneMueller = PlaneMueller {
        m11: 1.0,
        m12: 0.0,
        m33: -1.0,
        m34: 0.0,
    };
    /// From the amplitudes (A∥, A⊥) (BH eq. 3.16).
    pub fn from_amplitudes(a_par: C, a_perp: C) -> PlaneMueller {
        let (p, s) = (a_par.norm_sqr(), a_perp.norm_sqr());
        let c = a_par * a_perp.conj();
        PlaneMueller {
            m11: 0.5 * (p + s),
            m12: 0.5 * (p - s),
            m33: c.re,
            m34: c.im,
        }
    }

    /// From ratios (M12/M11, M33/M11, M34/M11) with M11 = 1.
    pub fn from_ratios(r: [f64; 3]) -> PlaneMueller {
        PlaneMueller {
            m11: 1.0,
            m12: r[0],
            m33: r[1],
            m34: r[2],
        }
    }

    pub fn scaled(self, k: f64) -> PlaneMueller {
        PlaneMueller {
            m11: k * self.m11,
            m12: k * self.m12,
            m33: k * self.m33,
            m34: k * self.m34,
        }
    }

    /// Mᵀ: the plane block's transpose flips M34.
    pub fn transposed(self) -> PlaneMueller {
        PlaneMueller {
            m34: -self.m34,
            ..self
        }
    }

    /// M / M11 (the identity's scale when M11 = 0: nothing passes anyway).
    pub fn normalized(self) -> PlaneMueller {
        if self.m11 > 0.0 {
            self.scaled(1.0 / self.m11)
        } else {
            self
        }
    }

    /// M·s for s = (I, Q, U, V) in the plane's frame.
    #[inline]
    pub fn apply(&self, s: [f64; 4]) -> [f64; 4] {
        [
            self.m11 * s[0] + self.m12 * s[1],
            self.m12 * s[0] + self.m11 * s[1],
            self.m33 * s[2] + self.m34 * s[3],
            -self.m34 * s[2] + self.m33 * s[3],
        ]
    }

    /// The intensity M·s would have, I' = m11 I + m12 Q.
    #[inline]
    pub fn intensity(&self, s: [f64; 4]) -> f64 {
        self.m11 * s[0] + self.m12 * s[1]
    }
}
