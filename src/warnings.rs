//! Mistakes that run but mislead: a source whose light misses the device, an
//! LED placed inside the guide, flux lost to truncation or mesh leaks. Each is
//! a warning (the run goes on, exit 0), listed in summary.json, printed at
//! the end of a run and by `check`.

use crate::device::Device;
use crate::run::RunResult;
use crate::sampling::Rng;
use crate::scene::{AMBIENT, Scene, Skip};
use crate::spectral::LAMBDA_REF;
use crate::tally::Unit;

/// Rays each source sends in the pilot trace (a fixed stream: the same
/// fractions every run, whatever the seed).
pub const PILOT_RAYS: u32 = 4096;
/// Truncated or leaked flux above this fraction of the emitted flux is reported.
pub const LOST_FRACTION: f64 = 1e-3;

/// Where a source sits and how much of its light reaches the device.
#[derive(Clone, Debug, PartialEq)]
pub struct SourceCheck {
    pub name: String,
    /// The region each copy starts in: "ambient" or the enclosing body's name.
    pub regions: Vec<String>,
    /// Fraction of the pilot rays whose first flight meets a body surface.
    pub hit_fraction: f64,
}

fn region_name(scene: &Scene, r: u32) -> String {
    match scene.regions[r as usize].body {
        Some(b) => scene.bodies[b as usize].name.clone(),
        None => "ambient".into(),
    }
}

/// The pilot trace: each source's first flights from its emitting area.
pub fn check_sources(scene: &Scene) -> Vec<SourceCheck> {
    scene
        .sources
        .iter()
        .enumerate()
        .map(|(s, src)| {
            let mut rng = Rng::stream(0x5049_4c4f_54, 7, s as u64);
            let mut hits = 0u32;
            for _ in 0..PILOT_RAYS {
                let u = rng.uniform();
                let em = src.source.sample(u, &mut rng);
                let region = src.regions[em.copy];
                if scene
                    .intersect(region, em.origin, em.dir, Skip::NONE)
                    .is_some()
                {
                    hits += 1;
                }
            }
            let mut regions: Vec<String> =
                src.regions.iter().map(|&r| region_name(scene, r)).collect();
            regions.dedup();
            SourceCheck {
                name: src.source.name.clone(),
                regions,
                hit_fraction: f64::from(hits) / f64::from(PILOT_RAYS),
            }
        })
        .collect()
}

/// Warnings known before tracing: from the sources' placement and the pilot.
pub fn load_warnings(scene: &Scene, checks: &[SourceCheck]) -> Vec<String> {
    let mut out = Vec::new();
    let n_ambient = scene.region_at(AMBIENT, LAMBDA_REF).n;
    for (src, check) in scene.sources.iter().zip(checks) {
        let name = &src.source.name;
        for (k, &r) in src.regions.iter().enumerate() {
            if r == AMBIENT {
                continue;
            }
            let n = scene.region_at(r, LAMBDA_REF).n;
            if (n - n_ambient).abs() > 1e-6 {
                out.push(format!(
                    "source {name:?} copy {k} sits inside body {:?} (n = {n:.3} against the ambient's {n_ambient:.3}): LEDs normally sit outside a guide, behind an air gap; check its position",
                    region_name(scene, r)
                ));
                break;
            }
        }
        let f = check.hit_fraction;
        if f == 0.0 {
            out.push(format!(
                "source {name:?}: none of {PILOT_RAYS} pilot rays meets a body: its whole beam misses the device (is it facing away, or are the bodies in other units than mm?)"
            ));
        } else if f < 0.5 {
            out.push(format!(
                "source {name:?}: only {:.1} % of {PILOT_RAYS} pilot rays meet a body, so more than half its flux is lost without reaching the device (is it facing away, too far, or are the bodies in other units than mm?)",
                100.0 * f
            ));
        }
    }
    out
}

/// Warnings from a finished run: flux truncated or leaked.
pub fn run_warnings(device: &Device, r: &RunResult) -> Vec<String> {
    let mut out = Vec::new();
    let m = r.stats.means();
    let l = &r.layout;
    let emitted = m[l.emitted(Unit::W)];
    let truncated = m[l.truncated(Unit::W)];
    if emitted > 0.0 && truncated / emitted > LOST_FRACTION {
        let c = &r.counters;
        let mut causes = Vec::new();
        if c.truncated_rays > 0 {
            causes.push(format!(
                "{} rays reached simulation.max_events = {} (raise it; or light is trapped for good: a lossless mirror box, a clear guide with nothing to extract it)",
                c.truncated_rays,
                device.simulation.max_events
            ));
        }
        if c.leaks > 0 {
            causes.push(format!(
                "{} rays leaked out of a mesh (an open mesh, or one touching another body)",
                c.leaks
            ));
        }
        out.push(format!(
            "{:.2} % of the emitted flux was truncated: {}",
            100.0 * truncated / emitted,
            if causes.is_empty() {
                "no ray was counted as truncated; rounding".to_string()
            } else {
                causes.join("; ")
            }
        ));
    }
    out
}

/// Light leaving a map's face that met no medium collision and no diffuse
/// bounce since its source (straight from an LED, or through mirrors, films
/// and scattering finishes only): no backward path can meet it, so the
/// bidirectional estimates of that face miss it (docs/method.md §9).
pub fn direct_light_warnings(device: &Device, scene: &Scene, r: &RunResult) -> Vec<String> {
    let l = &r.layout;
    device
        .luminance_maps
        .iter()
        .filter_map(|def| {
            let f = scene.face_id(def.face) as usize;
            let escaped = r.stats.get(l.escaped(Unit::W, f)).mean;
            let direct = r.stats.get(l.escaped_direct(Unit::W, f));
            (escaped > 0.0 && direct.mean > LOST_FRACTION * escaped).then(|| {
                format!(
                    "map {:?}: {:.2} ± {:.2} % of the light leaving {} came straight from a source or through mirrors, films and scattering finishes only (no medium collision, no diffuse bounce); the bidirectional estimates (point, beam, ray, column) cannot see that light and read low by up to that much — the forward-only estimate (forward_cone_deg) sees it",
                    def.name,
                    100.0 * direct.mean / escaped,
                    100.0 * direct.std_err / escaped,
                    scene.faces[f].name
                )
            })
        })
        .collect()
}

/// Every warning of a run: the load-time ones, then the run's own.
pub fn all(device: &Device, scene: &Scene, r: &RunResult) -> Vec<String> {
    let mut w = load_warnings(scene, &check_sources(scene));
    w.extend(run_warnings(device, r));
    w.extend(direct_light_warnings(device, scene, r));
    w
}
