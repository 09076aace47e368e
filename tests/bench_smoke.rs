//! The benchmark runs at a CI size, writes its files, and what it measures
//! holds together: every estimator agrees with the long reference run within
//! its own and the reference's error, skips that change nothing leave the
//! result equal within error, and memory does not grow with forward rays.

use lightguide::bench::{BenchOptions, Size, run};

#[test]
fn bench_smoke_size_runs_and_is_consistent() {
    let rep = run(&BenchOptions {
        size: Size::Smoke,
        threads: 2,
        progress: false,
    })
    .unwrap_or_else(|e| panic!("{e}"));
    let names: Vec<&str> = rep.files.iter().map(|f| f.0.as_str()).collect();
    for want in [
        "README.md",
        "summary.json",
        "estimators.csv",
        "crossover.csv",
        "throughput.csv",
        "skips.csv",
        "time_to_target.csv",
        "rmse_vs_time.png",
        "rmse_vs_rays.png",
    ] {
        assert!(names.contains(&want), "{want} missing from {names:?}");
    }
    let csv = String::from_utf8(
        rep.files
            .iter()
            .find(|f| f.0 == "estimators.csv")
            .unwrap()
            .1
            .clone(),
    )
    .unwrap();
    let mut rows = 0;
    for line in csv.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let (est, rmse, se, ref_se) = (
            f[2],
            f[6].parse::<f64>().unwrap(),
            f[7].parse::<f64>().unwrap(),
            f[8].parse::<f64>().unwrap(),
        );
        assert!(
            rmse.is_finite() && se.is_finite() && ref_se.is_finite(),
            "{line}"
        );
        // Against the column estimator's long run (kernel-free): point, beam
        // and ray are consistent estimators, within 4 joint SE (+2 % for the
        // progressive radius's remaining bias), the column estimator within
        // 4 SE of its own reference plus 2 %. The forward-only estimate
        // averages over a 10° cone: 5 % more.
        let floor = if est == "forward" { 0.07 } else { 0.02 };
        assert!(
            rmse <= 4.0 * (se * se + ref_se * ref_se).sqrt() + floor,
            "{line}"
        );
        rows += 1;
    }
    assert_eq!(
        rows,
        2 * 5 * 2,
        "2 concentrations × 5 estimators × 2 ladder steps"
    );
    // Time to target: each run reached its target or its cap, and its map
    // agrees with the independent reference as its error bars say: the map
    // error within 4 × the map's reached SE (+1 % for the reference's
    // remaining noise), χ² per cell below 2.
    let tt = rep.summary["time_to_target"].as_array().unwrap();
    assert_eq!(tt.len(), 2, "one slab × map and cells");
    for r in tt {
        let f = |k: &str| r[k].as_f64().unwrap_or(f64::NAN);
        assert!(f("wall_s") > 0.0 && f("batches") >= 20.0, "{r}");
        assert!(f("chi2_per_cell") < 2.0, "{r}");
        if r["rule"] == "map" {
            assert!(f("achieved") <= f("target"), "{r}");
            assert!(f("map_error") <= 4.0 * f("achieved") + 0.01, "{r}");
        }
    }
    // Skips that change nothing physical: equal within 4 SE.
    for s in rep.summary["skips"].as_array().unwrap() {
        let name = s["skip"].as_str().unwrap();
        if name != "polarization" {
            assert!(s["z"].as_f64().unwrap().abs() < 4.0, "{s}");
        }
    }
    let mem = rep.summary["throughput"]["memory"].as_array().unwrap();
    let (m1, m10) = (
        mem[0]["peak_rss_mb"].as_f64().unwrap(),
        mem[1]["peak_rss_mb"].as_f64().unwrap(),
    );
    if m1.is_finite() && m10.is_finite() {
        assert!(
            m10 < 1.5 * m1 + 5.0,
            "memory grew with forward rays: {m1} → {m10} MB"
        );
    }
}
