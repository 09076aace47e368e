//! Error bars of figures that are non-linear in a map's batch means (ratios,
//! extremes, chromaticities): the jackknife over leave-one-batch-out means
//! for the standard error, and the bootstrap over batches for the bias that
//! cell noise gives an extreme (results/uniformity.rs `BiasCorrected`).
//! Here, beside the batch statistics, because stop rules use it too.

use super::Estimate;
use crate::sampling::Rng;

/// Bootstrap resamples per map.
pub const BOOTSTRAP_RESAMPLES: usize = 256;

/// Figures θ = f(mean of the batches) with their resampling statistics.
pub struct Resampled {
    /// θ̂ of the mean of all batches.
    pub full: Vec<f64>,
    /// Jackknife standard errors.
    pub jackknife_se: Vec<f64>,
    /// Mean and SD of θ* over the bootstrap resamples (empty without one).
    boot_mean: Vec<f64>,
    boot_sd: Vec<f64>,
}

/// θ = f(mean) over `batches` (each a vector of one length), its jackknife
/// SE, and with `rng` its bootstrap over batches (BOOTSTRAP_RESAMPLES
/// resamples of the batches with replacement).
pub fn over_batches(
    batches: &[Vec<f64>],
    f: impl Fn(&[f64]) -> Vec<f64>,
    rng: Option<&mut Rng>,
) -> Resampled {
    let b = batches.len();
    let len = batches.first().map_or(0, Vec::len);
    let mut total = vec![0.0; len];
    for v in batches {
        for (t, x) in total.iter_mut().zip(v) {
            *t += x;
        }
    }
    let full = f(&total.iter().map(|t| t / b as f64).collect::<Vec<_>>());
    let k_len = full.len();
    // The jackknife over leave-one-batch-out means.
    let loo: Vec<Vec<f64>> = batches
        .iter()
        .map(|v| {
            let mean: Vec<f64> = total
                .iter()
                .zip(v)
                .map(|(t, x)| (t - x) / (b - 1) as f64)
                .collect();
            f(&mean)
        })
        .collect();
    let jackknife_se = (0..k_len)
        .map(|k| {
            let avg = loo.iter().map(|x| x[k]).sum::<f64>() / b as f64;
            ((b - 1) as f64 / b as f64 * loo.iter().map(|x| (x[k] - avg).powi(2)).sum::<f64>())
                .sqrt()
        })
        .collect();
    let (mut boot_mean, mut boot_sd) = (Vec::new(), Vec::new());
    if let Some(rng) = rng {
        let mut sum = vec![0.0; k_len];
        let mut sum2 = vec![0.0; k_len];
        let mut map = vec![0.0; len];
        for _ in 0..BOOTSTRAP_RESAMPLES {
            map.fill(0.0);
            for _ in 0..b {
                let pick = ((rng.uniform() * b as f64) as usize).min(b - 1);
                for (m, v) in map.iter_mut().zip(&batches[pick]) {
                    *m += v;
                }
            }
            for m in map.iter_mut() {
                *m /= b as f64;
            }
            for (k, x) in f(&map).into_iter().enumerate() {
                sum[k] += x;
                sum2[k] += x * x;
            }
        }
        let n = BOOTSTRAP_RESAMPLES as f64;
        for k in 0..k_len {
            let mean = sum[k] / n;
            boot_mean.push(mean);
            boot_sd.push(
                ((sum2[k] / n - mean * mean) * n / (n - 1.0))
                    .max(0.0)
                    .sqrt(),
            );
        }
    }
    Resampled {
        full,
        jackknife_se,
        boot_mean,
        boot_sd,
    }
}

impl Resampled {
    /// θ̂_k ± its jackknife SE.
    pub fn raw(&self, k: usize) -> Estimate {
        Estimate {
            mean: self.full[k],
            std_err: self.jackknife_se[k],
        }
    }

    /// θ̂_k less its noise bias: bias = scale · (mean θ* − θ̂), scale
    /// 1/(√2 − 1) for an extreme and 1 for a variance-like figure, with
    /// SE = √(SD*² + bias²) (results/uniformity.rs `BiasCorrected`).
    pub fn corrected(&self, k: usize, scale: f64) -> Estimate {
        let bias = scale * (self.boot_mean[k] - self.full[k]);
        Estimate {
            mean: self.full[k] - bias,
            std_err: (self.boot_sd[k] * self.boot_sd[k] + bias * bias).sqrt(),
        }
    }
}

/// The bias scale of an extreme of noisy cells (min, max, their ratios).
pub const EXTREME: f64 = 1.0 / (std::f64::consts::SQRT_2 - 1.0);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::groups::BatchGroups;

    /// The grouped jackknife (stats/groups.rs: a long run's batches summed in
    /// groups) gives the ratio and its SE of the ungrouped one: 5000 batches
    /// of a ratio a/b with 10 % noise, kept as at most 513 groups.
    #[test]
    fn grouped_batches_give_the_ratio_and_its_error() {
        let mut rng = Rng::stream(11, 0, 0);
        let mut gauss = || {
            (-2.0 * rng.uniform_open0().ln()).sqrt()
                * (2.0 * std::f64::consts::PI * rng.uniform()).cos()
        };
        let batches: Vec<Vec<f64>> = (0..5000)
            .map(|_| vec![1.0 + 0.1 * gauss(), 2.0 + 0.2 * gauss()])
            .collect();
        let mut groups = BatchGroups::default();
        for v in &batches {
            groups.push(v.clone());
        }
        let g = groups.groups();
        assert!(g.len() <= 513);
        let ratio = |v: &[f64]| vec![v[0] / v[1]];
        let (all, grouped) = (
            over_batches(&batches, ratio, None),
            over_batches(&g, ratio, None),
        );
        assert!((all.full[0] - grouped.full[0]).abs() < 1e-12);
        let r = grouped.jackknife_se[0] / all.jackknife_se[0];
        assert!((0.85..1.15).contains(&r), "grouped SE / SE = {r}");
    }
}
