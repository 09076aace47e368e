//! The pilot of a target run (run/pilot.rs): it chooses the queries per cell
//! from its own batches, and the run it sets up is an ordinary run of that
//! choice — the same map, cell by cell, as a plain run of the default within
//! the error bars; the choice is counted, not timed, so it is the same on one
//! thread and on two; and a file's own `queries_per_cell` is left alone.

mod common;

use common::*;
use lightguide::run::{MapError, RunOptions, Target, TargetOutput};
use lightguide::tally::{Estimator, Unit};

/// The benchmark slab with a ray-estimator map whose queries are left to the
/// run (`queries` None) or given; a fixed kernel radius (α = 1), so runs of
/// different lengths have the same expectation.
fn slab(queries: Option<u32>, rays: u64, seed: u64) -> String {
    let q = queries.map_or(String::new(), |q| format!(r#", "queries_per_cell": {q}"#));
    format!(
        r#"{{
      "name": "slab", "ambient": "vacuum",
      "materials": {{ "n149": {{ "type": "constant", "n": 1.49 }} }},
      "media": {{ "m": {{ "sigma_s": 0.03, "sigma_a": 0.001, "phase": {{ "type": "hg", "g": 0.7 }} }} }},
      "bodies": [ {{ "name": "slab", "shape": {{ "type": "box", "center": [0, 0, 0], "size": [100, 60, 4] }}, "material": "n149", "medium": "m" }} ],
      "sources": [ {{ "type": "led", "name": "edge", "position": [-50.1, 0, 0], "direction": [1, 0, 0], "up": [0, 0, 1], "size": [60, 4],
                     "pattern": {{ "type": "lambertian" }}, "spectrum": {{ "type": "monochromatic", "wavelength_nm": 555 }}, "flux": {{ "w": 1 }} }} ],
      "observers": [ {{ "type": "luminance_map", "name": "top", "face": "slab.+z", "cells": [10, 6], "estimator": "ray",
                       "forward_cone_deg": 0, "progressive_alpha": 1{q} }} ],
      "simulation": {{ "rays": {rays}, "batches": 20, "seed": {seed} }}
    }}"#
    )
}

fn target_run(queries: Option<u32>, threads: usize, rule: MapError, rel: f64) -> Run {
    run_json_in(
        &slab(queries, 200_000, 5),
        std::path::Path::new("."),
        RunOptions {
            threads: Some(threads),
            target: Some(Target {
                output: TargetOutput::Map {
                    name: "top".into(),
                    rule,
                },
                rel_error: rel,
            }),
            ..Default::default()
        },
    )
}

#[test]
fn a_piloted_run_reads_the_plain_runs_map() {
    let tuned = target_run(None, 2, MapError::Map, 0.015);
    let pilot = tuned.result.plan.pilot.clone().expect("a pilot ran");
    eprintln!("{}", pilot.why);
    assert_eq!(pilot.default_queries, 4);
    assert_eq!(tuned.result.maps[0].queries, pilot.queries);
    assert!(pilot.trials[1].variance < pilot.trials[0].variance);
    let plain = run_json(&slab(None, 2_000_000, 11), 2);
    assert!(
        plain.result.plan.pilot.is_none(),
        "a fixed run takes no pilot"
    );
    let get = |r: &Run, c: usize| {
        r.result
            .stats
            .get(r.result.layout.map(0, Estimator::Ray, Unit::W, c))
    };
    let cells = 60;
    let (mut chi2, mut st, mut sp, mut v) = (0.0, 0.0, 0.0, 0.0);
    for c in 0..cells {
        let (a, b) = (get(&tuned, c), get(&plain, c));
        chi2 += (a.mean - b.mean).powi(2) / (a.std_err.powi(2) + b.std_err.powi(2)) / cells as f64;
        st += a.mean;
        sp += b.mean;
        v += a.std_err.powi(2) + b.std_err.powi(2);
    }
    eprintln!(
        "pilot chose {} queries; {} batches; χ² per cell {chi2:.2}; map sums {st:.5e} vs plain {sp:.5e} ± {:.2e}",
        pilot.queries,
        tuned.result.batches,
        v.sqrt()
    );
    assert!(chi2 < 1.6, "χ² per cell {chi2}");
    assert!(
        (st - sp).abs() <= 4.0 * v.sqrt(),
        "{st} vs {sp} ± {}",
        v.sqrt()
    );
}

#[test]
fn the_choice_is_counted_not_timed_and_a_given_count_is_kept() {
    let one = target_run(None, 1, MapError::Cells, 0.2);
    let two = target_run(None, 2, MapError::Cells, 0.2);
    let (p1, p2) = (
        one.result.plan.pilot.expect("a pilot ran"),
        two.result.plan.pilot.expect("a pilot ran"),
    );
    assert_eq!(p1.rule, "cells");
    assert_eq!(p1.queries, p2.queries);
    for (a, b) in p1.trials.iter().zip(&p2.trials) {
        assert_eq!(
            (a.variance.to_bits(), a.work_s.to_bits()),
            (b.variance.to_bits(), b.work_s.to_bits())
        );
    }
    let given = target_run(Some(3), 2, MapError::Map, 0.2);
    assert!(given.result.plan.pilot.is_none());
    assert_eq!(given.result.maps[0].queries, 3);
}

/// The benchmark slab at σ_s 0.15/mm (the far cells ~100× dimmer than the
/// lit edge), 10×6 cells, 40 batches, auto estimator (column).
fn dense_slab(rays: u64, seed: u64) -> String {
    slab(None, rays, seed)
        .replace(r#""sigma_s": 0.03"#, r#""sigma_s": 0.15"#)
        .replace(r#""batches": 20"#, r#""batches": 40"#)
        .replace(r#", "estimator": "ray""#, "")
}

fn column_cells(r: &lightguide::run::RunResult) -> Vec<lightguide::tally::Estimate> {
    (0..60)
        .map(|c| r.stats.get(r.layout.map(0, Estimator::Column, Unit::W, c)))
        .collect()
}

/// A weight window (transport/window.rs) keeps every cell's expectation —
/// the windowed run reads the plain run's map within the error bars, cell by
/// cell — closes the flux balance exactly, and feeds the dim cells: at a
/// quarter of the plain run's rays their relative SE is still under half
/// of its.
#[test]
fn a_weight_window_keeps_the_map_and_feeds_the_dim_cells() {
    use lightguide::device::Device;
    use lightguide::plan::Plan;
    use lightguide::run::{simulate, simulate_with};
    use lightguide::scene::Scene;
    use lightguide::transport::window::{FIRST_LOOK_FLOOR, WeightWindow};
    let build = |json: &str| {
        let d = Device::from_json(json, "test.json", std::path::Path::new(".")).unwrap();
        let s = Scene::build(&d, "test.json").unwrap();
        (d, s)
    };
    let opts = RunOptions {
        threads: Some(2),
        ..Default::default()
    };
    // The window's centres from an independent first look.
    let (d0, s0) = build(&dense_slab(100_000, 21));
    let look = simulate(&d0, &s0, &opts).unwrap();
    let (dp, sp) = build(&dense_slab(1_600_000, 22));
    let plain = simulate(&dp, &sp, &opts).unwrap();
    let (d, s) = build(&dense_slab(400_000, 23));
    let mut ws = Plan::new(&d, &s, &opts).unwrap();
    let g = ws.run.maps[0].face_grid().unwrap().clone();
    let l: Vec<f64> = column_cells(&look).iter().map(|e| e.mean).collect();
    let region = s.bodies[g.body].region;
    ws.run.window =
        WeightWindow::from_map(region, g.origin, g.u, g.v, [10, 6], &l, FIRST_LOOK_FLOOR);
    assert!(ws.run.window.is_some());
    let windowed = simulate_with(&d, &s, &opts, ws).unwrap();
    let (a, b) = (column_cells(&windowed), column_cells(&plain));
    let (mut chi2, mut sa, mut sb, mut v) = (0.0, 0.0, 0.0, 0.0);
    for c in 0..60 {
        let z2 = (a[c].mean - b[c].mean).powi(2) / (a[c].std_err.powi(2) + b[c].std_err.powi(2));
        if z2 > 4.0 {
            eprintln!(
                "cell {c}: {:.4e} ± {:.1e} vs plain {:.4e} ± {:.1e}",
                a[c].mean, a[c].std_err, b[c].mean, b[c].std_err
            );
        }
        chi2 += z2 / 60.0;
        sa += a[c].mean;
        sb += b[c].mean;
        v += a[c].std_err.powi(2) + b[c].std_err.powi(2);
    }
    // The far column (i = 9) and the lit one (i = 0): mean relative SE.
    let rel = |m: &[lightguide::tally::Estimate], i: usize| {
        (0..6)
            .map(|j| m[j * 10 + i].std_err / m[j * 10 + i].mean)
            .sum::<f64>()
            / 6.0
    };
    let means = windowed.stats.means();
    let balance =
        windowed.layout.balance_residual(means, Unit::W) / means[windowed.layout.emitted(Unit::W)];
    eprintln!(
        "window vs plain: χ² per cell {chi2:.2}; sums {sa:.5e} vs {sb:.5e} ± {:.2e}; far column rel SE {:.4} vs {:.4}; lit column {:.4} vs {:.4}; balance {balance:.1e}; segments {} vs {}",
        v.sqrt(),
        rel(&a, 9),
        rel(&b, 9),
        rel(&a, 0),
        rel(&b, 0),
        windowed.counters.segments,
        plain.counters.segments
    );
    assert!(chi2 < 1.6, "χ² per cell {chi2}");
    assert!(
        (sa - sb).abs() <= 4.0 * v.sqrt(),
        "{sa} vs {sb} ± {}",
        v.sqrt()
    );
    assert!(
        rel(&a, 9) < 0.5 * rel(&b, 9),
        "the window did not feed the far cells"
    );
    assert!(balance.abs() < 1e-9, "flux balance residual {balance}");
}

/// A per-cell target as a user gives it (`--target cells:top`, nothing
/// else): the pilot's two looks set the window (the second through the
/// first's window), and the run reads the plain run's map within the error
/// bars, cell by cell, to its dimmest cells.
#[test]
fn a_per_cell_target_run_reads_the_plain_runs_map() {
    let opts = |target| RunOptions {
        threads: Some(2),
        target,
        ..Default::default()
    };
    let tuned = run_json_in(
        &dense_slab(400_000, 31),
        std::path::Path::new("."),
        opts(Some(Target {
            output: TargetOutput::Map {
                name: "top".into(),
                rule: MapError::Cells,
            },
            rel_error: 0.012,
        })),
    );
    let window = tuned
        .result
        .plan
        .weight_window
        .clone()
        .expect("a per-cell target sets a weight window");
    assert!(window.contains("2 × 8 pilot batches"), "{window}");
    let plain = run_json_in(
        &dense_slab(1_600_000, 32),
        std::path::Path::new("."),
        opts(None),
    );
    let (a, b) = (column_cells(&tuned.result), column_cells(&plain.result));
    let (mut chi2, mut worst) = (0.0, 0.0f64);
    for c in 0..60 {
        chi2 +=
            (a[c].mean - b[c].mean).powi(2) / (a[c].std_err.powi(2) + b[c].std_err.powi(2)) / 60.0;
        worst = worst.max(a[c].std_err / a[c].mean);
    }
    eprintln!(
        "{window}\nper-cell target: {} batches, worst cell {worst:.4}, χ² per cell against the plain run {chi2:.2}",
        tuned.result.batches
    );
    assert!(
        worst <= 0.012,
        "the target run stopped with a cell at {worst}"
    );
    assert!(chi2 < 1.6, "χ² per cell {chi2}");
}
