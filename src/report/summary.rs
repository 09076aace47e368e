//! summary.json: the stable, documented layout scripts read (README.md,
//! "summary.json"). Every tallied quantity is {"mean": x, "std_err": s}.

use serde_json::{Map, Value, json};

use crate::device::Device;
use crate::run::RunResult;
use crate::scene::Scene;
use crate::tally::{Estimate, Unit};

fn est(e: Estimate) -> Value {
    json!({ "mean": e.mean, "std_err": e.std_err })
}

/// Colour of a global score: x, y (batch mean ± SE) and CCT/Duv of the mean XYZ.
fn colour(r: &RunResult, w_index: usize, xy_index: usize) -> Value {
    let xyz = r.layout.xyz(r.stats.means(), w_index);
    let cct = crate::spectral::colour::cct(xyz);
    json!({
        "x": est(r.stats.get(xy_index)),
        "y": est(r.stats.get(xy_index + 1)),
        "cct_k": cct.map(|c| c.cct_k),
        "duv": cct.map(|c| c.duv),
    })
}

pub fn summary(device: &Device, scene: &Scene, r: &RunResult, warnings: &[String]) -> Value {
    let l = &r.layout;
    let s = &r.stats;
    let unit_name = |u: Unit| if u == Unit::W { "w" } else { "lm" };
    let mut flux = Map::new();
    for u in [Unit::W, Unit::Lm] {
        let n = unit_name(u);
        flux.insert(format!("emitted_{n}"), est(s.get(l.emitted(u))));
        let mut escaped = Map::new();
        for (f, face) in scene.faces.iter().enumerate() {
            escaped.insert(face.name.clone(), est(s.get(l.escaped(u, f))));
        }
        escaped.insert("lost".into(), est(s.get(l.lost(u))));
        flux.insert(format!("escaped_{n}"), Value::Object(escaped));
        let per_body = |idx: &dyn Fn(usize) -> usize| -> Value {
            let mut m = Map::new();
            for (b, body) in scene.bodies.iter().enumerate() {
                m.insert(body.name.clone(), est(s.get(idx(b))));
            }
            Value::Object(m)
        };
        flux.insert(
            format!("absorbed_{n}"),
            per_body(&|b| l.absorbed_total(u, b)),
        );
        flux.insert(
            format!("absorbed_volume_{n}"),
            per_body(&|b| l.absorbed_volume(u, b)),
        );
        flux.insert(
            format!("absorbed_surface_{n}"),
            per_body(&|b| l.absorbed_surface(u, b)),
        );
        flux.insert(format!("truncated_{n}"), est(s.get(l.truncated(u))));
        flux.insert(format!("roulette_{n}"), est(s.get(l.roulette(u))));
        let emitted = s.get(l.emitted(u)).mean;
        let residual = l.balance_residual(s.means(), u);
        flux.insert(
            format!("balance_relative_residual_{n}"),
            json!(if emitted > 0.0 {
                residual / emitted
            } else {
                0.0
            }),
        );
    }
    let (eff, eff_lm, face) = match r.emitting_face {
        Some(f) => (
            est(s.get(l.efficiency(Unit::W))),
            est(s.get(l.efficiency(Unit::Lm))),
            json!(scene.faces[f].name),
        ),
        None => (Value::Null, Value::Null, Value::Null),
    };
    let far: Vec<Value> = device
        .far_fields
        .iter()
        .enumerate()
        .map(|(k, ff)| {
            let bins = &r.far_fields[k];
            let total = |u: Unit| far_field_flux(r, k, u);
            json!({
                "name": ff.name,
                "file": format!("{}.csv", super::far_field_stem("goniometric", k, &ff.name)),
                "colour_file": format!("{}.csv", super::far_field_stem("colour_over_angle", k, &ff.name)),
                "axis": ff.axis.to_array(),
                "phi_zero": ff.phi_zero.to_array(),
                "theta_step_deg": ff.theta_step_deg,
                "phi_step_deg": ff.phi_step_deg,
                "flux_w": total(Unit::W),
                "flux_lm": total(Unit::Lm),
                "flux_w_std_err": s.get(l.far_field_total(k, Unit::W)).std_err,
                "flux_lm_std_err": s.get(l.far_field_total(k, Unit::Lm)).std_err,
                "analysers": ff.analysers.iter().enumerate().map(|(a, (deg, axis))| json!({
                    "transmission_axis_deg": deg,
                    "transmission_axis": axis.to_array(),
                    "passed_fraction": est(s.get(l.analyser_fraction(k, a))),
                    "passed_w": (0..bins.len()).map(|b| s.get(l.far_field_analyser(k, a, b)).mean).sum::<f64>(),
                })).collect::<Vec<_>>(),
            })
        })
        .collect();
    let sources: Vec<Value> = device
        .sources
        .iter()
        .map(|src| {
            json!({
                "name": src.name,
                "copies": src.centers.len(),
                "flux_w": src.total_power_w(),
                "flux_lm": src.total_power_w() * src.spectrum.luminous_efficacy(),
                "luminous_efficacy_lm_per_w": src.spectrum.luminous_efficacy(),
            })
        })
        .collect();
    json!({
        "device": device.name,
        "description": device.description,
        "lightguide_version": env!("CARGO_PKG_VERSION"),
        "rays": r.rays,
        "batches": r.batches,
        "seed": r.seed,
        "threads": r.threads,
        "wall_s": r.wall_s,
        "stop_reason": r.stop_reason,
        "warnings": warnings,
        // Rates over what this process traced (0 for a merge, the missing
        // batches for a resumed run).
        "rays_traced": r.traced.rays,
        "rays_per_s": r.traced.rays as f64 / r.wall_s.max(1e-12),
        "segments_per_s": r.traced.segments as f64 / r.wall_s.max(1e-12),
        "backward_pass_thread_s": r.counters.backward_ns as f64 * 1e-9,
        "plan": serde_json::to_value(&r.plan).unwrap_or(Value::Null),
        "sources": sources,
        "flux": Value::Object(flux),
        "emitting_face": face,
        "efficiency": eff,
        "efficiency_lm": eff_lm,
        "counters": {
            "segments": r.counters.segments,
            "truncated_rays": r.counters.truncated_rays,
            "leaked_rays": r.counters.leaks,
        },
        "far_field": far,
        "geometry": geometry(device, scene),
        "luminance_maps": crate::report::luminance::summary(r),
        "cameras": crate::report::camera::summary(r),
        "colour": {
            "emitted": colour(r, l.emitted(Unit::W), l.emitted_xy()),
            "emitting_face": match r.emitting_face {
                Some(f) => colour(r, l.escaped(Unit::W, f), l.emitting_face_xy()),
                None => Value::Null,
            },
        },
    })
}

/// Bodies' bounding boxes and the emitters' centres and directions (mm):
/// enough for the report's sketch.
fn geometry(device: &Device, scene: &Scene) -> Value {
    use crate::scene::BodyShape;
    let bodies: Vec<Value> = scene
        .bodies
        .iter()
        .zip(&device.bodies)
        .map(|(b, def)| {
            let (kind, min, max) = match &b.shape {
                BodyShape::Box(x) => ("box", x.min, x.max),
                BodyShape::Mesh(m) => ("mesh", m.min, m.max),
            };
            json!({
                "name": b.name,
                "shape": kind,
                "min_mm": [min.x, min.y, min.z],
                "max_mm": [max.x, max.y, max.z],
                "material": def.material,
                "medium": def.medium.map(|k| scene.media[k].name.clone()),
            })
        })
        .collect();
    let sources: Vec<Value> = scene
        .sources
        .iter()
        .map(|s| {
            let n = match &s.source.emitter {
                crate::sources::Emitter::Led { frame, .. } => frame.n,
                crate::sources::Emitter::Beam { frame, .. } => frame.n,
            };
            json!({
                "name": s.source.name,
                "centers_mm": s.source.centers.iter().map(|c| [c.x, c.y, c.z]).collect::<Vec<_>>(),
                "direction": [n.x, n.y, n.z],
            })
        })
        .collect();
    json!({ "bodies": bodies, "sources": sources })
}

/// Flux reaching far field k (sum of its bins' means; W or lm).
pub fn far_field_flux(r: &RunResult, k: usize, u: Unit) -> f64 {
    let m = r.stats.means();
    (0..r.far_fields[k].len())
        .map(|b| m[r.layout.far_field(k, u, b)])
        .sum()
}
