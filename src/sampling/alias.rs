//! Discrete sampling in O(1): Walker's alias method, built by Vose's
//! algorithm (M. D. Vose, "A linear algorithm for generating random numbers
//! with a given distribution", IEEE Trans. Softw. Eng. 17, 1991). Each of the
//! n columns holds probability mass 1/n, split between its own index (share
//! `prob`) and one alias.

use super::Rng;

#[derive(Clone)]
pub struct AliasTable {
    /// The share of column i that stays with i (f32: a bias below 1e-7 of a
    /// column's mass, for half the memory of f64 on a 20-million-ray file).
    prob: Vec<f32>,
    alias: Vec<u32>,
}

impl AliasTable {
    /// The table for weights ≥ 0 (finite, not all zero, at most u32::MAX
    /// entries); `None` otherwise.
    pub fn new(weights: &[f64]) -> Option<AliasTable> {
        let n = weights.len();
        if n == 0 || n > u32::MAX as usize || weights.iter().any(|w| !(w.is_finite() && *w >= 0.0))
        {
            return None;
        }
        let total: f64 = weights.iter().sum();
        if !(total > 0.0) {
            return None;
        }
        // Scaled so that the mean column holds 1.
        let mut scaled: Vec<f64> = weights.iter().map(|w| w * n as f64 / total).collect();
        let mut prob = vec![1.0f32; n];
        let mut alias: Vec<u32> = (0..n as u32).collect();
        let (mut small, mut large): (Vec<u32>, Vec<u32>) =
            (0..n as u32).partition(|&i| scaled[i as usize] < 1.0);
        while let (Some(&s), Some(&l)) = (small.last(), large.last()) {
            small.pop();
            prob[s as usize] = scaled[s as usize] as f32;
            alias[s as usize] = l;
            // The large column gives away what fills the small one.
            scaled[l as usize] -= 1.0 - scaled[s as usize];
            if scaled[l as usize] < 1.0 {
                large.pop();
                small.push(l);
            }
        }
        // What remains in either list holds 1 up to rounding: it keeps itself.
        Some(AliasTable { prob, alias })
    }

    /// An index with probability weight[i] / Σ weight.
    #[inline]
    pub fn sample(&self, rng: &mut Rng) -> usize {
        let n = self.prob.len();
        let i = ((rng.uniform() * n as f64) as usize).min(n - 1);
        if (rng.uniform() as f32) < self.prob[i] {
            i
        } else {
            self.alias[i] as usize
        }
    }

    /// The probability the table gives index i (for tests).
    pub fn probability(&self, i: usize) -> f64 {
        let n = self.prob.len() as f64;
        let mut p = self.prob[i] as f64 / n;
        for (j, &a) in self.alias.iter().enumerate() {
            if a as usize == i && j != i {
                p += (1.0 - self.prob[j] as f64) / n;
            }
        }
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_reproduces_the_weights() {
        let w = [0.0, 1.0, 3.0, 0.5, 10.0, 2.5, 0.0, 7.0];
        let total: f64 = w.iter().sum();
        let t = AliasTable::new(&w).unwrap();
        for (i, wi) in w.iter().enumerate() {
            assert!((t.probability(i) - wi / total).abs() < 1e-6, "index {i}");
        }
    }

    #[test]
    fn sampled_frequencies_pass_chi_square() {
        let w = [1.0, 2.0, 0.25, 4.0, 0.75];
        let total: f64 = w.iter().sum();
        let t = AliasTable::new(&w).unwrap();
        let mut rng = Rng::stream(3, 1, 4);
        let n = 200_000;
        let mut count = [0u64; 5];
        for _ in 0..n {
            count[t.sample(&mut rng)] += 1;
        }
        let chi2: f64 = (0..5)
            .map(|i| {
                let e = n as f64 * w[i] / total;
                (count[i] as f64 - e).powi(2) / e
            })
            .sum();
        // 4 degrees of freedom: P(χ² > 18.5) ≈ 0.001.
        assert!(chi2 < 18.5, "χ² = {chi2}");
    }

    #[test]
    fn refuses_what_is_not_a_distribution() {
        assert!(AliasTable::new(&[]).is_none());
        assert!(AliasTable::new(&[0.0, 0.0]).is_none());
        assert!(AliasTable::new(&[1.0, -1.0]).is_none());
        assert!(AliasTable::new(&[1.0, f64::NAN]).is_none());
    }
}
