//! The simulation section: rays, batches, seed, threads, event cap,
//! absorption and polarization modes.

use super::*;

impl Ctx {
    pub(super) fn simulation(&self, s: &RawSimulation) -> R<Simulation> {
        let rays = s.rays.unwrap_or(1_000_000);
        let batches = s.batches.unwrap_or(20);
        if !(2..=100_000).contains(&batches) {
            return self.err(
                "simulation.batches",
                format!("must lie in 2..100000 (standard errors need at least 2), got {batches}"),
            );
        }
        if rays < batches as u64 || rays > 1_000_000_000_000 {
            return self.err(
                "simulation.rays",
                format!("must lie in batches..1e12, got {rays}"),
            );
        }
        let max_events = s.max_events.unwrap_or(100_000);
        if max_events == 0 {
            return self.err("simulation.max_events", "must be ≥ 1");
        }
        let threads = s.threads.unwrap_or(0);
        if threads > 1024 {
            return self.err("simulation.threads", "must be ≤ 1024 (0: all cores)");
        }
        let absorption = match s.absorption {
            None | Some(RawAbsorption::Survival) => AbsorptionMode::Survival,
            Some(RawAbsorption::Weight) => AbsorptionMode::Weight,
        };
        let polarization = match s.polarization {
            None | Some(RawPolarizationMode::Auto) => PolarizationMode::Auto,
            Some(RawPolarizationMode::On) => PolarizationMode::On,
            Some(RawPolarizationMode::Off) => PolarizationMode::Off,
        };
        Ok(Simulation {
            rays,
            batches,
            seed: s.seed.unwrap_or(1),
            threads,
            max_events,
            absorption,
            polarization,
        })
    }
}
