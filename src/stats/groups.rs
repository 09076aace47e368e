//! Per-batch vectors kept for the jackknife of figures non-linear in the
//! batch means (tally/resample.rs), in bounded memory: while a run has at
//! most 2·MAX_GROUPS batches each is its own group; beyond, neighbouring
//! groups are summed pairwise, so a group holds `size` consecutive batches
//! (a power of two) and at most 2·MAX_GROUPS groups are stored, however
//! long an open-ended run goes. Sums of equal numbers of batches are
//! independent, identically distributed estimates, so the grouped jackknife
//! over them is the jackknife of the run (with fewer degrees of freedom);
//! the batches since the last full group form one partial group. For a
//! figure homogeneous of degree 0 in the vector (a ratio) the group sums
//! serve as well as the means.

/// Groups stored before neighbours are merged pairwise.
pub const MAX_GROUPS: usize = 256;

#[derive(Clone, Debug, Default)]
pub struct BatchGroups {
    /// Full groups of `size` batches each, in batch order.
    full: Vec<Vec<f64>>,
    /// The batches since the last full group, summed, and their count.
    partial: Option<(Vec<f64>, usize)>,
    size: usize,
}

impl BatchGroups {
    pub fn push(&mut self, v: Vec<f64>) {
        let size = self.size.max(1);
        let (sum, n) = match self.partial.take() {
            Some((mut s, n)) => {
                s.iter_mut().zip(&v).for_each(|(a, b)| *a += b);
                (s, n + 1)
            }
            None => (v, 1),
        };
        if n < size {
            self.partial = Some((sum, n));
            return;
        }
        self.size = size;
        if self.full.len() == 2 * MAX_GROUPS {
            // Full: pair the stored groups up; the group just completed is
            // half of the next one.
            self.full = self
                .full
                .chunks(2)
                .map(|p| p[0].iter().zip(&p[1]).map(|(a, b)| a + b).collect())
                .collect();
            self.size = 2 * size;
            self.partial = Some((sum, size));
            return;
        }
        self.full.push(sum);
    }

    /// The groups: the full ones, then the partial one if any.
    pub fn groups(&self) -> Vec<Vec<f64>> {
        let mut g = self.full.clone();
        g.extend(self.partial.iter().map(|(s, _)| s.clone()));
        g
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Up to 2·MAX_GROUPS batches are kept one by one; beyond, the stored
    /// groups stay bounded and still sum to the run's total.
    #[test]
    fn groups_stay_bounded_and_keep_the_total() {
        let mut g = BatchGroups::default();
        for b in 0..2 * MAX_GROUPS {
            g.push(vec![b as f64, 1.0]);
        }
        assert_eq!(g.groups().len(), 2 * MAX_GROUPS);
        assert_eq!(g.groups()[7], vec![7.0, 1.0]);
        let n = 10_000;
        for b in 2 * MAX_GROUPS..n {
            g.push(vec![b as f64, 1.0]);
        }
        let groups = g.groups();
        assert!(groups.len() <= 2 * MAX_GROUPS + 1, "{}", groups.len());
        let total: f64 = groups.iter().map(|v| v[1]).sum();
        assert_eq!(total, n as f64);
        let sum: f64 = groups.iter().map(|v| v[0]).sum();
        assert_eq!(sum, (n * (n - 1) / 2) as f64);
        // Full groups hold equal numbers of batches.
        let sizes: Vec<f64> = groups[..groups.len() - 1].iter().map(|v| v[1]).collect();
        assert!(sizes.iter().all(|&s| s == sizes[0]), "{sizes:?}");
    }
}
