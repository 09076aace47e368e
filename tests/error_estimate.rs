//! The error estimate itself (issue 5): the standard error one run predicts
//! from its batch spread must match the scatter of the result over 20
//! independent runs (different seeds) within a factor 1.5 — for the
//! efficiency and for a luminance-map cell.

mod common;

use common::*;
use lightguide::tally::Estimator;
use lightguide::tally::Unit;

#[test]
fn predicted_standard_errors_match_the_spread_of_independent_runs() {
    let device = |seed: u64| {
        format!(
            r#"{{
          "name": "se", "ambient": "air",
          "media": {{ "m": {{ "sigma_s": 0.05, "sigma_a": 0.002, "phase": {{ "type": "hg", "g": 0.7 }} }} }},
          "bodies": [ {{ "name": "guide", "shape": {{ "type": "box", "center": [0, 0, 0], "size": [60, 40, 4] }}, "material": "pmma", "medium": "m" }} ],
          "sources": [ {{ "type": "led", "name": "led", "position": [-30.1, 0, 0], "direction": [1, 0, 0], "up": [0, 0, 1], "size": [10, 2],
                         "pattern": {{ "type": "lambertian" }}, "spectrum": {{ "type": "white_led", "variant": "neutral" }}, "flux": {{ "lm": 10 }} }} ],
          "observers": [ {{ "type": "luminance_map", "name": "top", "face": "guide.+z", "cells": [3, 2], "estimator": "point", "forward_cone_deg": 0, "queries_per_cell": 8, "progressive_alpha": 1 }} ],
          "emitting_face": "guide.+z",
          "simulation": {{ "rays": 20000, "batches": 20, "seed": {seed} }}
        }}"#
        )
    };
    let (mut eff, mut eff_se, mut cell, mut cell_se) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for seed in 0..20 {
        let run = run_json(&device(1000 + seed), 0);
        let l = &run.result.layout;
        let e = run.result.stats.get(l.efficiency(Unit::W));
        eff.push(e.mean);
        eff_se.push(e.std_err);
        let c = run.result.stats.get(l.map(0, Estimator::Point, Unit::W, 0));
        cell.push(c.mean);
        cell_se.push(c.std_err);
    }
    let spread = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
    };
    let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
    for (name, vals, ses) in [("efficiency", &eff, &eff_se), ("map cell", &cell, &cell_se)] {
        let (observed, predicted) = (spread(vals), rms(ses));
        let ratio = predicted / observed;
        eprintln!(
            "{name}: predicted SE {predicted:.3e}, observed spread {observed:.3e}, ratio {ratio:.3}"
        );
        assert!(
            (1.0 / 1.5..=1.5).contains(&ratio),
            "{name}: predicted/observed = {ratio}"
        );
    }
}
