//! A tabulated angular distribution p(θ) over the sphere, piecewise linear in
//! θ between the given nodes, normalized so ∫ p dω = 1. Used for tabulated
//! phase functions and LED intensity tables. Sampling is exact: a cell is
//! chosen from the exact cell masses ∫(a + bθ) sinθ dθ, then θ within it by
//! rejection from the sinθ-proportional proposal (cosθ uniform in the cell).

use super::Rng;

#[derive(Clone, Debug)]
pub struct AngularTable {
    theta: Vec<f64>,
    /// Normalized density, 1/sr.
    p: Vec<f64>,
    cdf: Vec<f64>,
    mean_cos: f64,
}

/// ∫_{θ0}^{θ1} (a + b θ) sinθ dθ with the antiderivative −a cosθ + b (sinθ − θ cosθ).
fn cell_mass(t0: f64, t1: f64, p0: f64, p1: f64) -> f64 {
    let b = (p1 - p0) / (t1 - t0);
    let a = p0 - b * t0;
    let f = |t: f64| -a * t.cos() + b * (t.sin() - t * t.cos());
    (f(t1) - f(t0)).max(0.0)
}

impl AngularTable {
    /// `theta` in radians, strictly increasing within [0, π]; `value` ≥ 0,
    /// any normalization. Returns None when the table has no mass.
    pub fn new(theta: Vec<f64>, value: Vec<f64>) -> Option<AngularTable> {
        if theta.len() < 2 || theta.len() != value.len() {
            return None;
        }
        let mut cdf = vec![0.0];
        for i in 1..theta.len() {
            let m = cell_mass(theta[i - 1], theta[i], value[i - 1], value[i]);
            cdf.push(cdf[i - 1] + m);
        }
        let total = 2.0 * std::f64::consts::PI * *cdf.last()?;
        if !(total > 0.0 && total.is_finite()) {
            return None;
        }
        let p: Vec<f64> = value.iter().map(|v| v / total).collect();
        let last = *cdf.last()?;
        for c in cdf.iter_mut() {
            *c /= last;
        }
        let mut t = AngularTable {
            theta,
            p,
            cdf,
            mean_cos: 0.0,
        };
        // Mean cosine by fine quadrature (load time only).
        let n = 20_000;
        let mut acc = 0.0;
        for k in 0..n {
            let th = std::f64::consts::PI * (k as f64 + 0.5) / n as f64;
            acc += t.eval_theta(th) * th.cos() * th.sin();
        }
        t.mean_cos = acc * 2.0 * std::f64::consts::PI * std::f64::consts::PI / n as f64;
        Some(t)
    }

    /// Density (1/sr) at polar angle θ; zero outside the tabulated range.
    pub fn eval_theta(&self, th: f64) -> f64 {
        let n = self.theta.len();
        if th < self.theta[0] || th > self.theta[n - 1] {
            return 0.0;
        }
        let i = self.theta.partition_point(|&x| x <= th).clamp(1, n - 1);
        let f = (th - self.theta[i - 1]) / (self.theta[i] - self.theta[i - 1]);
        self.p[i - 1] + (self.p[i] - self.p[i - 1]) * f
    }

    pub fn eval(&self, cos_theta: f64) -> f64 {
        self.eval_theta(cos_theta.clamp(-1.0, 1.0).acos())
    }

    pub fn mean_cosine(&self) -> f64 {
        self.mean_cos
    }

    /// Sample cosθ.
    pub fn sample_cos(&self, rng: &mut Rng) -> f64 {
        let n = self.cdf.len();
        let u = rng.uniform();
        let i = self.cdf.partition_point(|&c| c <= u).clamp(1, n - 1);
        let (t0, t1) = (self.theta[i - 1], self.theta[i]);
        let (p0, p1) = (self.p[i - 1], self.p[i]);
        let pmax = p0.max(p1);
        let (c0, c1) = (t0.cos(), t1.cos());
        loop {
            let c = c1 + (c0 - c1) * rng.uniform();
            let th = c.clamp(-1.0, 1.0).acos().clamp(t0, t1);
            let p = p0 + (p1 - p0) * (th - t0) / (t1 - t0);
            if rng.uniform() * pmax <= p {
                return c;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn integrate(t: &AngularTable) -> f64 {
        let n = 20_000;
        let pi = std::f64::consts::PI;
        (0..n)
            .map(|k| {
                let th = pi * (k as f64 + 0.5) / n as f64;
                t.eval_theta(th) * th.sin()
            })
            .sum::<f64>()
            * 2.0
            * pi
            * pi
            / n as f64
    }

    #[test]
    fn normalized_and_sampled_consistently() {
        let pi = std::f64::consts::PI;
        // A forward spike on a flat floor.
        let theta = vec![0.0, 0.05, 0.2, pi / 2.0, pi];
        let t = AngularTable::new(theta, vec![50.0, 20.0, 1.0, 0.5, 0.5]).unwrap();
        assert!((integrate(&t) - 1.0).abs() < 1e-6);
        // Sample mean of cosθ against the quadrature mean cosine.
        let mut rng = Rng::stream(3, 0, 0);
        let m = 200_000;
        let samples: Vec<f64> = (0..m).map(|_| t.sample_cos(&mut rng)).collect();
        let mean = samples.iter().sum::<f64>() / m as f64;
        let var = samples.iter().map(|c| (c - mean).powi(2)).sum::<f64>() / (m - 1) as f64;
        assert!((mean - t.mean_cosine()).abs() < 4.0 * (var / m as f64).sqrt() + 1e-4);
        // Histogram over cosθ bins against exact bin masses.
        let bins = 20;
        let mut h = vec![0usize; bins];
        for c in &samples {
            h[(((1.0 - c) / 2.0 * bins as f64) as usize).min(bins - 1)] += 1;
        }
        for (b, &count) in h.iter().enumerate() {
            let (c_hi, c_lo) = (
                1.0 - 2.0 * b as f64 / bins as f64,
                1.0 - 2.0 * (b + 1) as f64 / bins as f64,
            );
            let k = 2000;
            let mass: f64 = (0..k)
                .map(|j| {
                    let c = c_lo + (c_hi - c_lo) * (j as f64 + 0.5) / k as f64;
                    t.eval(c)
                })
                .sum::<f64>()
                * (c_hi - c_lo)
                / k as f64
                * 2.0
                * pi;
            let e = mass * m as f64;
            assert!(
                (count as f64 - e).abs() <= 4.0 * e.sqrt() + 3.0,
                "bin {b}: {count} vs {e}"
            );
        }
    }

    #[test]
    fn empty_table_is_rejected() {
        assert!(AngularTable::new(vec![0.0, 1.0], vec![0.0, 0.0]).is_none());
    }
}
