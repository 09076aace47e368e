//! A measured isotropic BRDF as a table f(θ_in, θ_out, Δφ) (1/sr): what a
//! goniometric scatterometer gives for a reflector sheet, an ink or a matte
//! film. Δφ is the azimuth of the scattered ray from the specular one's (0:
//! forward, on the specular side; 180°: back toward the source), 0…180°
//! (isotropic: f(Δφ) = f(−Δφ)).
//!
//! The model traced: linear in θ_in between the table's incidence angles,
//! and, at each of them, constant over each cell between neighbouring
//! (θ_out, Δφ) nodes at the mean of its four corners. That model is sampled
//! exactly — the incidence table by its share of the interpolated scatter,
//! a cell by its mass f̄ Δ(sin²θ)/2 · 2Δφ, then sin²θ and φ uniform in it
//! (d²β = cos θ dω is uniform in sin²θ and φ) — and its total integrated
//! scatter TIS(θ_in) is the same sum, so weights and directions agree. Load
//! refuses a table whose TIS exceeds 1 at any incidence, or that is not
//! reciprocal: f(a, b, Δφ) against f(b, a, Δφ) where both are nodes, more
//! than 20 % apart (values above 5 % of the peak).

use glam::DVec3;

use crate::geometry::Frame;
use crate::sampling::Rng;

#[derive(Clone, Debug, PartialEq)]
pub struct BsdfTable {
    pub file: String,
    /// Incidence angles (radians, increasing, from 0 … < 90°).
    theta_in: Vec<f64>,
    /// Scattered polar angles and azimuths from the specular (radians).
    theta_out: Vec<f64>,
    dphi: Vec<f64>,
    /// Per incidence: the cells' cumulative mass (row-major θ_out, Δφ; the
    /// last entry is the TIS there).
    cdf: Vec<Vec<f64>>,
}

impl BsdfTable {
    /// From (θ_in, θ_out, Δφ in degrees, f in 1/sr) rows covering a full
    /// grid; the message names what is wrong (the caller adds the file).
    pub fn new(rows: &[[f64; 4]], file: String) -> Result<BsdfTable, String> {
        let axis = |k: usize| {
            let mut v: Vec<f64> = rows.iter().map(|r| r[k]).collect();
            v.sort_by(f64::total_cmp);
            v.dedup();
            v
        };
        let (ti, to, dp) = (axis(0), axis(1), axis(2));
        for (name, v, hi) in [
            ("theta_in_deg", &ti, 90.0),
            ("theta_out_deg", &to, 90.0),
            ("dphi_deg", &dp, 180.0),
        ] {
            if v.len() < 2 {
                return Err(format!("{name}: needs at least 2 distinct values"));
            }
            if v[0] < 0.0 || v[v.len() - 1] > hi || v.iter().any(|x| !x.is_finite()) {
                return Err(format!("{name}: values must lie in 0..{hi}°"));
            }
        }
        if ti[0] != 0.0 || to[0] != 0.0 || *to.last().unwrap_or(&0.0) != 90.0 {
            return Err("theta_in_deg must start at 0 and theta_out_deg run from 0 to 90 (the whole hemisphere)".into());
        }
        if dp[0] != 0.0 || *dp.last().unwrap_or(&0.0) != 180.0 {
            return Err(
                "dphi_deg must run from 0 to 180 (isotropic: the other half mirrors it)".into(),
            );
        }
        if rows.len() != ti.len() * to.len() * dp.len() {
            return Err(format!(
                "{} rows, but the angles make a grid of {} × {} × {} = {}: every combination once",
                rows.len(),
                ti.len(),
                to.len(),
                dp.len(),
                ti.len() * to.len() * dp.len()
            ));
        }
        let idx = |v: &[f64], x: f64| v.partition_point(|&y| y < x);
        let mut f = vec![f64::NAN; rows.len()];
        let at = |i: usize, j: usize, k: usize| (i * to.len() + j) * dp.len() + k;
        for (n, r) in rows.iter().enumerate() {
            if !(r[3].is_finite() && r[3] >= 0.0) {
                return Err(format!("row {}: brdf {} must be ≥ 0", n + 1, r[3]));
            }
            let c = at(idx(&ti, r[0]), idx(&to, r[1]), idx(&dp, r[2]));
            if !f[c].is_nan() {
                return Err(format!(
                    "row {}: ({}, {}, {}) given twice",
                    n + 1,
                    r[0],
                    r[1],
                    r[2]
                ));
            }
            f[c] = r[3];
        }
        // Reciprocity where (a, b) and (b, a) are both nodes.
        let peak = f.iter().copied().fold(0.0, f64::max);
        for (i, &a) in ti.iter().enumerate() {
            for (j, &b) in to.iter().enumerate() {
                let (Ok(i2), Ok(j2)) = (
                    ti.binary_search_by(|x| x.total_cmp(&b)),
                    to.binary_search_by(|x| x.total_cmp(&a)),
                ) else {
                    continue;
                };
                for (k, &p) in dp.iter().enumerate() {
                    let (x, y) = (f[at(i, j, k)], f[at(i2, j2, k)]);
                    if x.max(y) > 0.05 * peak && (x - y).abs() > 0.2 * x.max(y) {
                        return Err(format!(
                            "not reciprocal: f({a}°, {b}°, {p}°) = {x} but f({b}°, {a}°, {p}°) = {y} (more than 20 % apart)"
                        ));
                    }
                }
            }
        }
        let rad = |v: &[f64]| v.iter().map(|x| x.to_radians()).collect::<Vec<_>>();
        let (theta_in, theta_out, dphi) = (rad(&ti), rad(&to), rad(&dp));
        let mut cdf = Vec::with_capacity(ti.len());
        for i in 0..ti.len() {
            let mut acc = 0.0;
            let mut c = Vec::with_capacity((to.len() - 1) * (dp.len() - 1));
            for j in 0..to.len() - 1 {
                let band = 0.5 * (theta_out[j + 1].sin().powi(2) - theta_out[j].sin().powi(2));
                for k in 0..dp.len() - 1 {
                    let mean = 0.25
                        * (f[at(i, j, k)]
                            + f[at(i, j + 1, k)]
                            + f[at(i, j, k + 1)]
                            + f[at(i, j + 1, k + 1)]);
                    // Both halves of the circle: 2Δφ.
                    acc += mean * band * 2.0 * (dphi[k + 1] - dphi[k]);
                    c.push(acc);
                }
            }
            if acc > 1.0 + 1e-6 {
                return Err(format!(
                    "reflects {acc:.4} of the light arriving {}° off the normal: more than arrives",
                    ti[i]
                ));
            }
            cdf.push(c);
        }
        Ok(BsdfTable {
            file,
            theta_in,
            theta_out,
            dphi,
            cdf,
        })
    }

    /// The incidence tables around θ and the weight of the upper one.
    fn bracket(&self, theta: f64) -> (usize, f64) {
        let n = self.theta_in.len();
        if theta >= self.theta_in[n - 1] {
            return (n - 2, 1.0);
        }
        let i = self
            .theta_in
            .partition_point(|&t| t <= theta)
            .clamp(1, n - 1)
            - 1;
        let w = (theta - self.theta_in[i]) / (self.theta_in[i + 1] - self.theta_in[i]);
        (i, w.clamp(0.0, 1.0))
    }

    fn tis_of(&self, i: usize) -> f64 {
        *self.cdf[i].last().unwrap_or(&0.0)
    }

    /// TIS for a ray arriving along `d` at a face of normal `n` (beyond the
    /// table's last incidence, the last table's).
    pub fn tis_along(&self, d: DVec3, n: DVec3) -> f64 {
        let theta = (-d.dot(n)).clamp(-1.0, 1.0).abs().acos();
        let (i, w) = self.bracket(theta);
        (1.0 - w) * self.tis_of(i) + w * self.tis_of(i + 1)
    }

    /// The scattered direction for a ray arriving along `d`, `n` the normal
    /// on the arriving side (d·n < 0).
    pub fn scatter(&self, d: DVec3, n: DVec3, rng: &mut Rng) -> Option<DVec3> {
        let theta = (-d.dot(n)).clamp(-1.0, 1.0).abs().acos();
        let (i, w) = self.bracket(theta);
        let (a, b) = ((1.0 - w) * self.tis_of(i), w * self.tis_of(i + 1));
        if !(a + b > 0.0) {
            return None;
        }
        let table = if rng.uniform() * (a + b) < a {
            i
        } else {
            i + 1
        };
        let c = &self.cdf[table];
        let total = *c.last()?;
        let u = rng.uniform() * total;
        let cell = c.partition_point(|&x| x <= u).min(c.len() - 1);
        let nk = self.dphi.len() - 1;
        let (j, k) = (cell / nk, cell % nk);
        let (s0, s1) = (
            self.theta_out[j].sin().powi(2),
            self.theta_out[j + 1].sin().powi(2),
        );
        let sin2 = s0 + rng.uniform() * (s1 - s0);
        let phi = self.dphi[k] + rng.uniform() * (self.dphi[k + 1] - self.dphi[k]);
        let phi = if rng.uniform() < 0.5 { phi } else { -phi };
        // The specular direction's tangential part is the arriving one's.
        let tang = d - d.dot(n) * n;
        let e1 = if tang.length_squared() > 1e-24 {
            tang.normalize()
        } else {
            Frame::from_normal(n).s
        };
        let e2 = n.cross(e1);
        let (sin_t, cos_t) = (sin2.sqrt(), (1.0 - sin2).max(0.0).sqrt());
        let (sp, cp) = phi.sin_cos();
        Some((e1 * (sin_t * cp) + e2 * (sin_t * sp) + n * cos_t).normalize())
    }

    pub fn describe(&self) -> String {
        format!(
            "table {} ({} incidences, {} × {} scattered nodes; TIS {:.4} at normal incidence, {:.4} at the last, {:.0}°)",
            self.file,
            self.theta_in.len(),
            self.theta_out.len(),
            self.dphi.len(),
            self.tis_of(0),
            self.tis_of(self.theta_in.len() - 1),
            self.theta_in[self.theta_in.len() - 1].to_degrees()
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A grid of f(θi, θo, Δφ) from a function.
    pub(crate) fn grid(
        f: impl Fn(f64, f64, f64) -> f64,
        ti: &[f64],
        to: &[f64],
        dp: &[f64],
    ) -> Vec<[f64; 4]> {
        let mut rows = Vec::new();
        for &a in ti {
            for &b in to {
                for &p in dp {
                    rows.push([a, b, p, f(a, b, p)]);
                }
            }
        }
        rows
    }

    fn steps(to: f64, n: usize) -> Vec<f64> {
        (0..=n).map(|k| to * k as f64 / n as f64).collect()
    }

    #[test]
    fn a_constant_brdf_is_lambertian() {
        let rho = 0.7;
        let rows = grid(
            |_, _, _| rho / std::f64::consts::PI,
            &steps(80.0, 8),
            &steps(90.0, 9),
            &steps(180.0, 6),
        );
        let t = BsdfTable::new(&rows, "flat.csv".into()).unwrap();
        let n = DVec3::Z;
        for deg in [0.0, 35.0, 80.0, 89.0] {
            let d = DVec3::new(
                f64::sin(f64::to_radians(deg)),
                0.0,
                -f64::cos(f64::to_radians(deg)),
            );
            assert!((t.tis_along(d, n) - rho).abs() < 1e-12, "{deg}°");
        }
        // Directions cosine-distributed: ⟨cos θ⟩ = 2/3, ⟨sin²θ⟩ = 1/2.
        let mut rng = Rng::stream(1, 2, 3);
        let (mut c, m) = (0.0, 100_000);
        for _ in 0..m {
            let o = t.scatter(DVec3::new(0.6, 0.0, -0.8), n, &mut rng).unwrap();
            assert!(o.z >= 0.0);
            c += o.z;
        }
        let mean = c / m as f64;
        assert!(
            (mean - 2.0 / 3.0).abs() < 4.0 * (1.0f64 / 18.0 / m as f64).sqrt(),
            "{mean}"
        );
    }

    #[test]
    fn a_forward_lobe_scatters_toward_the_specular_side() {
        // f larger at Δφ = 0 (the specular side) than at 180°.
        let f = |_: f64, _: f64, p: f64| 0.05 + 0.1 * (1.0 + p.to_radians().cos());
        let rows = grid(f, &steps(80.0, 8), &steps(90.0, 9), &steps(180.0, 6));
        let t = BsdfTable::new(&rows, "lobe.csv".into()).unwrap();
        let mut rng = Rng::stream(5, 5, 5);
        let d = DVec3::new(0.5, 0.0, -(0.75f64).sqrt());
        let forward = (0..20_000)
            .filter(|_| t.scatter(d, DVec3::Z, &mut rng).unwrap().x > 0.0)
            .count();
        assert!(forward > 12_000, "{forward} of 20000 on the specular side");
    }

    #[test]
    fn refuses_tables_that_create_light_or_break_reciprocity() {
        let rows = grid(
            |_, _, _| 0.5,
            &steps(80.0, 8),
            &steps(90.0, 9),
            &steps(180.0, 6),
        );
        assert!(
            BsdfTable::new(&rows, "x".into())
                .unwrap_err()
                .contains("more than arrives")
        );
        let skew = |a: f64, b: f64, _: f64| 0.1 + 0.1 * (a - b).max(0.0) / 90.0;
        let rows = grid(skew, &steps(90.0, 9), &steps(90.0, 9), &steps(180.0, 6));
        assert!(
            BsdfTable::new(&rows, "x".into())
                .unwrap_err()
                .contains("not reciprocal")
        );
        let mut rows = grid(
            |_, _, _| 0.1,
            &steps(80.0, 8),
            &steps(90.0, 9),
            &steps(180.0, 6),
        );
        rows.pop();
        assert!(
            BsdfTable::new(&rows, "x".into())
                .unwrap_err()
                .contains("every combination once")
        );
    }
}
