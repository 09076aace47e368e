//! Batch statistics: each batch is an independent estimate of every output;
//! the result is their mean and the standard error of that mean,
//! SE = s/√B with s² the sample variance over B batches (Welford's update,
//! merged in batch order so the result does not depend on thread count).

pub mod groups;
pub mod sample_points;

use serde::{Deserialize, Serialize};

/// A mean and its standard error. JSON writes a non-finite value as null;
/// reading turns null back into NaN.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    #[serde(deserialize_with = "nan_if_null")]
    pub mean: f64,
    #[serde(deserialize_with = "nan_if_null")]
    pub std_err: f64,
}

/// A number, or NaN where JSON holds null (serde_json writes NaN and ±inf as null).
pub fn nan_if_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

impl Estimate {
    pub fn scaled(self, k: f64) -> Estimate {
        Estimate {
            mean: self.mean * k,
            std_err: self.std_err * k.abs(),
        }
    }
}

#[derive(Clone, Debug)]
pub struct BatchStats {
    n: u64,
    mean: Vec<f64>,
    m2: Vec<f64>,
}

impl BatchStats {
    pub fn new(len: usize) -> BatchStats {
        BatchStats {
            n: 0,
            mean: vec![0.0; len],
            m2: vec![0.0; len],
        }
    }

    pub fn batches(&self) -> u64 {
        self.n
    }

    pub fn push(&mut self, x: &[f64]) {
        assert_eq!(x.len(), self.mean.len(), "batch tally length");
        self.n += 1;
        let n = self.n as f64;
        for i in 0..x.len() {
            let d = x[i] - self.mean[i];
            self.mean[i] += d / n;
            self.m2[i] += d * (x[i] - self.mean[i]);
        }
    }

    pub fn get(&self, i: usize) -> Estimate {
        let se = if self.n > 1 {
            (self.m2[i].max(0.0) / ((self.n - 1) as f64 * self.n as f64)).sqrt()
        } else {
            f64::NAN
        };
        Estimate {
            mean: self.mean[i],
            std_err: se,
        }
    }

    pub fn means(&self) -> &[f64] {
        &self.mean
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_and_standard_error_of_known_batches() {
        let mut s = BatchStats::new(1);
        for x in [1.0, 2.0, 3.0, 4.0] {
            s.push(&[x]);
        }
        let e = s.get(0);
        assert_eq!(e.mean, 2.5);
        // sample variance 5/3, SE = sqrt(5/3/4)
        assert!((e.std_err - (5.0f64 / 12.0).sqrt()).abs() < 1e-15);
    }
}
