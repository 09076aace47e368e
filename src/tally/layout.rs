//! Where each score lives in a batch's flat tally vector. Every flux score is
//! kept in four units: radiometric (W), photometric (lm, weight Km·V(λ)), and
//! the CIE 1931 tristimulus X and Z on the same scale (Km·x̄(λ), Km·z̄(λ); Y is
//! the lm score), so colour comes out of any tally.

use super::estimator::Estimator;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Unit {
    W = 0,
    Lm = 1,
    X = 2,
    Z = 3,
}

/// Number of units each score is kept in.
pub const UNITS: usize = 4;

/// The flows counted through a film stack (each in the four units).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StackFlow {
    /// Into the stack from its face (every entry).
    Entered = 0,
    /// Out of the top: what the stack passes (usable light).
    Top = 1,
    /// Out of the bottom, back toward the face (every time).
    Returned = 2,
    /// Out of the bottom for the first time in the ray's life.
    ReturnedFirst = 3,
    /// Out of the top after having been returned at least once.
    TopRecycled = 4,
    /// Into the analysed film (the rear polarizer) from below.
    Analysed = 5,
    /// Into the stack from the ambient above.
    FromAbove = 6,
    /// Through the analysed film, upward.
    AnalysedPassed = 7,
}

impl StackFlow {
    pub const COUNT: usize = 8;
}

#[derive(Clone, Debug)]
pub struct Layout {
    pub n_faces: usize,
    pub n_bodies: usize,
    /// Bin counts of each far-field observer.
    pub far_field_bins: Vec<usize>,
    far_field_base: Vec<usize>,
    /// θ rings of each far-field observer.
    pub n_theta: Vec<usize>,
    /// Analysers of each far-field observer.
    pub n_analysers: Vec<usize>,
    /// Cells of each luminance map.
    pub map_cells: Vec<usize>,
    map_base: Vec<usize>,
    /// Cells of each illuminance map.
    pub illuminance_cells: Vec<usize>,
    illuminance_base: Vec<usize>,
    /// Films of each film stack.
    pub stack_films: Vec<usize>,
    stack_base: Vec<usize>,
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
    /// `far_fields`: (bins, θ rings, analysers) of each far-field observer.
    /// A far-field block holds the four units, then Stokes Q, U, V (W, in each
    /// bin's e∥ = e_θ frame), then the flux passed by each analyser (W).
    pub fn new(n_faces: usize, n_bodies: usize, far_fields: Vec<(usize, usize, usize)>) -> Layout {
        Self::with_maps(n_faces, n_bodies, far_fields, Vec::new(), Vec::new())
    }

    /// As it is, plus film stacks (films of each): per stack the flows of
    /// `StackFlow` and each film's absorption in the four units, then the
    /// Stokes Q, U, V (W) of the light entering its analysed film.
    pub fn with_stacks(mut self, films: Vec<usize>) -> Layout {
        for &n in &films {
            self.stack_base.push(self.len);
            self.len += UNITS * (StackFlow::COUNT + n) + 3;
        }
        self.stack_films = films;
        self
    }

    /// As `new`, plus luminance maps (cells of each): per map one block per
    /// estimator (`Estimator::ALL`), each in the four units; and illuminance
    /// maps (cells of each): one block in the four units.
    pub fn with_maps(
        n_faces: usize,
        n_bodies: usize,
        far_fields: Vec<(usize, usize, usize)>,
        maps: Vec<usize>,
        illuminance: Vec<usize>,
    ) -> Layout {
        let far_field_bins: Vec<usize> = far_fields.iter().map(|f| f.0).collect();
        let n_theta: Vec<usize> = far_fields.iter().map(|f| f.1).collect();
        let n_analysers: Vec<usize> = far_fields.iter().map(|f| f.2).collect();
        let per_unit = FIXED + 2 * n_faces + 2 * n_bodies;
        let mut base = Vec::new();
        let mut len = UNITS * per_unit;
        for f in &far_fields {
            base.push(len);
            len += (UNITS + 3 + f.2) * f.0;
        }
        let mut map_base = Vec::new();
        for &c in &maps {
            map_base.push(len);
            len += Estimator::ALL.len() * UNITS * c;
        }
        let mut illuminance_base = Vec::new();
        for &c in &illuminance {
            illuminance_base.push(len);
            len += UNITS * c;
        }
        Layout {
            n_faces,
            n_bodies,
            far_field_bins,
            far_field_base: base,
            n_theta,
            n_analysers,
            map_cells: maps,
            map_base,
            illuminance_cells: illuminance,
            illuminance_base,
            stack_films: Vec::new(),
            stack_base: Vec::new(),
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

    /// Distance between the units of one global score.
    #[inline]
    pub fn stride(&self) -> usize {
        self.per_unit
    }

    /// (X, Y, Z) of a global score given its W index (Y is the lm unit).
    #[inline]
    pub fn xyz(&self, v: &[f64], w_index: usize) -> [f64; 3] {
        let st = self.per_unit;
        [v[w_index + 2 * st], v[w_index + st], v[w_index + 3 * st]]
    }

    /// Distance between the units of one far-field bin.
    #[inline]
    pub fn far_field_stride(&self, observer: usize) -> usize {
        self.far_field_bins[observer]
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
    /// Escaped through `face` having met no medium collision and no diffuse
    /// bounce since the source: light no backward path can see (tallied in
    /// W only).
    #[inline]
    pub fn escaped_direct(&self, u: Unit, face: usize) -> usize {
        self.unit(u) + FIXED + self.n_faces + 2 * self.n_bodies + face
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

    fn derived_base(&self) -> usize {
        self.len
    }

    /// Radiance score of a luminance-map cell for estimator e (0 point–point,
    /// 1 point–beam, 2 forward-only), W/(mm² sr) in unit W (lm/(mm² sr) in Lm);
    /// the units of one cell lie `map_cells[m]` apart.
    #[inline]
    pub fn map(&self, m: usize, estimator: Estimator, u: Unit, cell: usize) -> usize {
        self.map_base[m] + (estimator.slot() * UNITS + u as usize) * self.map_cells[m] + cell
    }

    /// Flux arriving in cell `cell` of illuminance map k (W in unit W, lm in
    /// Lm); the units of one cell lie `illuminance_cells[k]` apart.
    #[inline]
    pub fn illuminance(&self, k: usize, u: Unit, cell: usize) -> usize {
        self.illuminance_base[k] + u as usize * self.illuminance_cells[k] + cell
    }

    /// Distance between the units of one score of stack k.
    #[inline]
    pub fn stack_stride(&self, k: usize) -> usize {
        StackFlow::COUNT + self.stack_films[k]
    }

    /// A flow through stack k (W index; the other units `stack_stride` apart).
    #[inline]
    pub fn stack_flow(&self, k: usize, u: Unit, flow: StackFlow) -> usize {
        self.stack_base[k] + u as usize * self.stack_stride(k) + flow as usize
    }

    /// Flux absorbed in film f of stack k.
    #[inline]
    pub fn stack_absorbed(&self, k: usize, u: Unit, film: usize) -> usize {
        self.stack_base[k] + u as usize * self.stack_stride(k) + StackFlow::COUNT + film
    }

    /// The whole block of stack k: per unit (`stack_stride` apart) the
    /// flows then each film's absorption, then the three Stokes sums.
    pub fn stack_block(&self, k: usize) -> std::ops::Range<usize> {
        let b = self.stack_base[k];
        b..b + UNITS * self.stack_stride(k) + 3
    }

    /// Stokes component c (0: Q, 1: U, 2: V), W, of the light entering
    /// stack k's analysed film, referred to its pass axis projected ⊥ d.
    #[inline]
    pub fn stack_stokes(&self, k: usize, c: usize) -> usize {
        self.stack_base[k] + UNITS * self.stack_stride(k) + c
    }

    /// Stokes component k (0: Q, 1: U, 2: V) of a far-field bin, in W.
    #[inline]
    pub fn far_field_stokes(&self, observer: usize, k: usize, bin: usize) -> usize {
        self.far_field_base[observer] + (UNITS + k) * self.far_field_bins[observer] + bin
    }

    /// Flux (W) passed by analyser a in a far-field bin.
    #[inline]
    pub fn far_field_analyser(&self, observer: usize, a: usize, bin: usize) -> usize {
        self.far_field_base[observer] + (UNITS + 3 + a) * self.far_field_bins[observer] + bin
    }

    fn colour_len(&self) -> usize {
        self.chromaticity_base() + 4
    }

    fn pol_base(&self, observer: usize) -> usize {
        self.colour_len() + self.n_analysers[..observer].iter().sum::<usize>()
    }

    /// Fraction of the observer's flux passed by analyser a, after `derive`.
    pub fn analyser_fraction(&self, observer: usize, a: usize) -> usize {
        self.pol_base(observer) + a
    }

    /// Length of a batch vector extended by `derive`.
    pub fn derived_len(&self) -> usize {
        self.pol_base(self.far_field_bins.len()) + 2 * self.far_field_bins.len()
    }

    /// Total flux reaching far field `observer` (sum over its bins), W or
    /// lm, after `derive`: a per-batch sum, so it has its own standard error.
    pub fn far_field_total(&self, observer: usize, u: Unit) -> usize {
        assert!(matches!(u, Unit::W | Unit::Lm));
        self.pol_base(self.far_field_bins.len()) + 2 * observer + u as usize
    }

    /// Total absorbed (volume + surface) in body b, after `derive`.
    pub fn absorbed_total(&self, u: Unit, body: usize) -> usize {
        assert!(matches!(u, Unit::W | Unit::Lm));
        self.derived_base() + u as usize * self.n_bodies + body
    }

    /// Efficiency (escaped from the emitting face / emitted), after `derive`.
    pub fn efficiency(&self, u: Unit) -> usize {
        assert!(matches!(u, Unit::W | Unit::Lm));
        self.derived_base() + 2 * self.n_bodies + u as usize
    }

    fn chromaticity_base(&self) -> usize {
        self.derived_base() + 2 * self.n_bodies + 2
    }

    /// CIE x (y at +1) of the emitted flux, after `derive`.
    pub fn emitted_xy(&self) -> usize {
        self.chromaticity_base()
    }

    /// CIE x (y at +1) of the flux leaving the emitting face, after `derive`.
    pub fn emitting_face_xy(&self) -> usize {
        self.chromaticity_base() + 2
    }

    /// Append per-batch derived quantities, so their standard errors come
    /// from the batch spread like every other output. A chromaticity whose
    /// batch has no flux is NaN (reported as null: not enough light to say).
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
        let xy = |x: f64, y: f64, z: f64| -> [f64; 2] {
            let s = x + y + z;
            if s > 0.0 {
                [x / s, y / s]
            } else {
                [f64::NAN; 2]
            }
        };
        let global = |v: &[f64], i: usize| {
            let [x, y, z] = self.xyz(v, i);
            xy(x, y, z)
        };
        let e = global(&v, self.emitted(Unit::W));
        v.extend(e);
        let f = match emitting_face {
            Some(f) => global(&v, self.escaped(Unit::W, f)),
            None => [f64::NAN; 2],
        };
        v.extend(f);
        // A far field's ratios per bin are not derived here: they are formed
        // from totals over batches (results/far_field.rs).
        for o in 0..self.far_field_bins.len() {
            let nb = self.far_field_bins[o];
            let total: f64 = (0..nb).map(|b| v[self.far_field(o, Unit::W, b)]).sum();
            for a in 0..self.n_analysers[o] {
                let passed: f64 = (0..nb).map(|b| v[self.far_field_analyser(o, a, b)]).sum();
                v.push(if total > 0.0 {
                    passed / total
                } else {
                    f64::NAN
                });
            }
        }
        for o in 0..self.far_field_bins.len() {
            for u in [Unit::W, Unit::Lm] {
                let total: f64 = (0..self.far_field_bins[o])
                    .map(|b| v[self.far_field(o, u, b)])
                    .sum();
                v.push(total);
            }
        }
        debug_assert_eq!(v.len(), self.derived_len());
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
        for (k, &n) in self.stack_films.iter().enumerate() {
            for f in 0..n {
                out += v[self.stack_absorbed(k, u, f)];
            }
        }
        v[self.emitted(u)] - out
    }
}
