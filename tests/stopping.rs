//! Error- and time-controlled runs (issue 5): a run stops at the first rule
//! met and says which; the error it reports meets the target; an open-ended
//! run of N batches equals the fixed run of the same N batches bit for bit.

use std::path::Path;

use lightguide::device::Device;
use lightguide::run::{RunOptions, Target, TargetOutput, simulate};
use lightguide::scene::Scene;
use lightguide::tally::Unit;

fn load() -> (Device, Scene) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("devices/bare-slab.json");
    let d = Device::load(&path).unwrap();
    let s = Scene::build(&d, "x").unwrap();
    (d, s)
}

#[test]
fn target_error_stops_when_reached_and_equals_the_fixed_run() {
    let (mut device, scene) = load();
    device.simulation.rays = 100_000;
    device.simulation.batches = 20; // batch size 5000
    let opts = RunOptions {
        target: Some(Target {
            output: TargetOutput::Efficiency,
            rel_error: 0.01,
        }),
        ..Default::default()
    };
    let r = simulate(&device, &scene, &opts).unwrap();
    let e = r.stats.get(r.layout.efficiency(Unit::W));
    assert!(
        r.stop_reason.starts_with("target error"),
        "{}",
        r.stop_reason
    );
    assert!(e.std_err / e.mean <= 0.01, "{e:?}");
    assert!(r.batches >= 10 && r.rays == r.batches as u64 * 5000);
    // The same batches as a fixed run.
    device.simulation.batches = r.batches;
    device.simulation.rays = r.rays;
    let fixed = simulate(&device, &scene, &RunOptions::default()).unwrap();
    assert_eq!(fixed.stats.means(), r.stats.means());
    assert_eq!(fixed.stop_reason, "rays");
}

#[test]
fn time_limit_and_ray_budget_stop_the_run() {
    let (device, scene) = load();
    let r = simulate(
        &device,
        &scene,
        &RunOptions {
            time_limit_s: Some(0.3),
            ..Default::default()
        },
    )
    .unwrap();
    assert!(r.stop_reason.starts_with("time"), "{}", r.stop_reason);
    assert!(r.wall_s < 30.0);
    // A ray budget smaller than the time allows wins.
    let r = simulate(
        &device,
        &scene,
        &RunOptions {
            time_limit_s: Some(600.0),
            rays: Some(200_000),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(r.stop_reason, "rays");
    assert_eq!(r.rays, 200_000);
}
