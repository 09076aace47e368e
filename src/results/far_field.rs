//! A far field's figures, computed once from the tallies: per bin its
//! intensity (cd, W/sr), CIE x, y and Stokes ratios q, u, v with the DoLP;
//! per θ ring the colour of all its flux; and its C-γ table. goniometric.csv,
//! colour_over_angle.csv, the polar and DoLP plots and IES/LDT format them.

use crate::device::FarFieldDef;
use crate::photometry::Photometry;
use crate::run::RunResult;
use crate::spectral::colour::Cct;
use crate::stats::Estimate;
use crate::tally::{FarFieldBins, Unit};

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

impl FarFieldBin {
    /// The bin's mean intensity (cd): its flux over its solid angle.
    pub fn intensity_cd_mean(&self) -> f64 {
        self.flux_lm.mean / self.solid_angle_sr
    }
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
        let table_bins = (0..bins.len())
            .map(|b| {
                let (theta_deg, phi_deg) = bins.centre_deg(b);
                let omega = bins.solid_angle(b);
                let flux_lm = get(r.layout.far_field(k, Unit::Lm, b));
                let (xy, pol) = (
                    r.layout.far_field_bin_xy(k, b),
                    r.layout.far_field_bin_pol(k, b),
                );
                FarFieldBin {
                    theta_deg,
                    phi_deg,
                    solid_angle_sr: omega,
                    flux_lm,
                    intensity_cd: flux_lm.scaled(1.0 / omega),
                    intensity_w_per_sr: get(r.layout.far_field(k, Unit::W, b)).scaled(1.0 / omega),
                    x: get(xy),
                    y: get(xy + 1),
                    q: get(pol),
                    u: get(pol + 1),
                    v: get(pol + 2),
                    dolp: get(pol + 3),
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
                let i = r.layout.far_field_ring_xy(k, j);
                ColourRing {
                    theta_deg: j as f64 * def.theta_step_deg,
                    flux_lm: xyz[1],
                    x: get(i),
                    y: get(i + 1),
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
                    .map(|j| self.bin(j, kphi).intensity_cd_mean())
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
