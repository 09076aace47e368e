//! `lightguide sweep DEVICE --set PATH=VALUES [--set …]`: CSV, JSON and plots.

use std::path::PathBuf;

use clap::Args;
use serde_json::json;

use crate::Error;
use crate::report::xy_plot::{XySeries, xy_png};
use crate::sweep::{Axis, SweepOptions, SweepResult, parse_set};

#[derive(Args, Debug)]
pub struct SweepArgs {
    pub device: PathBuf,
    /// PATH=VALUES: a JSON path into the device file (dots, list indices as
    /// numbers or [i]) and a..b:log:n, a..b:lin:n, a..b:n or v1,v2,…; several
    /// --set make a grid.
    #[arg(long = "set", required = true, value_parser = parse_set)]
    pub sets: Vec<Axis>,
    /// Output folder (default: reports/<device name>-sweep/).
    #[arg(long)]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub run: super::args::RunArgs,
}

fn plots(r: &SweepResult) -> Result<Vec<(String, Vec<u8>)>, Error> {
    let ax = &r.axes[0];
    let log_x = ax.spec.contains(":log:");
    let numeric = r.points.iter().all(|p| p[0].is_number());
    if !numeric {
        return Ok(Vec::new());
    }
    // One series per combination of the other axes.
    let others = |k: usize| -> String {
        r.axes[1..]
            .iter()
            .zip(&r.points[k][1..])
            .map(|(a, v)| format!("{}={v}", a.path.last().map_or("", |s| s.as_str())))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut groups: Vec<(String, Vec<usize>)> = Vec::new();
    for k in 0..r.points.len() {
        let key = others(k);
        match groups.iter_mut().find(|g| g.0 == key) {
            Some(g) => g.1.push(k),
            None => groups.push((key, vec![k])),
        }
    }
    let series_of = |col: &str, label: &str| -> Vec<XySeries> {
        let Some(c) = r.columns.iter().find(|c| c.name == col) else {
            return Vec::new();
        };
        groups
            .iter()
            .map(|(key, ks)| XySeries {
                name: if key.is_empty() {
                    label.to_string()
                } else {
                    format!("{label} ({key})")
                },
                points: ks
                    .iter()
                    .map(|&k| {
                        (
                            r.points[k][0].as_f64().unwrap_or(f64::NAN),
                            c.values[k].0,
                            c.values[k].1,
                        )
                    })
                    .collect(),
            })
            .collect()
    };
    let mut out = Vec::new();
    let x = ax.label();
    if r.columns.iter().any(|c| c.name == "efficiency") {
        out.push((
            "sweep-efficiency.png".to_string(),
            xy_png(
                "efficiency (emitting face / emitted) ± SE",
                &x,
                "efficiency",
                log_x,
                &series_of("efficiency", "efficiency"),
            )?,
        ));
    }
    let maps: Vec<String> = r
        .columns
        .iter()
        .filter_map(|c| {
            c.name
                .strip_suffix("_mean_luminance_cd_m2")
                .map(String::from)
        })
        .collect();
    for m in maps {
        let mut s = Vec::new();
        for (key, label) in [
            ("min_over_max", "Lmin/Lmax"),
            ("min_over_avg", "Lmin/Lavg"),
            ("vesa_9_point", "9-point"),
            ("vesa_13_point", "13-point"),
            ("cv", "CV"),
        ] {
            s.extend(series_of(&format!("{m}_{key}"), label));
        }
        out.push((
            format!("sweep-uniformity-{m}.png"),
            xy_png(
                &format!("uniformity of map {m:?} ± SE (jackknife)"),
                &x,
                "ratio",
                log_x,
                &s,
            )?,
        ));
        out.push((
            format!("sweep-luminance-{m}.png"),
            xy_png(
                &format!("mean luminance of map {m:?} ± SE"),
                &x,
                "cd/m²",
                log_x,
                &series_of(&format!("{m}_mean_luminance_cd_m2"), "mean luminance"),
            )?,
        ));
    }
    Ok(out)
}

pub fn run(a: SweepArgs) -> Result<(), Error> {
    // One path swept twice would silently take the second axis's values.
    for (i, s) in a.sets.iter().enumerate() {
        if a.sets[..i].iter().any(|t| t.path == s.path) {
            return Err(Error::option(
                format!("--set {}", s.name()),
                "this path is set twice; give its values in one --set",
            ));
        }
    }
    // Validate the unmodified device first: its errors point at the file.
    let base = crate::device::Device::load(&a.device)?;
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("reports").join(format!("{}-sweep", base.name)));
    let _lock = super::outdir::claim(&out)?;
    let points: usize = a.sets.iter().map(|s| s.values.len()).product();
    if !a.run.quiet {
        eprintln!(
            "sweep of {}: {points} points over {}",
            a.device.display(),
            a.sets
                .iter()
                .map(|s| format!("{} ({} values)", s.name(), s.values.len()))
                .collect::<Vec<_>>()
                .join(" × ")
        );
    }
    let r = crate::sweep::run(
        &a.device,
        a.sets.clone(),
        &SweepOptions {
            rays: a.run.rays,
            seed: a.run.seed,
            threads: a.run.threads,
            progress: !a.run.quiet,
        },
    )?;
    let mut files = vec![("sweep.csv".to_string(), r.csv())];
    files.extend(plots(&r)?);
    let summary = json!({
        "device": base.name,
        "device_file": a.device.display().to_string(),
        "axes": r.axes.iter().map(|x| json!({ "path": x.name(), "spec": x.spec, "values": x.values })).collect::<Vec<_>>(),
        "points": r.points.len(),
        "seed": "the same for every point (common random numbers)",
        "wall_s": r.wall_s.iter().sum::<f64>(),
        "columns": r.columns.iter().map(|c| c.name.clone()).collect::<Vec<_>>(),
    });
    files.push((
        "sweep.json".to_string(),
        serde_json::to_vec_pretty(&summary).unwrap_or_default(),
    ));
    crate::report::files::replace_run_outputs(&out, &files)?;
    println!(
        "sweep: {} points in {:.1} s; wrote {} into {}",
        r.points.len(),
        r.wall_s.iter().sum::<f64>(),
        files
            .iter()
            .map(|f| f.0.as_str())
            .collect::<Vec<_>>()
            .join(", "),
        out.display()
    );
    Ok(())
}
