//! `lightguide optimize`: design a printed-dot pattern, or a concentration
//! profile, that flattens a map.

use std::path::PathBuf;

use clap::Args;

use crate::Error;
use crate::optimize::{Design, Evaluation, OptimizeOptions, Outcome, optimize};
use crate::report::xy_plot::{XySeries, xy_png};
use crate::results::Uniformity;
use crate::results::design::{DesignRecord, OptimizeSummary};
use crate::stats::Estimate;

#[derive(Args, Debug)]
pub struct OptimizeArgs {
    pub device: PathBuf,
    /// Change the device before optimizing, PATH=VALUE (JSON path as in
    /// `sweep`); repeatable. E.g. media.diffuser.sigma_s=0.002 for a clear guide.
    #[arg(long = "set", value_parser = crate::sweep::parse_set)]
    pub sets: Vec<crate::sweep::Axis>,
    /// The box face that gets the dots, "<body>.<face>" (parallel to the map's face).
    #[arg(long, required_unless_present = "medium", conflicts_with = "medium")]
    pub face: Option<String>,
    /// Instead of dots: design this medium's concentration profile (the
    /// medium of the map's body) along --axis.
    #[arg(long, requires = "axis")]
    pub medium: Option<String>,
    /// The profile's axis, x, y or z (in the plane of the map's face).
    #[arg(long, value_parser = ["x", "y", "z"])]
    pub axis: Option<String>,
    /// The luminance map to flatten (default: the device's first).
    #[arg(long)]
    pub map: Option<String>,
    /// Reflectance of the white dots.
    #[arg(long, default_value_t = 0.9)]
    pub reflectance: f64,
    /// Coverage of the uniform print the dots start from.
    #[arg(long, default_value_t = 0.05)]
    pub start: f64,
    /// Queries per map cell in the optimizer's runs (at least the device's).
    #[arg(long, default_value_t = 8)]
    pub queries: u32,
    /// Pattern cells, e.g. 10x6 (must divide the map's cells).
    #[arg(long, value_parser = parse_cells, conflicts_with = "medium")]
    pub pattern_cells: Option<[usize; 2]>,
    /// Profile cells along --axis (must divide the map's cells along it).
    #[arg(long, requires = "medium")]
    pub profile_cells: Option<usize>,
    /// Update gain γ of c ← c (L̄/L)^γ.
    #[arg(long, default_value_t = 0.8)]
    pub gain: f64,
    #[arg(long, default_value_t = 12, value_parser = clap::value_parser!(u32).range(1..=10_000))]
    pub iterations: u32,
    /// Stop iterating after this long (e.g. 2m).
    #[arg(long, value_parser = super::parse_duration)]
    pub time: Option<f64>,
    /// Rays of the final evaluations, e.g. 8e6 (default: 4 × rays).
    #[arg(long, value_parser = super::args::ray_count)]
    pub final_rays: Option<u64>,
    /// Output folder (default: reports/<device name>-optimized/).
    #[arg(long)]
    pub out: Option<PathBuf>,
    // --rays per iteration; --seed: iteration k runs seed + 1 + k, the final runs seed + 1000003.
    #[command(flatten)]
    pub run: super::args::RunArgs,
}

fn parse_cells(s: &str) -> Result<[usize; 2], String> {
    let (a, b) = s
        .split_once(['x', '×'])
        .ok_or_else(|| format!("{s:?}: use NUxNV, e.g. 10x6"))?;
    let p = |x: &str| {
        x.trim()
            .parse::<usize>()
            .map_err(|_| format!("{s:?}: use NUxNV, e.g. 10x6"))
    };
    Ok([p(a)?, p(b)?])
}

/// The design the arguments ask for, the numbers checked.
fn design(a: &OptimizeArgs) -> Result<Design, Error> {
    if !(a.reflectance > 0.0 && a.reflectance <= 1.0) {
        return Err(Error::option(
            format!("--reflectance {}", a.reflectance),
            "must lie in (0, 1]",
        ));
    }
    if !(a.start > 0.0 && a.start <= 1.0) {
        return Err(Error::option(
            format!("--start {}", a.start),
            "must lie in (0, 1]",
        ));
    }
    if !(a.gain > 0.0 && a.gain <= 2.0) {
        return Err(Error::option(
            format!("--gain {}", a.gain),
            "must lie in (0, 2]",
        ));
    }
    let design = match (&a.face, &a.medium) {
        (Some(face), None) => Design::Dots {
            face: face.clone(),
            reflectance: a.reflectance,
            start: a.start,
            cells: a.pattern_cells,
        },
        (None, Some(medium)) => Design::Concentration {
            medium: medium.clone(),
            axis: match a.axis.as_deref() {
                Some("x") => 0,
                Some("y") => 1,
                Some("z") => 2,
                _ => return Err(Error::option("--medium", "needs --axis x, y or z")),
            },
            cells: a.profile_cells,
        },
        _ => {
            return Err(Error::option(
                "optimize",
                "give --face (dots) or --medium (profile)",
            ));
        }
    };
    Ok(design)
}

pub fn run(a: OptimizeArgs) -> Result<(), Error> {
    let design = design(&a)?;
    let d = crate::device::Device::load(&a.device)?;
    let rays = a.run.rays.unwrap_or(d.simulation.rays);
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("reports").join(format!("{}-optimized", d.name)));
    let _lock = super::outdir::claim(&out)?;
    let o = OptimizeOptions {
        sets: a.sets.clone(),
        design: design.clone(),
        map: a.map.clone(),
        gain: a.gain,
        iterations: a.iterations,
        time_limit_s: a.time,
        rays,
        final_rays: a.final_rays.unwrap_or(4 * rays),
        seed: a.run.seed,
        threads: a.run.threads,
        queries_per_cell: a.queries,
        progress: !a.run.quiet,
    };
    let t0 = std::time::Instant::now();
    let r = optimize(&a.device, &o)?;
    // Reports of the device as given, the starting design and the best one, each complete.
    let mut evals = vec![("before", &r.before)];
    if let Some(st) = &r.start {
        evals.push(("start", st));
    }
    evals.push(("after", &r.after));
    for (name, ev) in &evals {
        let dir = out.join(name);
        let results = crate::results::Results::new(&ev.device, &ev.scene, &ev.result);
        crate::report::write_all(&dir, &ev.device, &results)?;
        crate::report::html::write_report(&dir)?;
    }
    let csv_name = match &design {
        Design::Dots { .. } => "pattern.csv",
        Design::Concentration { .. } => "profile.csv",
    };
    let summary = record(&a, &d.name, &design, &r, &o, t0.elapsed().as_secs_f64());
    let files = vec![
        (csv_name.to_string(), r.pattern_csv()),
        ("history.csv".to_string(), r.history_csv()),
        ("uniformity-history.png".to_string(), history_png(&r)?),
        (csv_name.replace(".csv", ".png"), r.design_png()?),
        ("luminance-along-u.png".to_string(), r.profiles_png(true)?),
        ("luminance-along-v.png".to_string(), r.profiles_png(false)?),
        (
            "device-optimized.json".to_string(),
            serde_json::to_vec_pretty(&{
                // It lives in OUT: its file references must resolve from there.
                let mut doc = r.optimized_json.clone();
                let from = a.device.parent().unwrap_or(std::path::Path::new("."));
                let from = if from.as_os_str().is_empty() {
                    std::path::Path::new(".")
                } else {
                    from
                };
                crate::device::files::relocate_references(&mut doc, from, &out);
                doc
            })
            .unwrap_or_default(),
        ),
        (
            "optimize.json".to_string(),
            summary
                .to_json()
                .map(String::into_bytes)
                .unwrap_or_default(),
        ),
    ];
    // A rerun into the same folder replaces the other design's table.
    let other = if csv_name == "pattern.csv" {
        "profile.csv"
    } else {
        "pattern.csv"
    };
    let _ = std::fs::remove_file(out.join(other));
    let _ = std::fs::remove_file(out.join(other.replace(".csv", ".png")));
    crate::report::files::write_files_atomically(&out, &files)?;
    crate::report::design::write_design_report(&out)?;
    let folders: Vec<&str> = evals.iter().map(|e| e.0).collect();
    print_outcome(
        &r,
        &design,
        &folders,
        csv_name,
        t0.elapsed().as_secs_f64(),
        &out,
    );
    Ok(())
}

/// The uniformity figures of every iteration, ± SE.
fn history_png(r: &Outcome) -> Result<Vec<u8>, Error> {
    let series = |fig: fn(&Uniformity) -> Estimate, label: &str| XySeries {
        name: label.into(),
        points: r
            .history
            .iter()
            .map(|h| {
                (
                    h.k as f64,
                    fig(&h.uniformity).mean,
                    fig(&h.uniformity).std_err,
                )
            })
            .collect(),
    };
    xy_png(
        "uniformity per iteration (each its own run and seed) ± SE",
        "iteration",
        "ratio",
        false,
        &[
            series(|u| u.vesa_9_point, "9-point"),
            series(|u| u.vesa_13_point, "13-point"),
            series(|u| u.min_over_avg, "Lmin/Lavg"),
            series(|u| u.cv, "CV"),
        ],
    )
}

/// Whether the result's 9-point figure rose measurably over `from`: by
/// more than 2 joint standard errors.
fn raised(r: &Outcome, from: &Evaluation) -> bool {
    let (b, x) = (
        from.uniformity.vesa_9_point,
        r.after.uniformity.vesa_9_point,
    );
    x.mean - b.mean > 2.0 * (b.std_err * b.std_err + x.std_err * x.std_err).sqrt()
}

/// optimize.json.
fn record(
    a: &OptimizeArgs,
    device: &str,
    design: &Design,
    r: &Outcome,
    o: &OptimizeOptions,
    wall_s: f64,
) -> OptimizeSummary {
    let efficiency = |ev: &Evaluation| crate::results::efficiency_w(&ev.result);
    let design_record = match design {
        Design::Dots {
            face,
            reflectance,
            start,
            ..
        } => DesignRecord::Dots {
            face: face.clone(),
            reflectance: *reflectance,
            start_coverage: *start,
        },
        Design::Concentration { medium, axis, .. } => DesignRecord::ConcentrationProfile {
            medium: medium.clone(),
            axis: ["x", "y", "z"][*axis].into(),
        },
    };
    OptimizeSummary {
        device: device.to_string(),
        design: design_record,
        set: a
            .sets
            .iter()
            .map(|s| format!("{}={}", s.name(), s.spec))
            .collect(),
        design_cells: r.pattern_cells,
        iterations: r.history.len(),
        best_iteration: r.best,
        selection: "the iteration whose map, averaged over the design cells, has the lowest CV"
            .into(),
        gain: a.gain,
        queries_per_cell: a.queries,
        rays_per_iteration: o.rays,
        final_rays: o.final_rays,
        threads: r.after.result.threads,
        wall_s,
        before: r.before.uniformity.clone(),
        start: r.start.as_ref().map(|e| e.uniformity.clone()),
        after: r.after.uniformity.clone(),
        efficiency_before: efficiency(&r.before),
        efficiency_start: r.start.as_ref().map(efficiency),
        efficiency_after: efficiency(&r.after),
        raised_9_point_over_given: raised(r, &r.before),
        raised_9_point_over_start: r.start.as_ref().map(|s| raised(r, s)),
    }
}

/// The closing lines: the 9-point figures before and after, what was written.
fn print_outcome(
    r: &Outcome,
    design: &Design,
    folders: &[&str],
    csv_name: &str,
    wall_s: f64,
    out: &std::path::Path,
) {
    let f9 = |ev: &Evaluation| {
        let (m, e) = (
            ev.uniformity.vesa_9_point.mean,
            ev.uniformity.vesa_9_point.std_err,
        );
        format!("{m:.3} ± {e:.3}")
    };
    let mut line = format!(
        "optimize: 9-point uniformity {} (device as given)",
        f9(&r.before)
    );
    if let Some(st) = &r.start {
        line += &format!(", {} (uniform print, the start)", f9(st));
    }
    line += &format!(
        " → {} (best of {} iterations, #{}), {:.0} s; wrote {} into {}",
        f9(&r.after),
        r.history.len(),
        r.best,
        wall_s,
        folders
            .iter()
            .map(|e| format!("{e}/"))
            .chain(
                [
                    csv_name,
                    "history.csv",
                    "device-optimized.json",
                    "optimize.html",
                    "plots"
                ]
                .map(String::from),
            )
            .collect::<Vec<_>>()
            .join(", "),
        out.display()
    );
    if !raised(r, &r.before) {
        let hint = match &design {
            Design::Dots { .. } => {
                "; keep the device as it is, or free the extraction for the dots (e.g. --set a lower diffuser concentration)"
            }
            Design::Concentration { .. } => "",
        };
        println!(
            "optimize: the design did not raise the 9-point uniformity measurably (> 2 SE) above the device as given{hint}"
        );
    }
    println!("{line}");
}
