//! A backward path's state (position, direction, region, the weights β at
//! the wavelength nodes, the media's columns, the observer's Mueller row)
//! and its crossing of an interface: the events every backward walk shares,
//! in the body (backward.rs) and through a film stack (backward_films.rs).

use glam::DVec3;

use crate::geometry::frame::reflect;
use crate::optics::fresnel::reflection_amplitudes;
use crate::optics::{Reflectance, fresnel, refract};
use crate::polarization::{ObserverRow, PlaneMueller};
use crate::sampling::Rng;
use crate::scene::{AMBIENT, Scene, Skip};
use crate::tally::visibility::BETA_NODES;
use crate::transport::walker::Ior;

pub(super) struct Path {
    pub(super) pos: DVec3,
    pub(super) d: DVec3,
    pub(super) region: u32,
    /// λ-independent factors × Fresnel factors at the nodes.
    pub(super) beta: [f64; BETA_NODES],
    /// Column M_k of each medium k travelled so far (its transmittance at
    /// any λ is e^(−σ_t,k(λ) M_k), evaluated per photon).
    pub(super) columns: Vec<f64>,
    pub(super) skip: Skip,
    /// The observer's row of the Mueller chain, for light travelling along
    /// −d here (the polarized plan; None: scalar).
    pub(super) row: Option<ObserverRow>,
    pub(super) polarized: bool,
}

impl Path {
    /// A mirror reflection off the face of normal `n_facing`, the observer's
    /// row with it.
    pub(super) fn mirror(&mut self, n_facing: DVec3) {
        let d_new = reflect(self.d, n_facing);
        self.row_through(PlaneMueller::MIRROR, n_facing, d_new);
        self.d = d_new;
    }

    /// A reflection off ρ: a constant into β; a tabulated one counted in its
    /// channel, for the photon's own λ at the deposit.
    pub(super) fn reflect_off(&mut self, scene: &Scene, r: Reflectance) {
        match scene.reflectance_split(r) {
            (_, Some(c)) => self.columns[c] += 1.0,
            (rho, None) => {
                for b in self.beta.iter_mut() {
                    *b *= rho;
                }
            }
        }
    }

    /// A path for `n_media` media; each backward ray then `start`s it anew
    /// (the columns' storage is reused, nothing is allocated per ray).
    pub(super) fn with_media(n_media: usize, polarized: bool) -> Path {
        Path {
            pos: DVec3::ZERO,
            d: DVec3::Z,
            region: AMBIENT,
            beta: [0.0; BETA_NODES],
            columns: vec![0.0; n_media],
            skip: Skip::NONE,
            row: None,
            polarized,
        }
    }

    pub(super) fn start(&mut self, pos: DVec3, d: DVec3, region: u32, w_q: f64) -> &mut Path {
        self.pos = pos;
        self.d = d;
        self.region = region;
        self.beta = [w_q; BETA_NODES];
        self.columns.fill(0.0);
        self.skip = Skip::NONE;
        self.row = self.polarized.then(|| ObserverRow::unpolarized(-d));
        self
    }

    /// The light meets a plane interaction M (e⊥ from the plane's normal
    /// `n`) on its way from −d_new to −d: D ← D·M/M11.
    pub(super) fn row_through(&mut self, m: PlaneMueller, n: DVec3, d_new: DVec3) {
        if let Some(row) = self.row.as_mut() {
            let (d_out, d_in) = (-self.d, -d_new);
            let p = d_out.cross(n);
            let perp = if p.length_squared() > 1e-20 {
                p.normalize()
            } else {
                row.perp(d_out)
            };
            row.back_through(&m.normalized(), perp, d_out, d_in);
        }
    }

    /// D_I: what reaches the observer of light made unpolarized here.
    pub(super) fn row_intensity(&self) -> f64 {
        self.row.map_or(1.0, |r| r.d[0])
    }
}

/// The probability of the reflected branch: R at λ_ref (Scene::lambda_ref),
/// mixed half and half with the nodes' mean R where the index disperses, so
/// that a branch with weight at some wavelength has a positive probability
/// (TIR within a hair of the critical angle at λ_ref only, or an interface
/// index-matched at λ_ref only); exactly R(λ_ref) where the nodes agree (no dispersion). The
/// weights divide by it, so any such choice is unbiased.
fn branch_probability(r_ref: f64, r_nodes: [f64; BETA_NODES]) -> f64 {
    let mean = r_nodes.iter().sum::<f64>() / BETA_NODES as f64;
    if r_nodes.iter().all(|&r| r == r_ref) {
        r_ref
    } else {
        0.5 * (r_ref + mean)
    }
}

/// Fresnel event for a backward ray from index `a` (a region's, or a film's
/// inside a stack) into `b`: picks reflect or refract (`branch_probability`)
/// and updates β at every node.
/// Returns the new direction and whether it refracted.
pub(super) fn interface(
    path: &mut Path,
    scene: &Scene,
    a: Ior,
    b: Ior,
    n_facing: DVec3,
    rng: &mut Rng,
) -> (DVec3, bool) {
    let cos_i = (-path.d.dot(n_facing)).clamp(0.0, 1.0);
    let (na0, nb0) = (a.n(scene, scene.lambda_ref), b.n(scene, scene.lambda_ref));
    let f0 = fresnel(cos_i, na0, nb0);
    let at_node = |k: usize| {
        let l = scene.nodes.lambda(k);
        let (na, nb) = (a.n(scene, l), b.n(scene, l));
        (fresnel(cos_i, na, nb).r_unpolarized(), na, nb)
    };
    // Without dispersion every node holds the same factors: compute them once.
    let nodes: [(f64, f64, f64); BETA_NODES] = if scene.nodes.varies() {
        std::array::from_fn(at_node)
    } else {
        [at_node(0); BETA_NODES]
    };
    let p_r = branch_probability(f0.r_unpolarized(), nodes.map(|n| n.0));
    let reflected = rng.uniform() < p_r;
    for (b, &(r, na, nb)) in path.beta.iter_mut().zip(&nodes) {
        *b *= if reflected {
            r / p_r
        } else {
            (1.0 - r) * (na / nb).powi(2) / (1.0 - p_r)
        };
    }
    // The refracted direction is that of λ_ref; where λ_ref is totally
    // reflected but another node transmits, that of the node transmitting most.
    let ft = if f0.tir {
        let (_, na, nb) = nodes
            .iter()
            .copied()
            .fold((f64::INFINITY, na0, nb0), |best, n| {
                if n.0 < best.0 { n } else { best }
            });
        (fresnel(cos_i, na, nb), na / nb)
    } else {
        (f0, na0 / nb0)
    };
    let d_new = if reflected {
        reflect(path.d, n_facing)
    } else {
        refract(path.d, n_facing, ft.1, cos_i, ft.0.cos_t)
    };
    if path.row.is_some() {
        // The light's own interaction: reflection inside a off the a|b
        // interface, or transmission b → a (whose normalized Mueller matrix
        // equals that of a → b: t_p/t_s is symmetric in the two sides).
        let m = if reflected {
            let (rp, rs) = reflection_amplitudes(cos_i, na0, nb0, &f0);
            PlaneMueller::from_amplitudes(rp, rs)
        } else {
            PlaneMueller::from_amplitudes(ft.0.tp.into(), ft.0.ts.into())
        };
        path.row_through(m, n_facing, d_new);
    }
    (d_new, !reflected)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Where 555 nm reflects totally or not at all but another wavelength
    /// does otherwise, both branches keep a positive probability; without
    /// dispersion the probability is R(555) itself.
    #[test]
    fn a_branch_with_weight_at_some_wavelength_can_be_chosen() {
        assert_eq!(branch_probability(0.04, [0.04; BETA_NODES]), 0.04);
        // Index-matched at 555 nm only: R = 0 there, > 0 at the ends.
        let mut matched = [0.0; BETA_NODES];
        matched[0] = 1e-5;
        matched[8] = 2e-5;
        let p = branch_probability(0.0, matched);
        assert!(p > 0.0 && p < 1.0, "{p}");
        // Totally reflected at 555 nm only (just past its critical angle).
        let mut tir = [1.0; BETA_NODES];
        tir[0] = 0.9;
        let p = branch_probability(1.0, tir);
        assert!(p > 0.0 && p < 1.0, "{p}");
    }
}
