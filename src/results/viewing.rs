//! A face's luminance against viewing angle, from the far field of the light
//! leaving through it (one forward pass serves every direction): in the
//! horizontal plane (φ = 0° and 180° from phi_zero) and the vertical one
//! (φ = 90° and 270°), θ from the face normal out to 80°. A bin's
//! face-averaged luminance is its flux over the face's area times its
//! projected solid angle, L = Φ / (A ∫ cos θ dΩ) — the average over the bin
//! (θ ± Δθ/2, φ ± Δφ/2), which is the error the bin size brings. With it,
//! the colour (u′, v′) of each bin and its distance from the normal's
//! colour, and the half-luminance angles; jackknife SEs over batches.

use serde::{Deserialize, Serialize};

use crate::device::Device;
use crate::run::RunResult;
use crate::spectral::colour::uv1976;
use crate::tally::Estimate;
use crate::tally::far_field::FarFieldBins;
use crate::tally::resample::over_batches;

/// The largest viewing angle reported (degrees from the normal).
pub const THETA_MAX_DEG: f64 = 80.0;

/// summary.json `far_fields[].viewing_angle`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ViewingAngle {
    pub face: String,
    pub area_mm2: f64,
    /// The per-angle CSV of both planes.
    pub file: String,
    pub horizontal: PlaneCurve,
    pub vertical: PlaneCurve,
    pub method: String,
    /// Every bin out to 80°, where the far field asks for it (`conoscope`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub conoscope: Option<Conoscope>,
}

/// A face's conoscope: luminance and colour in every far-field bin from the
/// normal out to THETA_MAX_DEG (each bin's average, as the planes'), ring
/// j at θ = j·Δθ, bin k at φ = k·Δφ from phi_zero toward axis × phi_zero.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Conoscope {
    pub file: String,
    pub theta_deg: Vec<f64>,
    pub phi_deg: Vec<f64>,
    /// [ring][φ bin]; the normal's cap repeats its one value in every φ bin.
    pub luminance_cd_m2: Vec<Vec<Estimate>>,
    pub u_prime: Vec<Vec<Estimate>>,
    pub v_prime: Vec<Vec<Estimate>>,
}

/// One plane: θ signed, negative on the half-plane at `phi_deg[0]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlaneCurve {
    pub phi_deg: [f64; 2],
    pub theta_deg: Vec<f64>,
    pub luminance_cd_m2: Vec<Estimate>,
    pub u_prime: Vec<Estimate>,
    pub v_prime: Vec<Estimate>,
    /// Δu′v′ from the colour seen along the normal.
    pub duv_from_normal: Vec<Estimate>,
    /// Where the luminance falls to half its value along the normal, on the
    /// negative and the positive side (linear between bins); None where it
    /// stays above half out to the last angle.
    pub half_luminance_deg: [Option<Estimate>; 2],
}

/// The bins of one half-plane, ring 0 (the normal's cap) first.
struct HalfPlane {
    bins: Vec<usize>,
    /// Projected solid angle ∫ cos θ dΩ of each (sr).
    proj: Vec<f64>,
}

fn half_plane(ff: &FarFieldBins, k: usize, rings: usize) -> HalfPlane {
    let dphi = 2.0 * std::f64::consts::PI / ff.n_phi as f64;
    let half = 0.5 * ff.theta_step;
    let right = std::f64::consts::FRAC_PI_2;
    let (bins, proj) = (0..=rings)
        .map(|j| {
            let t = j as f64 * ff.theta_step;
            let (a, b) = ((t - half).max(0.0), (t + half).min(right));
            // ∫ cos θ sin θ dθ dφ over the bin (a cap shares its flux equally
            // among its φ bins, so each holds Δφ of it).
            (
                j * ff.n_phi + k,
                dphi * 0.5 * (b.sin().powi(2) - a.sin().powi(2)),
            )
        })
        .unzip();
    HalfPlane { bins, proj }
}

/// Per plane and signed angle: L (cd/m²), u′, v′, Δu′v′ from the normal;
/// then the four half-luminance angles (h−, h+, v−, v+).
fn figures(
    map: &[f64],
    n: usize,
    planes: &[[HalfPlane; 2]; 2],
    area_mm2: f64,
    step_deg: f64,
) -> Vec<f64> {
    let xyz = |b: usize| [map[b], map[n + b], map[2 * n + b]];
    let mut out = Vec::new();
    let mut halves = Vec::new();
    for plane in planes {
        let lum = |hp: &HalfPlane, j: usize| map[n + hp.bins[j]] / (area_mm2 * hp.proj[j]) * 1e6;
        let normal = uv1976(xyz(plane[1].bins[0])).unwrap_or((f64::NAN, f64::NAN));
        let rings = plane[0].bins.len() - 1;
        // Signed order: the negative half-plane outward-in, then the positive.
        let order = (1..=rings)
            .rev()
            .map(|j| (0, j))
            .chain((0..=rings).map(|j| (1, j)));
        for (side, j) in order {
            let hp = &plane[side];
            let (u, v) = uv1976(xyz(hp.bins[j])).unwrap_or((f64::NAN, f64::NAN));
            let d = ((u - normal.0).powi(2) + (v - normal.1).powi(2)).sqrt();
            out.extend([lum(hp, j), u, v, d]);
        }
        for hp in plane {
            let l0 = lum(hp, 0);
            let h = (1..=rings)
                .find(|&j| lum(hp, j) < 0.5 * l0)
                .map_or(f64::NAN, |j| {
                    let (a, b) = (lum(hp, j - 1), lum(hp, j));
                    (j as f64 - 1.0 + (a - 0.5 * l0) / (a - b)) * step_deg
                });
            halves.push(h);
        }
    }
    out.extend(halves);
    out
}

/// The viewing-angle curves of the device's far field `k`, when it is one face's.
pub fn viewing_angle(device: &Device, r: &RunResult, k: usize) -> Option<ViewingAngle> {
    let def = &device.far_fields[k];
    let (face, area_mm2) = def.face?;
    let face_name = device.bodies[face.body].face_name(face.local);
    let ff = &r.far_fields[k];
    let rings = ((THETA_MAX_DEG / def.theta_step_deg) + 1e-9).floor() as usize;
    let quarter = ff.n_phi / 4;
    let planes = [
        [half_plane(ff, 2 * quarter, rings), half_plane(ff, 0, rings)],
        [
            half_plane(ff, 3 * quarter, rings),
            half_plane(ff, quarter, rings),
        ],
    ];
    let n = ff.len();
    let res = over_batches(
        &r.far_field_batches[k],
        |map| figures(map, n, &planes, area_mm2, def.theta_step_deg),
        None,
    );
    let per_plane = 4 * (2 * rings + 1);
    let theta: Vec<f64> = (-(rings as i64)..=rings as i64)
        .map(|j| j as f64 * def.theta_step_deg)
        .collect();
    let curve = |p: usize, phi_deg: [f64; 2]| {
        let at = |q: usize| -> Vec<Estimate> {
            (0..2 * rings + 1)
                .map(|i| res.raw(p * per_plane + 4 * i + q))
                .collect()
        };
        let half = |s: usize| {
            let i = 2 * per_plane + 2 * p + s;
            res.full[i].is_finite().then(|| res.raw(i))
        };
        PlaneCurve {
            phi_deg,
            theta_deg: theta.clone(),
            luminance_cd_m2: at(0),
            u_prime: at(1),
            v_prime: at(2),
            duv_from_normal: at(3),
            half_luminance_deg: [half(0), half(1)],
        }
    };
    let conoscope = def.conoscope.then(|| {
        // L, u′, v′ of every bin of rings 0..=rings, ring by ring.
        let proj = half_plane(ff, 0, rings).proj;
        let n_phi = ff.n_phi;
        let res = over_batches(
            &r.far_field_batches[k],
            |map| {
                let mut out = Vec::with_capacity(3 * (rings + 1) * n_phi);
                for (j, p) in proj.iter().enumerate() {
                    for kk in 0..n_phi {
                        let b = j * n_phi + kk;
                        let (u, v) = uv1976([map[b], map[n + b], map[2 * n + b]])
                            .unwrap_or((f64::NAN, f64::NAN));
                        out.extend([map[n + b] / (area_mm2 * p) * 1e6, u, v]);
                    }
                }
                out
            },
            None,
        );
        let grid = |q: usize| -> Vec<Vec<Estimate>> {
            (0..=rings)
                .map(|j| {
                    (0..n_phi)
                        .map(|kk| res.raw(3 * (j * n_phi + kk) + q))
                        .collect()
                })
                .collect()
        };
        Conoscope {
            file: super::files::file_name(super::files::Output::Conoscope, &def.name, "csv"),
            theta_deg: (0..=rings).map(|j| j as f64 * def.theta_step_deg).collect(),
            phi_deg: (0..n_phi).map(|kk| kk as f64 * def.phi_step_deg).collect(),
            luminance_cd_m2: grid(0),
            u_prime: grid(1),
            v_prime: grid(2),
        }
    });
    let face = match def.spot {
        None => face_name.to_string(),
        Some((c, radius)) => format!(
            "{face_name} (a spot of {radius} mm radius at ({:.3}, {:.3}, {:.3}) mm)",
            c.x, c.y, c.z
        ),
    };
    Some(ViewingAngle {
        face,
        area_mm2,
        file: super::files::file_name(super::files::Output::ViewingAngle, &def.name, "csv"),
        horizontal: curve(0, [180.0, 0.0]),
        vertical: curve(1, [270.0, 90.0]),
        method: format!(
            "forward: the flux leaving the face (or its spot) in each far-field bin ({}° × {}°) over \
             that area times the bin's projected solid angle (the bin's average, not a ray's \
             direction); jackknife SE over batches",
            def.theta_step_deg, def.phi_step_deg
        ),
        conoscope,
    })
}
