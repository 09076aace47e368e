//! Where each score lives in a batch's flat tally vector. Every flux score is
//! kept twice: radiometric (W) and photometric (lm, weighted by Km·V(λ)).

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Unit {
    W = 0,
    Lm = 1,
}

#[derive(Clone, Debug)]
pub struct Layout {
    pub n_faces: usize,
    pub n_bodies: usize,
    /// Bin counts of each far-field observer.
    pub far_field_bins: Vec<usize>,
    far_field_base: Vec<usize>,
    per_unit: usize,
    len: usize,
}

// Offsets within one unit's block.
const EMITTED: usize = 0;
const TRUNCATED: usize = 1;
const ROULETTE: usize = 2;
const LOST: usize = 3;
const FIXED: usize = 4;

impl Layout {
    pub fn new(n_faces: usize, n_bodies: usize, far_field_bins: Vec<usize>) -> Layout {
        let per_unit = FIXED + n_faces + 2 * n_bodies;
        let mut base = Vec::new();
        let mut len = 2 * per_unit;
        for &b in &far_field_bins {
            base.push(len);
            len += 2 * b;
        }
        Layout {
            n_faces,
            n_bodies,
            far_field_bins,
            far_field_base: base,
            per_unit,
            len,
        }
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    #[inline]
    fn unit(&self, u: Unit) -> usize {
        u as usize * self.per_unit
    }
    #[inline]
    pub fn emitted(&self, u: Unit) -> usize {
        self.unit(u) + EMITTED
    }
    #[inline]
    pub fn truncated(&self, u: Unit) -> usize {
        self.unit(u) + TRUNCATED
    }
    #[inline]
    pub fn roulette(&self, u: Unit) -> usize {
        self.unit(u) + ROULETTE
    }
    /// Escaped without ever touching a body.
    #[inline]
    pub fn lost(&self, u: Unit) -> usize {
        self.unit(u) + LOST
    }
    #[inline]
    pub fn escaped(&self, u: Unit, face: usize) -> usize {
        self.unit(u) + FIXED + face
    }
    #[inline]
    pub fn absorbed_volume(&self, u: Unit, body: usize) -> usize {
        self.unit(u) + FIXED + self.n_faces + body
    }
    #[inline]
    pub fn absorbed_surface(&self, u: Unit, body: usize) -> usize {
        self.unit(u) + FIXED + self.n_faces + self.n_bodies + body
    }
    #[inline]
    pub fn far_field(&self, observer: usize, u: Unit, bin: usize) -> usize {
        self.far_field_base[observer] + u as usize * self.far_field_bins[observer] + bin
    }

    /// Length of a batch vector extended by `derive`.
    pub fn derived_len(&self) -> usize {
        self.len + 2 * self.n_bodies + 2
    }

    /// Total absorbed (volume + surface) in body b, after `derive`.
    pub fn absorbed_total(&self, u: Unit, body: usize) -> usize {
        self.len + u as usize * self.n_bodies + body
    }

    /// Efficiency (escaped from the emitting face / emitted), after `derive`.
    pub fn efficiency(&self, u: Unit) -> usize {
        self.len + 2 * self.n_bodies + u as usize
    }

    /// Append per-batch derived quantities, so their standard errors come
    /// from the batch spread like every other output.
    pub fn derive(&self, mut v: Vec<f64>, emitting_face: Option<usize>) -> Vec<f64> {
        for u in [Unit::W, Unit::Lm] {
            for b in 0..self.n_bodies {
                v.push(v[self.absorbed_volume(u, b)] + v[self.absorbed_surface(u, b)]);
            }
        }
        for u in [Unit::W, Unit::Lm] {
            let e = v[self.emitted(u)];
            v.push(match emitting_face {
                Some(f) if e > 0.0 => v[self.escaped(u, f)] / e,
                _ => 0.0,
            });
        }
        v
    }

    /// emitted − (escaped + lost + absorbed + truncated + roulette): zero up to rounding.
    pub fn balance_residual(&self, v: &[f64], u: Unit) -> f64 {
        let mut out = v[self.lost(u)] + v[self.truncated(u)] + v[self.roulette(u)];
        for f in 0..self.n_faces {
            out += v[self.escaped(u, f)];
        }
        for b in 0..self.n_bodies {
            out += v[self.absorbed_volume(u, b)] + v[self.absorbed_surface(u, b)];
        }
        v[self.emitted(u)] - out
    }
}
