//! Transport: the backward pass from the observers and the forward pass from
//! the sources (docs/method.md §3), with the free-flight and surface-event
//! code they share. A batch is the unit of parallel work: `trace_batch`.

pub mod backward;
mod backward_films;
mod counters;
mod films;
pub mod flight;
pub mod forward;
mod forward_films;
pub mod kernel;
mod path;
pub mod polarization;
mod prism;
pub mod surface;
mod walker;
pub mod window;

pub use counters::Counters;
pub use forward::Forward;

/// One batch: the backward pass leaves this batch's query points, then the
/// forward pass traces `n_rays` and scores against them. Returns the batch's
/// tally vector and counters (with the backward pass's thread time and
/// the backward paths it started).
pub fn trace_batch(fwd: &Forward, seed: u64, batch: u64, n_rays: u64) -> (Vec<f64>, Counters) {
    let t_backward = std::time::Instant::now();
    let vis = backward::visibility_maps(fwd.scene, fwd.maps, seed, batch, fwd.polarized);
    let backward_ns = t_backward.elapsed().as_nanos() as u64;
    let (v, mut c) = fwd.run_batch(seed, batch, n_rays, &vis);
    c.backward_ns = backward_ns;
    // Backward paths started: the backward pass's work (run/pilot.rs).
    c.backward_paths = fwd
        .maps
        .iter()
        .filter(|g| g.estimators.needs_queries())
        .map(|g| u64::from(g.queries) * (g.cells[0] * g.cells[1]) as u64)
        .sum();
    (v, c)
}
