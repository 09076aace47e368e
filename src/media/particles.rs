//! A medium from what a designer knows: spherical particles (index, radius or
//! a log-normal size distribution, volume fraction) in a host. Per wavelength
//! node, in the independent-scattering approximation (reference README §2):
//!
//!   m = n_p/n_host,  x = 2π r n_host/λ,  N = f_v / ⟨(4/3)π r³⟩,
//!   σ_s = N ⟨C_sca⟩,  σ_a = N ⟨C_ext − C_sca⟩ + host absorption,
//!   σ_s p(θ) = N ⟨S11(θ)⟩ / k²,  k = 2π n_host/λ,
//!
//! with ⟨·⟩ the average over the number distribution of radii.

use std::sync::Arc;

use num_complex::Complex64 as C;

use super::mie::Mie;
use super::phase::{MieNode, MieTable};
use crate::optics::IndexModel;
use crate::sampling::AngularTable;

#[derive(Clone, Debug, PartialEq)]
pub enum ParticleIndex {
    /// n + ik, constant.
    Constant(C),
    /// A dispersive real index (a material) plus a constant k.
    Material { model: IndexModel, k: f64 },
}

impl ParticleIndex {
    pub fn at(&self, lambda_nm: f64) -> C {
        match self {
            ParticleIndex::Constant(c) => *c,
            ParticleIndex::Material { model, k } => C::new(model.n(lambda_nm), *k),
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum SizeDistribution {
    Single {
        radius_um: f64,
    },
    /// Number distribution log-normal: ln r ~ N(ln median, σ²).
    LogNormal {
        median_um: f64,
        sigma: f64,
    },
}

impl SizeDistribution {
    /// Quadrature (radius µm, number weight summing to 1) over ±4σ in ln r.
    pub fn nodes(&self) -> Vec<(f64, f64)> {
        match *self {
            SizeDistribution::Single { radius_um } => vec![(radius_um, 1.0)],
            SizeDistribution::LogNormal { median_um, sigma } => {
                let k = 64;
                let mut v: Vec<(f64, f64)> = (0..=k)
                    .map(|i| {
                        let z = -4.0 + 8.0 * i as f64 / k as f64;
                        let w = (-0.5 * z * z).exp() * if i == 0 || i == k { 0.5 } else { 1.0 };
                        (median_um * (sigma * z).exp(), w)
                    })
                    .collect();
                let s: f64 = v.iter().map(|p| p.1).sum();
                for p in v.iter_mut() {
                    p.1 /= s;
                }
                v
            }
        }
    }
}

#[derive(Clone, Debug)]
pub struct Particles {
    pub index: ParticleIndex,
    pub size: SizeDistribution,
    pub volume_fraction: f64,
    pub host: IndexModel,
}

/// What a particle medium amounts to at one wavelength.
#[derive(Clone, Debug)]
pub struct ParticleOptics {
    pub lambda_nm: f64,
    pub sigma_s: f64,
    pub sigma_a: f64,
    pub g: f64,
    /// Particles per mm³.
    pub number_density: f64,
    /// Size parameter at the median (or single) radius.
    pub size_parameter: f64,
    pub m: C,
}

/// θ grid: 0.25° steps plus a fine forward grid over the diffraction peak
/// (width ~1/x), so that piecewise-linear interpolation of S11 stays far below
/// Monte Carlo noise.
pub fn theta_grid(x_max: f64) -> Vec<f64> {
    let pi = std::f64::consts::PI;
    let mut t: Vec<f64> = (0..=720).map(|i| pi * i as f64 / 720.0).collect();
    let fwd = (40.0 / x_max).min(pi);
    t.extend((1..400).map(|i| fwd * i as f64 / 400.0));
    t.sort_by(|a, b| a.total_cmp(b));
    t.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
    t
}

impl Particles {
    fn radii(&self) -> Vec<(f64, f64)> {
        self.size.nodes()
    }

    pub fn median_radius_um(&self) -> f64 {
        match self.size {
            SizeDistribution::Single { radius_um } => radius_um,
            SizeDistribution::LogNormal { median_um, .. } => median_um,
        }
    }

    /// Number density (1/mm³) from the volume fraction and ⟨(4/3)π r³⟩.
    pub fn number_density(&self) -> f64 {
        let mean_v: f64 = self
            .radii()
            .iter()
            .map(|&(r, w)| w * 4.0 / 3.0 * std::f64::consts::PI * (r * 1e-3).powi(3))
            .sum();
        self.volume_fraction / mean_v
    }

    /// Optics and the tabulated phase matrix at one wavelength.
    pub fn at(&self, lambda_nm: f64, theta: &[f64]) -> (ParticleOptics, Option<MieNode>) {
        let n_h = self.host.n(lambda_nm);
        let m = self.index.at(lambda_nm) / n_h;
        let k_mm = 2.0 * std::f64::consts::PI * n_h / (lambda_nm * 1e-6);
        let n_tot = self.number_density();
        let (mut sca, mut ext, mut gsca) = (0.0, 0.0, 0.0);
        let mut m_el = vec![[0.0f64; 4]; theta.len()];
        let mus: Vec<f64> = theta.iter().map(|t| t.cos()).collect();
        for (r_um, w) in self.radii() {
            let r = r_um * 1e-3;
            let x = k_mm * r;
            let mie = Mie::new(m, x);
            let area = std::f64::consts::PI * r * r;
            let nw = n_tot * w;
            sca += nw * mie.qsca * area;
            ext += nw * mie.qext * area;
            gsca += nw * mie.qsca * area * mie.g;
            for (j, &mu) in mus.iter().enumerate() {
                let e = mie.amplitudes(mu).mueller();
                for c in 0..4 {
                    m_el[j][c] += nw * e[c] / (k_mm * k_mm);
                }
            }
        }
        let optics = ParticleOptics {
            lambda_nm,
            sigma_s: sca,
            sigma_a: (ext - sca).max(0.0),
            g: if sca > 0.0 { gsca / sca } else { 0.0 },
            number_density: n_tot,
            size_parameter: k_mm * self.median_radius_um() * 1e-3,
            m,
        };
        let s11: Vec<f64> = m_el.iter().map(|e| e[0]).collect();
        let node = AngularTable::new(theta.to_vec(), s11).map(|p| MieNode {
            lambda_nm,
            p,
            ratios: m_el
                .iter()
                .map(|e| {
                    if e[0] > 0.0 {
                        [e[1] / e[0], e[2] / e[0], e[3] / e[0]]
                    } else {
                        [0.0, 1.0, 0.0]
                    }
                })
                .collect(),
            g: optics.g,
        });
        (optics, node)
    }

    /// Refine wavelength nodes until linear interpolation of σ_s, σ_a and g
    /// between neighbours matches Mie at every midpoint within `tol`
    /// (relative for σ, absolute for g): monodisperse spheres have ripples
    /// that a fixed 10 nm grid misses by a few 1e-3. Intervals stop halving
    /// at 0.25 nm.
    pub fn refine_nodes(&self, lambdas: &[f64], tol: f64) -> Vec<f64> {
        use rayon::prelude::*;
        let optics = |l: f64| self.at(l, &[]).0;
        let mut nodes: Vec<(f64, ParticleOptics)> =
            lambdas.par_iter().map(|&l| (l, optics(l))).collect();
        loop {
            let mids: Vec<(usize, f64)> = nodes
                .windows(2)
                .enumerate()
                .filter(|(_, w)| w[1].0 - w[0].0 > 0.5)
                .map(|(i, w)| (i, 0.5 * (w[0].0 + w[1].0)))
                .collect();
            let checked: Vec<(usize, f64, ParticleOptics, bool)> = mids
                .par_iter()
                .map(|&(i, l)| {
                    let o = optics(l);
                    let (a, b) = (&nodes[i].1, &nodes[i + 1].1);
                    let rel =
                        |x: f64, y: f64, z: f64| (0.5 * (x + y) - z).abs() / z.abs().max(1e-300);
                    let bad = rel(a.sigma_s, b.sigma_s, o.sigma_s) > tol
                        || (a.sigma_a + b.sigma_a > 0.0
                            && rel(a.sigma_a, b.sigma_a, o.sigma_a) > tol)
                        || (0.5 * (a.g + b.g) - o.g).abs() > tol;
                    (i, l, o, bad)
                })
                .collect();
            let mut inserted = 0;
            for (i, l, o, bad) in checked {
                if bad {
                    nodes.insert(i + 1 + inserted, (l, o));
                    inserted += 1;
                }
            }
            if inserted == 0 || nodes.len() > 4000 {
                break;
            }
        }
        nodes.into_iter().map(|n| n.0).collect()
    }

    /// Tabulate σ_s(λ), σ_a(λ) and the phase matrix on wavelength nodes.
    pub fn tabulate(&self, lambdas: &[f64]) -> Option<(Vec<ParticleOptics>, Arc<MieTable>)> {
        let r_max = self.radii().iter().map(|p| p.0).fold(0.0, f64::max) * 1e-3;
        let l_min = lambdas.iter().copied().fold(f64::INFINITY, f64::min);
        let x_max = 2.0 * std::f64::consts::PI * self.host.n(l_min) * r_max / (l_min * 1e-6);
        let theta = theta_grid(x_max.max(1.0));
        use rayon::prelude::*;
        let computed: Vec<(ParticleOptics, Option<MieNode>)> =
            lambdas.par_iter().map(|&l| self.at(l, &theta)).collect();
        let mut optics = Vec::new();
        let mut nodes = Vec::new();
        for (o, n) in computed {
            optics.push(o);
            nodes.push(n?);
        }
        Some((optics, Arc::new(MieTable { theta, nodes })))
    }
}
