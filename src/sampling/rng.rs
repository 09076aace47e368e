//! Random streams. A stream is derived from (seed, stream key) only — never
//! from the thread — so results are bit-identical whatever the thread count.
//! Generator: xoshiro256++ (Blackman & Vigna 2021) from `rand_xoshiro`; the
//! 64-bit key is mixed with SplitMix64 before seeding.

use rand_core::{Rng as _, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

pub struct Rng(Xoshiro256PlusPlus);

/// SplitMix64 finalizer (Steele, Lea & Flood 2014).
#[inline]
pub fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl Rng {
    /// The stream for (seed, pass, batch): independent for each triple.
    pub fn stream(seed: u64, pass: u64, batch: u64) -> Rng {
        let key = splitmix64(splitmix64(splitmix64(seed) ^ pass) ^ batch);
        Rng(Xoshiro256PlusPlus::seed_from_u64(key))
    }

    /// Uniform in [0, 1) with 53 random bits.
    #[inline]
    pub fn uniform(&mut self) -> f64 {
        (self.0.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in (0, 1]: safe under ln().
    #[inline]
    pub fn uniform_open0(&mut self) -> f64 {
        ((self.0.next_u64() >> 11) + 1) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_are_reproducible_and_distinct() {
        let a: Vec<f64> = (0..4)
            .map({
                let mut r = Rng::stream(7, 0, 3);
                move |_| r.uniform()
            })
            .collect();
        let b: Vec<f64> = (0..4)
            .map({
                let mut r = Rng::stream(7, 0, 3);
                move |_| r.uniform()
            })
            .collect();
        let c: Vec<f64> = (0..4)
            .map({
                let mut r = Rng::stream(7, 0, 4);
                move |_| r.uniform()
            })
            .collect();
        assert_eq!(a, b);
        assert_ne!(a, c);
        let mut r = Rng::stream(1, 0, 0);
        let m = 100_000;
        let mean = (0..m).map(|_| r.uniform()).sum::<f64>() / m as f64;
        assert!((mean - 0.5).abs() < 4.0 * (1.0 / 12.0 / m as f64).sqrt());
    }
}
