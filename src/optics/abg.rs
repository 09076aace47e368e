//! The ABg scatter model of reflector sheets, inks and films, as LightTools,
//! TracePro and Zemax define it: BSDF = A / (B + |β − β₀|^g) (1/sr), where β
//! and β₀ are the scattered and the specular direction projected onto the
//! surface plane (|β| = sin θ). In those coordinates the projected solid
//! angle is area, cos θ dω = d²β, so the scattered light is a density over
//! the unit disk and the total integrated scatter is
//!     TIS(β₀) = ∫_{|β|<1} A / (B + |β − β₀|^g) d²β,
//! which depends on the incidence only through |β₀| = sin θ_i (an exact
//! reciprocity: swapping the incident and the scattered ray swaps β and β₀
//! with a sign on both). g = 0 is a constant BSDF A/(B + 1), Lambertian with
//! ρ = πA/(B + 1) at every incidence.
//!
//! A finish `abg` reflects the TIS into the lobe, `specular` more as a
//! mirror, and absorbs the rest; load refuses models whose TIS + specular
//! exceeds 1 at any incidence. Numerics: the radial integral
//! F(r) = ∫_0^r t / (B + t^g) dt on a logarithmic grid (2048 points from
//! 1e-8 to 2, Simpson in ln t: relative error ~1e-9), the TIS at 1025
//! values of |β₀| by the angular integral of F to the disk's edge (1024
//! points), linear between them (error ~1e-7 of the TIS).

use glam::DVec3;

use crate::geometry::Frame;
use crate::sampling::Rng;

const RADIAL: usize = 2048;
const R_MIN: f64 = 1e-8;
const R_MAX: f64 = 2.0;
const TIS_POINTS: usize = 1025;
const ANGLES: usize = 1024;
/// Draws before a scattered direction is given up (the lobe's part inside
/// the disk is ≥ 1/8 of it, so 256 misses happen with probability < 1e-14).
const MAX_TRIES: usize = 256;

#[derive(Clone, Debug)]
pub struct Abg {
    pub a: f64,
    pub b: f64,
    pub g: f64,
    /// Mirror-reflected fraction besides the scatter.
    pub specular: f64,
    /// ln r of the radial grid, and F there (without A).
    ln_r: Vec<f64>,
    f: Vec<f64>,
    /// TIS at |β₀| = k / (TIS_POINTS − 1).
    tis: Vec<f64>,
}

impl Abg {
    /// The model, or why not: A ≥ 0, B > 0, 0 ≤ g ≤ 4, 0 ≤ specular ≤ 1,
    /// and TIS + specular ≤ 1 at every incidence.
    pub fn new(a: f64, b: f64, g: f64, specular: f64) -> Result<Abg, String> {
        if !(a.is_finite() && a >= 0.0) {
            return Err(format!("a = {a}: must be ≥ 0"));
        }
        if !(b.is_finite() && b >= 1e-12) {
            return Err(format!(
                "b = {b}: must be ≥ 1e-12 (B = 0 puts an infinite peak at the specular direction)"
            ));
        }
        if !(g.is_finite() && (0.0..=4.0).contains(&g)) {
            return Err(format!("g = {g}: must lie in 0..4"));
        }
        if !(specular.is_finite() && (0.0..=1.0).contains(&specular)) {
            return Err(format!("specular = {specular}: must lie in [0, 1]"));
        }
        // F(r) = ∫_0^r t/(B + t^g) dt, trapezoid in s = ln t (integrand t²/(B + t^g)).
        let (s0, s1) = (R_MIN.ln(), R_MAX.ln());
        let ln_r: Vec<f64> = (0..RADIAL)
            .map(|k| s0 + (s1 - s0) * k as f64 / (RADIAL - 1) as f64)
            .collect();
        let h = |s: f64| {
            let t = s.exp();
            t * t / (b + t.powf(g))
        };
        let mut f = vec![0.0; RADIAL];
        // Below R_MIN the integrand is t/B (t^g ≪ B there, or negligible).
        f[0] = 0.5 * R_MIN * R_MIN / (b + R_MIN.powf(g));
        for k in 1..RADIAL {
            // Simpson in ln t (error ∝ Δs⁴: ~1e-9 relative).
            let (s0, s1) = (ln_r[k - 1], ln_r[k]);
            f[k] = f[k - 1] + (s1 - s0) / 6.0 * (h(s0) + 4.0 * h(0.5 * (s0 + s1)) + h(s1));
        }
        let mut m = Abg {
            a,
            b,
            g,
            specular,
            ln_r,
            f,
            tis: Vec::new(),
        };
        m.tis = (0..TIS_POINTS)
            .map(|k| m.tis_exact(k as f64 / (TIS_POINTS - 1) as f64))
            .collect();
        let (worst, k) = m
            .tis
            .iter()
            .enumerate()
            .map(|(k, &t)| (t, k))
            .fold((0.0, 0), |acc, x| if x.0 > acc.0 { x } else { acc });
        if worst + specular > 1.0 + 1e-9 {
            let theta = (k as f64 / (TIS_POINTS - 1) as f64).asin().to_degrees();
            return Err(format!(
                "reflects {:.4} of the light arriving {theta:.1}° off the normal (TIS {worst:.4} + specular {specular}): more than arrives; lower a or raise b",
                worst + specular
            ));
        }
        Ok(m)
    }

    /// BSDF (1/sr) for scattered and specular projections β, β₀.
    pub fn bsdf(&self, beta: [f64; 2], beta0: [f64; 2]) -> f64 {
        let d = ((beta[0] - beta0[0]).powi(2) + (beta[1] - beta0[1]).powi(2)).sqrt();
        self.a / (self.b + d.powf(self.g))
    }

    /// A ∫_0^r t/(B + t^g) dt.
    fn radial(&self, r: f64) -> f64 {
        if r <= R_MIN {
            return self.a * self.f[0] * (r / R_MIN).powi(2);
        }
        // ln F linear in ln r (exact for a power law, so for the t/B and
        // t^(1−g) ends of the integrand).
        let s = r.min(R_MAX).ln();
        let x = (s - self.ln_r[0]) / (self.ln_r[1] - self.ln_r[0]);
        let k = (x.floor() as usize).min(RADIAL - 2);
        let w = x - k as f64;
        self.a * (self.f[k].ln() + w * (self.f[k + 1] / self.f[k]).ln()).exp()
    }

    /// TIS at |β₀| = b0 by the angular integral: from β₀ along ψ the disk's
    /// edge is at r(ψ) = −b0 cos ψ + √(1 − b0² sin² ψ).
    fn tis_exact(&self, b0: f64) -> f64 {
        let dpsi = 2.0 * std::f64::consts::PI / ANGLES as f64;
        (0..ANGLES)
            .map(|k| {
                let psi = (k as f64 + 0.5) * dpsi;
                let (s, c) = psi.sin_cos();
                let r = -b0 * c + (1.0 - b0 * b0 * s * s).max(0.0).sqrt();
                self.radial(r)
            })
            .sum::<f64>()
            * dpsi
    }

    /// Total integrated scatter for incidence sin θ_i = b0 (0 ≤ b0 ≤ 1).
    #[inline]
    pub fn tis(&self, b0: f64) -> f64 {
        let x = b0.clamp(0.0, 1.0) * (TIS_POINTS - 1) as f64;
        let k = (x.floor() as usize).min(TIS_POINTS - 2);
        let w = x - k as f64;
        self.tis[k] + w * (self.tis[k + 1] - self.tis[k])
    }

    /// A scattered projection β inside the unit disk, with density ∝ the
    /// BSDF there (β₀ + r(cos ψ, sin ψ), r from the radial CDF, ψ uniform,
    /// drawn again while outside); None after MAX_TRIES misses.
    pub fn sample(&self, beta0: [f64; 2], rng: &mut Rng) -> Option<[f64; 2]> {
        let total = self.f[RADIAL - 1];
        for _ in 0..MAX_TRIES {
            let target = rng.uniform() * total;
            let r = if target <= self.f[0] {
                R_MIN * (target / self.f[0]).sqrt()
            } else {
                let k = self
                    .f
                    .partition_point(|&v| v <= target)
                    .clamp(1, RADIAL - 1);
                // The inverse of `radial`'s log–log interpolation.
                let (f0, f1) = (self.f[k - 1], self.f[k]);
                let w = if f1 > f0 {
                    (target / f0).ln() / (f1 / f0).ln()
                } else {
                    0.0
                };
                (self.ln_r[k - 1] + w * (self.ln_r[k] - self.ln_r[k - 1])).exp()
            };
            let (s, c) = (2.0 * std::f64::consts::PI * rng.uniform()).sin_cos();
            let beta = [beta0[0] + r * c, beta0[1] + r * s];
            if beta[0] * beta[0] + beta[1] * beta[1] < 1.0 {
                return Some(beta);
            }
        }
        None
    }

    /// The direction scattered off a face for a ray arriving along `d`, `n`
    /// the face's normal on the arriving side (d·n < 0); None when no draw
    /// landed inside the disk.
    pub fn scatter(&self, d: DVec3, n: DVec3, rng: &mut Rng) -> Option<DVec3> {
        let f = Frame::from_normal(n);
        // The specular direction's tangential part is the arriving one's.
        let beta = self.sample([d.dot(f.s), d.dot(f.t)], rng)?;
        let cos = (1.0 - beta[0] * beta[0] - beta[1] * beta[1])
            .max(0.0)
            .sqrt();
        Some((f.s * beta[0] + f.t * beta[1] + f.n * cos).normalize())
    }

    /// TIS for a ray arriving along `d` at a face of normal `n`.
    #[inline]
    pub fn tis_along(&self, d: DVec3, n: DVec3) -> f64 {
        let c = d.dot(n);
        self.tis((1.0 - c * c).max(0.0).sqrt())
    }

    pub fn describe(&self) -> String {
        format!(
            "abg (A {}, B {}, g {}; TIS {:.4} at normal incidence, {:.4} at 60°; specular {})",
            self.a,
            self.b,
            self.g,
            self.tis(0.0),
            self.tis(60f64.to_radians().sin()),
            self.specular
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn g_zero_is_lambertian_with_rho_pi_a_over_b_plus_one() {
        let m = Abg::new(0.1, 0.2, 0.0, 0.0).unwrap();
        let rho = std::f64::consts::PI * 0.1 / 1.2;
        for b0 in [0.0, 0.3, 0.7, 0.99, 1.0] {
            assert!(
                (m.tis(b0) - rho).abs() < 1e-5 * rho,
                "{b0}: {} vs {rho}",
                m.tis(b0)
            );
        }
        assert_eq!(m.bsdf([0.2, 0.1], [0.5, 0.0]), 0.1 / 1.2);
    }

    #[test]
    fn tis_matches_a_brute_force_integral_over_the_disk() {
        // A narrow lobe (B 1e-3, g 2): the polar-grid TIS against a fine
        // Cartesian midpoint sum of the BSDF over the disk (d²β = cos θ dω).
        let m = Abg::new(2e-3, 1e-3, 2.0, 0.0).unwrap();
        for b0 in [0.0, 0.5, 0.9] {
            let n = 3000;
            let h = 2.0 / n as f64;
            let mut sum = 0.0;
            for i in 0..n {
                for j in 0..n {
                    let beta = [-1.0 + (i as f64 + 0.5) * h, -1.0 + (j as f64 + 0.5) * h];
                    if beta[0] * beta[0] + beta[1] * beta[1] < 1.0 {
                        sum += m.bsdf(beta, [b0, 0.0]) * h * h;
                    }
                }
            }
            let t = m.tis(b0);
            assert!((t - sum).abs() < 2e-3 * sum, "b0 {b0}: {t} vs {sum}");
        }
    }

    #[test]
    fn samples_follow_the_bsdf_chi_square() {
        // A broad lobe at 40° incidence: sampled β in 16 × 16 cells of the
        // square around the disk against the BSDF's integral over each cell's
        // part of the disk (fine midpoint sum), χ² per cell near 1.
        let m = Abg::new(0.05, 0.05, 1.5, 0.0).unwrap();
        let b0 = [40f64.to_radians().sin(), 0.0];
        let mut rng = Rng::stream(4, 4, 4);
        let n = 400_000;
        let cells = 16;
        let mut count = vec![0u64; cells * cells];
        let cell = |b: [f64; 2]| {
            let i = (((b[0] + 1.0) * 0.5 * cells as f64) as usize).min(cells - 1);
            let j = (((b[1] + 1.0) * 0.5 * cells as f64) as usize).min(cells - 1);
            j * cells + i
        };
        for _ in 0..n {
            count[cell(m.sample(b0, &mut rng).unwrap())] += 1;
        }
        let tis = m.tis(b0[0]);
        let sub = 40;
        let (mut chi2, mut dof) = (0.0, 0);
        for c in 0..cells * cells {
            let (i, j) = (c % cells, c / cells);
            let mut p = 0.0;
            let h = 2.0 / (cells * sub) as f64;
            for a in 0..sub {
                for b in 0..sub {
                    let beta = [
                        -1.0 + (i * sub + a) as f64 * h + 0.5 * h,
                        -1.0 + (j * sub + b) as f64 * h + 0.5 * h,
                    ];
                    if beta[0] * beta[0] + beta[1] * beta[1] < 1.0 {
                        p += m.bsdf(beta, b0) * h * h / tis;
                    }
                }
            }
            let e = p * n as f64;
            if e > 20.0 {
                chi2 += (count[c] as f64 - e).powi(2) / e;
                dof += 1;
            }
        }
        let per = chi2 / dof as f64;
        assert!((per - 1.0).abs() < 0.35, "χ²/cell {per} over {dof} cells");
    }

    #[test]
    fn too_much_scatter_is_refused() {
        let e = Abg::new(1.0, 0.1, 0.0, 0.0).unwrap_err();
        assert!(e.contains("more than arrives"), "{e}");
        assert!(Abg::new(0.1, 0.0, 2.0, 0.0).unwrap_err().contains("b = 0"));
        assert!(
            Abg::new(0.01, 0.3, 0.0, 0.99)
                .unwrap_err()
                .contains("specular 0.99")
        );
    }
}
