//! Options shared by the commands that run a device (simulate, sweep,
//! optimize), declared once and flattened into each, with the same bounds
//! and number syntax as the device file (`--rays 1e6` as `"rays": 1e6`).

use clap::Args;

/// Most rays a run may ask for (as `simulation.rays`).
pub const MAX_RAYS: u64 = 1_000_000_000_000;
/// Most worker threads (as `simulation.threads`).
pub const MAX_THREADS: usize = 1024;

#[derive(Args, Debug, Clone)]
pub struct RunArgs {
    /// Rays per run, e.g. 2000000 or 2e6 (overrides simulation.rays; sweep: per point, optimize: per iteration).
    #[arg(long, value_parser = ray_count)]
    pub rays: Option<u64>,
    /// Random seed (overrides simulation.seed).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Worker threads, 0 = all cores (overrides simulation.threads).
    #[arg(long, value_parser = thread_count)]
    pub threads: Option<usize>,
    /// No progress output.
    #[arg(long, short)]
    pub quiet: bool,
}

/// A whole number of rays in 1..=1e12, written as an integer or in exponent
/// notation (1e6, 2.5e5), as the device file accepts it.
pub fn ray_count(s: &str) -> Result<u64, String> {
    let v: f64 = s
        .trim()
        .replace('_', "")
        .parse()
        .map_err(|_| format!("{s:?} is not a number"))?;
    if !v.is_finite() || v.fract() != 0.0 {
        return Err(format!("{s:?} is not a whole number of rays"));
    }
    if !(1.0..=MAX_RAYS as f64).contains(&v) {
        return Err(format!("must lie in 1..1e12, got {s}"));
    }
    Ok(v as u64)
}

/// 0 (all cores) up to 1024 worker threads, as `simulation.threads`.
pub fn thread_count(s: &str) -> Result<usize, String> {
    match s.trim().parse::<usize>() {
        Ok(n) if n <= MAX_THREADS => Ok(n),
        Ok(_) => Err(format!("must be ≤ {MAX_THREADS} (0: all cores), got {s}")),
        Err(_) => Err(format!("{s:?} is not a whole number of threads")),
    }
}

#[cfg(test)]
mod tests {
    use super::ray_count;

    #[test]
    fn ray_counts_take_exponents_and_refuse_the_rest() {
        assert_eq!(ray_count("1e5"), Ok(100_000));
        assert_eq!(ray_count("2.5e5"), Ok(250_000));
        assert_eq!(ray_count("1000000"), Ok(1_000_000));
        assert_eq!(ray_count("1_000"), Ok(1000));
        for bad in ["0", "-5", "1.5", "1e13", "nan", "inf", "ten", ""] {
            assert!(ray_count(bad).is_err(), "{bad}");
        }
    }
}
