//! What a batch counts besides its tally: rays, segments, truncated rays,
//! leaks, the backward pass's time, deposits and backward paths.

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counters {
    pub rays: u64,
    /// Straight ray pieces (each ends in a collision, at a surface or at infinity).
    pub segments: u64,
    /// Rays whose event count reached max_events.
    pub truncated_rays: u64,
    /// Rays that found no exit from a closed body (mesh rounding); tallied as truncated.
    pub leaks: u64,
    /// Thread time spent in the backward pass (query tracing and BVH builds), ns.
    /// A timing, not a tally: it differs between runs.
    pub backward_ns: u64,
    /// Query deposits made by the forward rays (RayTally::deposits).
    pub deposits: u64,
    /// Backward paths the batch started (queries per cell × cells of each
    /// observer that takes queries).
    pub backward_paths: u64,
}

impl Counters {
    pub fn add(&mut self, o: &Counters) {
        self.rays += o.rays;
        self.segments += o.segments;
        self.truncated_rays += o.truncated_rays;
        self.leaks += o.leaks;
        self.backward_ns += o.backward_ns;
        self.deposits += o.deposits;
        self.backward_paths += o.backward_paths;
    }
}
