//! Far-field ratios per bin (Stokes q, u, v, DoLP; CIE x, y) are formed from
//! the totals over batches, so they do not depend on how the rays are split
//! into batches (issue 28, item 1). The same rays in 20 and in 200 batches
//! must agree bin by bin within their errors; the mean of per-batch ratios
//! (what the tool reported before) does not: √(Q² + U²)/I of a small batch
//! reads high.

mod common;

use lightguide::results::far_field::FarFieldTable;
use lightguide::run::RunOptions;
use lightguide::stats::Estimate;

/// A 20 × 20 × 4 mm Rayleigh slab (σ_s 0.1/mm, PMMA), lit on its −x edge
/// by a neutral white LED; far field in 5° × 15° bins.
fn slab(rays: u64, batches: u32) -> String {
    format!(
        r#"{{
      "name": "rayleigh-slab", "ambient": "air",
      "media": {{ "r": {{ "sigma_s": 0.1, "phase": {{ "type": "rayleigh" }} }} }},
      "bodies": [{{ "name": "slab", "shape": {{ "type": "box", "center": [0, 0, 0], "size": [20, 20, 4] }},
                   "material": "pmma", "medium": "r" }}],
      "sources": [{{ "type": "led", "name": "led", "position": [-10.05, 0, 0], "direction": [1, 0, 0],
                     "up": [0, 0, 1], "size": [2, 1], "pattern": {{ "type": "lambertian" }},
                     "spectrum": {{ "type": "white_led", "variant": "neutral" }}, "flux": {{ "lm": 10 }} }}],
      "observers": [{{ "type": "far_field", "name": "far", "theta_step_deg": 5, "phi_step_deg": 15 }}],
      "simulation": {{ "rays": {rays}, "batches": {batches}, "seed": 7, "polarization": "on" }}
    }}"#
    )
}

/// χ² per bin between two sets of estimates, over the bins where both are finite.
fn chi2(a: &[Estimate], b: &[Estimate]) -> (f64, usize) {
    let mut sum = 0.0;
    let mut n = 0;
    for (x, y) in a.iter().zip(b) {
        let v = x.std_err.powi(2) + y.std_err.powi(2);
        if x.mean.is_finite() && y.mean.is_finite() && v > 0.0 {
            sum += (x.mean - y.mean).powi(2) / v;
            n += 1;
        }
    }
    (sum / n.max(1) as f64, n)
}

#[test]
fn ratios_do_not_depend_on_the_batch_size() {
    let rays = common::env_u64("POOLED_RAYS", 2_000_000);
    let run = |batches: u32| {
        common::run_json_in(
            &slab(rays, batches),
            std::path::Path::new("."),
            RunOptions {
                threads: Some(2),
                ..Default::default()
            },
        )
    };
    let (few, many) = (run(20), run(200));
    let table = |r: &common::Run| {
        FarFieldTable::of(
            &r.device.far_fields[0],
            &r.result.far_fields[0],
            &r.result,
            0,
        )
    };
    let (tf, tm) = (table(&few), table(&many));
    let pick = |t: &FarFieldTable,
                f: fn(&lightguide::results::far_field::FarFieldBin) -> Estimate| {
        t.bins.iter().map(f).collect::<Vec<_>>()
    };
    let (dolp, nd) = chi2(&pick(&tf, |b| b.dolp), &pick(&tm, |b| b.dolp));
    let (x, nx) = chi2(&pick(&tf, |b| b.x), &pick(&tm, |b| b.x));
    let (y, _) = chi2(&pick(&tf, |b| b.y), &pick(&tm, |b| b.y));
    eprintln!("pooled: chi2 per bin DoLP {dolp:.2} over {nd} bins, x {x:.2}, y {y:.2} over {nx}");
    assert!(nd > 300, "only {nd} bins with DoLP in both runs");
    for (what, c) in [("DoLP", dolp), ("x", x), ("y", y)] {
        assert!(
            c <= 1.3,
            "{what}: chi2 per bin {c:.2} between 20 and 200 batches"
        );
    }
    // Every bin with light in the run has its ratio, whatever a batch saw.
    let lit = tm.bins.iter().filter(|b| b.flux_lm.mean > 0.0).count();
    let with_dolp = tm.bins.iter().filter(|b| b.dolp.mean.is_finite()).count();
    assert_eq!(lit, with_dolp);
    // The mean of per-batch ratios, on the same runs (each stored group is
    // one batch here), is biased: the test can fail.
    let per_batch = |r: &common::Run| -> Vec<Estimate> {
        let groups = r.result.far_field_bin_batches[0].groups();
        let nb = r.result.far_fields[0].len();
        assert_eq!(groups.len() as u32, r.result.batches);
        (0..nb)
            .map(|b| {
                let d: Vec<f64> = groups
                    .iter()
                    .map(|v| {
                        let (i, q, u) = (v[b], v[nb + b], v[2 * nb + b]);
                        if i > 0.0 {
                            (q * q + u * u).sqrt() / i
                        } else {
                            f64::NAN
                        }
                    })
                    .collect();
                let n = d.len() as f64;
                let mean = d.iter().sum::<f64>() / n;
                let var = d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
                Estimate {
                    mean,
                    std_err: (var / n).sqrt(),
                }
            })
            .collect()
    };
    let (old, _) = chi2(&per_batch(&few), &per_batch(&many));
    eprintln!("mean of per-batch ratios: chi2 per bin DoLP {old:.2}");
    assert!(
        old > 2.0,
        "the per-batch DoLP agrees across batch sizes ({old:.2}): the test sees no bias"
    );
}
