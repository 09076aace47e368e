//! A batch's flat tally seen from one ray: each score adds w × (1, Km V,
//! Km x̄, Km z̄) at its W index and the three unit strides after it
//! (tally/layout.rs), the ray's spectral weights fixed at its emission.

pub struct RayTally<'t> {
    pub v: &'t mut [f64],
    /// (1, Km V(λ), Km x̄(λ), Km z̄(λ)) of the ray's wavelength.
    pub k: [f64; 4],
    /// Query deposits made (point, beam, ray and surface scorers): the
    /// deposit work, counted for the pilot's cost model (run/pilot.rs).
    pub deposits: u64,
}

impl RayTally<'_> {
    /// Add radiant flux `w` (W) at `w_index` and its photometric and
    /// colorimetric twins `stride` apart.
    #[inline]
    pub fn add(&mut self, w_index: usize, stride: usize, w: f64) {
        for (u, k) in self.k.iter().enumerate() {
            self.v[w_index + u * stride] += w * k;
        }
    }
}
