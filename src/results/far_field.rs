//! A far field's figures, computed once from the tallies: per bin its
//! intensity (cd, W/sr), CIE x, y and Stokes ratios q, u, v with the DoLP;
//! per θ ring the colour of all its flux; and its C-γ table. goniometric.csv,
//! colour_over_angle.csv, the polar and DoLP plots and IES/LDT format them.
//!
//! Every ratio is formed from the totals over batches — q = ΣQ/ΣI, DoLP =
//! √((ΣQ)² + (ΣU)²)/ΣI, x = ΣX/(ΣX + ΣY + ΣZ) — with its jackknife SE over
//! leave-one-batch-out totals (tally/resample.rs). The mean of per-batch
//! ratios is biased by an amount set by the batch's size, not by the run's:
//! √(Q² + U²)/I of a noisy batch reads high, by more the fewer rays a
//! batch holds, while its SE shrinks with the batches' count; and a bin
//! one batch missed had no ratio at all. A pooled ratio's bias falls as
//! 1/(all the rays), below its SE (docs/method.md §7).

use crate::device::FarFieldDef;
use crate::photometry::Photometry;
use crate::run::RunResult;
use crate::spectral::colour::Cct;
use crate::stats::Estimate;
use crate::tally::resample::over_batches;
use crate::tally::{FarFieldBins, Unit};

/// Per bin [q, u, v, DoLP, x, y] then per θ ring [x, y], from one vector of
/// the bins' [W | Q | U | V | X | Y | Z] (`RunResult::far_field_bin_batches`):
/// NaN where the bin (ring) had no light.
fn ratios(v: &[f64], nb: usize, n_theta: usize) -> Vec<f64> {
    let at = |c: usize, b: usize| v[c * nb + b];
    let xy = |x: f64, y: f64, z: f64| {
        let s = x + y + z;
        if s > 0.0 {
            [x / s, y / s]
        } else {
            [f64::NAN; 2]
        }
    };
    let mut out = Vec::with_capacity(6 * nb + 2 * n_theta);
    for b in 0..nb {
        let i = at(0, b);
        let (q, u, w) = (at(1, b), at(2, b), at(3, b));
        if i > 0.0 {
            out.extend([q / i, u / i, w / i, (q * q + u * u).sqrt() / i]);
        } else {
            out.extend([f64::NAN; 4]);
        }
        out.extend(xy(at(4, b), at(5, b), at(6, b)));
    }
    let n_phi = nb / n_theta;
    for j in 0..n_theta {
        let sum = |c: usize| (0..n_phi).map(|k| at(c, j * n_phi + k)).sum::<f64>();
        out.extend(xy(sum(4), sum(5), sum(6)));
    }
    out
}

/// One (θ, φ) bin: θ from the observer's axis, φ from `phi_zero`.
#[derive(Clone, Debug)]
pub struct FarFieldBin {
    pub theta_deg: f64,
    pub phi_deg: f64,
    pub solid_angle_sr: f64,
    /// The flux into the bin (lm) and its intensity, flux / solid angle.
    pub flux_lm: Estimate,
    pub intensity_cd: Estimate,
    pub intensity_w_per_sr: Estimate,
    /// CIE 1931 x, y of the bin (NaN where some batch had no light there).
    pub x: Estimate,
    pub y: Estimate,
    /// Stokes q = Q/I, u = U/I, v = V/I and the degree of linear
    /// polarization, referred to e∥ = e_θ of the bin's centre.
    pub q: Estimate,
    pub u: Estimate,
    pub v: Estimate,
    pub dolp: Estimate,
}

/// One θ ring (all φ together): its flux, chromaticity and CCT.
#[derive(Clone, Debug)]
pub struct ColourRing {
    pub theta_deg: f64,
    pub flux_lm: f64,
    pub x: Estimate,
    pub y: Estimate,
    pub cct: Option<Cct>,
}

/// Every figure of one far field, bins in order j·n_phi + k (θ index j,
/// φ index k).
#[derive(Clone, Debug)]
pub struct FarFieldTable {
    pub name: String,
    pub n_theta: usize,
    pub n_phi: usize,
    pub theta_step_deg: f64,
    pub phi_step_deg: f64,
    pub batches: u32,
    pub bins: Vec<FarFieldBin>,
    pub rings: Vec<ColourRing>,
}

impl FarFieldTable {
    /// Far field k of run `r`.
    pub fn of(def: &FarFieldDef, bins: &FarFieldBins, r: &RunResult, k: usize) -> FarFieldTable {
        let get = |i: usize| r.stats.get(i);
        let nb = bins.len();
        let pooled = over_batches(
            &r.far_field_bin_batches[k].groups(),
            |v| ratios(v, nb, bins.n_theta),
            None,
        );
        let ratio = |i: usize| pooled.raw(i);
        let table_bins = (0..nb)
            .map(|b| {
                let (theta_deg, phi_deg) = bins.centre_deg(b);
                let omega = bins.solid_angle(b);
                let flux_lm = get(r.layout.far_field(k, Unit::Lm, b));
                let (xy, pol) = (6 * b + 4, 6 * b);
                FarFieldBin {
                    theta_deg,
                    phi_deg,
                    solid_angle_sr: omega,
                    flux_lm,
                    intensity_cd: flux_lm.scaled(1.0 / omega),
                    intensity_w_per_sr: get(r.layout.far_field(k, Unit::W, b)).scaled(1.0 / omega),
                    x: ratio(xy),
                    y: ratio(xy + 1),
                    q: ratio(pol),
                    u: ratio(pol + 1),
                    v: ratio(pol + 2),
                    dolp: ratio(pol + 3),
                }
            })
            .collect();
        let m = r.stats.means();
        let n_phi = bins.n_phi;
        let rings = (0..bins.n_theta)
            .map(|j| {
                let sum = |u: Unit| {
                    (0..n_phi)
                        .map(|p| m[r.layout.far_field(k, u, j * n_phi + p)])
                        .sum::<f64>()
                };
                let xyz = [sum(Unit::X), sum(Unit::Lm), sum(Unit::Z)];
                let i = 6 * nb + 2 * j;
                ColourRing {
                    theta_deg: j as f64 * def.theta_step_deg,
                    flux_lm: xyz[1],
                    x: ratio(i),
                    y: ratio(i + 1),
                    cct: crate::spectral::colour::cct(xyz),
                }
            })
            .collect();
        FarFieldTable {
            name: def.name.clone(),
            n_theta: bins.n_theta,
            n_phi: bins.n_phi,
            theta_step_deg: def.theta_step_deg,
            phi_step_deg: def.phi_step_deg,
            batches: r.batches,
            bins: table_bins,
            rings,
        }
    }

    /// Bin of θ index j and φ index k (k taken modulo n_phi).
    pub fn bin(&self, j: usize, k: usize) -> &FarFieldBin {
        &self.bins[j * self.n_phi + k % self.n_phi]
    }

    /// The C-γ table (Type C photometry, report/photometric.rs): C planes
    /// 0..360 (step Δφ, 360 repeating 0) and γ 0..180, C = 360° − φ.
    pub fn photometry(&self) -> Photometry {
        let gamma_deg = (0..self.n_theta)
            .map(|j| j as f64 * self.theta_step_deg)
            .collect();
        let c_deg = (0..=self.n_phi)
            .map(|c| c as f64 * self.phi_step_deg)
            .collect();
        let cd = (0..=self.n_phi)
            .map(|c| {
                // C = 360 − φ: the φ bin index for C-plane c.
                let kphi = (self.n_phi - c % self.n_phi) % self.n_phi;
                (0..self.n_theta)
                    .map(|j| self.bin(j, kphi).intensity_cd.mean)
                    .collect()
            })
            .collect();
        Photometry {
            gamma_deg,
            c_deg,
            cd,
        }
    }
}
