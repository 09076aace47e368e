//! Free flight through a medium, for both passes (docs/method.md §3). With a
//! concentration profile m(x) the optical depth is σ_t M, M(t) = ∫₀ᵗ m dt the
//! column, so every distance is drawn as a column and inverted to a length.

use glam::DVec3;

use crate::media::medium::MediumAt;
use crate::media::profile::Profile;
use crate::sampling::Rng;

/// Forward: the distance to the next collision, drawn from σ_t e^(−σ_t M(t)),
/// and the concentration m there (1 without a profile); infinite when the
/// column to `t_max` (the next surface) is too short.
#[inline]
pub fn free_path(
    m: &MediumAt,
    profile: Option<&Profile>,
    pos: DVec3,
    dir: DVec3,
    t_max: f64,
    rng: &mut Rng,
) -> (f64, f64) {
    let mc = m.sample_free_path(rng);
    match profile {
        None => (mc, 1.0),
        Some(p) if mc.is_finite() => p
            .invert_in_cell(pos, dir, mc, t_max)
            .unwrap_or((f64::INFINITY, 1.0)),
        Some(_) => (f64::INFINITY, 1.0),
    }
}

/// A collision forced inside a segment of length `s` (backward pass).
pub struct Forced {
    /// Distance to it.
    pub t: f64,
    /// Its column M(t).
    pub column: f64,
    /// The density of that column, σ0 e^(−σ0 M)/(1 − e^(−σ0 M(s))).
    pub pdf: f64,
}

/// Backward: a collision within [0, s) from the exponential at σ0 (the
/// reference wavelength's σ_t) truncated to the segment's column `column_s`.
/// The profile's m(x) cancels between σ_s m(x) and the density of t, so the
/// caller weights by the column alone. None when the segment is empty.
#[inline]
pub fn forced_collision(
    sigma0: f64,
    profile: Option<&Profile>,
    pos: DVec3,
    dir: DVec3,
    s: f64,
    column_s: f64,
    rng: &mut Rng,
) -> Option<Forced> {
    if !(sigma0 > 0.0 && column_s > 0.0) {
        return None;
    }
    let norm = -(-sigma0 * column_s).exp_m1();
    let mc = -(1.0 - rng.uniform() * norm).ln() / sigma0;
    let pdf = sigma0 * (-sigma0 * mc).exp() / norm;
    // The distance to the collision: t(M), the segment end at most.
    let t = match profile {
        None => mc,
        Some(p) => p.invert(pos, dir, mc, s).unwrap_or(s * (1.0 - 1e-12)),
    };
    Some(Forced { t, column: mc, pdf })
}

/// The coefficient the backward pass draws its forced collisions with: σ_t
/// at the reference wavelength, or, where the medium is clear there but
/// scatters at some other λ, one optical depth over the segment's column
/// (any density > 0 over the segment is unbiased); 0: no query.
#[inline]
pub fn forced_density(sigma_ref: f64, column_s: f64, scatters_anywhere: bool) -> f64 {
    if sigma_ref > 0.0 {
        sigma_ref
    } else if column_s > 0.0 && scatters_anywhere {
        1.0 / column_s
    } else {
        0.0
    }
}

/// The column along a segment of length s (s itself without a profile).
#[inline]
pub fn column(profile: Option<&Profile>, pos: DVec3, dir: DVec3, s: f64) -> f64 {
    profile.map_or(s, |p| p.column(pos, dir, s))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The forced-collision density integrates to one over the segment and
    /// its samples stay inside it (no profile: M = t).
    #[test]
    fn forced_collision_is_a_normalised_truncated_exponential() {
        let (sigma0, s) = (0.7, 2.0);
        let mut rng = Rng::stream(7, 0, 0);
        let n = 200_000;
        let mut mean_inv_pdf = 0.0;
        for _ in 0..n {
            let f = forced_collision(sigma0, None, DVec3::ZERO, DVec3::X, s, s, &mut rng).unwrap();
            assert!(f.t >= 0.0 && f.t < s);
            mean_inv_pdf += 1.0 / f.pdf / n as f64;
        }
        // E[1/q(t)] = the segment's length.
        assert!((mean_inv_pdf - s).abs() < 0.02 * s, "{mean_inv_pdf}");
        assert!(
            forced_collision(sigma0, None, DVec3::ZERO, DVec3::X, 0.0, 0.0, &mut rng).is_none()
        );
    }
}
