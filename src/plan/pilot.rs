//! What the pilot of a `--target-error` run chose (run/pilot.rs), as the plan records it.

use serde::Serialize;

/// What the pilot of a `--target-error` run on a map chose (run/pilot.rs):
/// the queries per cell per batch that minimize the modelled time to the
/// target, from a few batches at two query counts.
#[derive(Clone, Debug, Serialize)]
pub struct Pilot {
    /// The map or camera the target is on.
    pub map: String,
    /// The target's error rule: "map", "cells" or "9-point".
    pub rule: &'static str,
    /// Batches per trial (each of the device's batch size; not in the result).
    pub batches_per_trial: u32,
    /// The trials' first batch index (their kernel radius is that batch's).
    pub first_batch: u64,
    pub trials: Vec<PilotTrial>,
    /// The per-batch relative variance of the target's figure, modelled as
    /// query_variance / Q + photon_variance.
    pub query_variance: f64,
    pub photon_variance: f64,
    /// The modelled thread seconds per batch, fixed_s + per_query_s · Q.
    pub fixed_s: f64,
    pub per_query_s: f64,
    pub default_queries: u32,
    pub queries: u32,
    /// Modelled efficiency (1/(variance·time)) at `queries` over that at the default.
    pub predicted_gain: f64,
    /// Wall time the pilot took, s.
    pub wall_s: f64,
    pub why: String,
}

#[derive(Clone, Debug, Serialize)]
pub struct PilotTrial {
    pub queries: u32,
    /// The target figure's relative variance per batch.
    pub variance: f64,
    /// Modelled thread seconds per batch.
    pub work_s: f64,
}
