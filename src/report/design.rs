//! The optimizer's design report: OUT/optimize.html, one self-contained page
//! (images inlined) built from what `lightguide optimize` wrote — the
//! uniformity of the device as given, the starting design and the result
//! side by side with their errors, the design, the map's averages along
//! both axes, the iteration history, and links to the three full reports.

use std::fmt::Write;
use std::path::Path;

use serde_json::Value;

use super::html::{CSS, est, img, read};
use super::svg::esc;
use crate::Error;

pub fn design_html(dir: &Path) -> Result<String, Error> {
    let o: Value = serde_json::from_slice(&read(dir, "optimize.json")?)
        .map_err(|e| Error::Output(format!("{}: {e}", dir.join("optimize.json").display())))?;
    let device = o["device"].as_str().unwrap_or("device");
    let kind = o["design"]["kind"].as_str().unwrap_or("");
    let (what, csv) = if kind == "dots" {
        (
            format!(
                "printed dots on {} (reflectance {}, from a uniform {} % print)",
                o["design"]["face"].as_str().unwrap_or("?"),
                o["design"]["reflectance"],
                o["design"]["start_coverage"].as_f64().unwrap_or(f64::NAN) * 100.0
            ),
            "pattern",
        )
    } else {
        (
            format!(
                "the concentration profile of medium {} along {}",
                o["design"]["medium"].as_str().unwrap_or("?"),
                o["design"]["axis"].as_str().unwrap_or("?")
            ),
            "profile",
        )
    };
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>{t}</title><style>{CSS}</style></head><body><h1>{t}</h1>",
        t = esc(&format!("{device}: design of {what}"))
    );
    let sets: Vec<String> = o["set"]
        .as_array()
        .map(|a| {
            a.iter()
                .filter_map(|v| v.as_str())
                .map(String::from)
                .collect()
        })
        .unwrap_or_default();
    let _ = write!(
        h,
        "<p>{} iterations of {} rays (gain {}, {} queries per map cell), best #{} ({}); final runs of {} rays on another seed; {:.0} s on {} threads.{}</p>",
        o["iterations"],
        o["rays_per_iteration"],
        o["gain"],
        o["queries_per_cell"],
        o["best_iteration"],
        esc(o["selection"].as_str().unwrap_or("")),
        o["final_rays"],
        o["wall_s"].as_f64().unwrap_or(f64::NAN),
        o["threads"],
        if sets.is_empty() {
            String::new()
        } else {
            format!(" Device changed first: {}.", esc(&sets.join(", ")))
        }
    );
    // Figures side by side.
    let has_start = o["start"].is_object();
    let mut cols = vec![("as given", "before")];
    if has_start {
        cols.push(("start", "start"));
    }
    cols.push(("optimized", "after"));
    h.push_str("<h2>Uniformity (± SE, jackknife over batches)</h2><table><tr><th></th>");
    for (label, folder) in &cols {
        let _ = write!(h, "<th><a href=\"{folder}/report.html\">{label}</a></th>");
    }
    h.push_str("</tr>");
    for (label, key) in [
        ("VESA 9-point", "vesa_9_point"),
        ("13-point", "vesa_13_point"),
        ("L<sub>min</sub>/L<sub>avg</sub>", "min_over_avg"),
        ("L<sub>min</sub>/L<sub>max</sub>", "min_over_max"),
        ("CV", "cv"),
        ("mean luminance (cd/m²)", "mean_luminance_cd_m2"),
    ] {
        let _ = write!(h, "<tr><th>{label}</th>");
        for (_, folder) in &cols {
            let _ = write!(h, "<td>{}</td>", est(&o[*folder][key]));
        }
        h.push_str("</tr>");
    }
    h.push_str("<tr><th>efficiency</th>");
    for (_, folder) in &cols {
        let _ = write!(h, "<td>{}</td>", est(&o[format!("efficiency_{folder}")]));
    }
    h.push_str("</tr></table>");
    let verdict = |k: &str, what: &str| match o[k].as_bool() {
        Some(true) => {
            format!("<p>The 9-point figure rose by more than 2 joint SE over {what}.</p>")
        }
        Some(false) => format!(
            "<p>The 9-point figure did <b>not</b> rise by more than 2 joint SE over {what}.</p>"
        ),
        None => String::new(),
    };
    h.push_str(&verdict("raised_9_point_over_start", "the start"));
    h.push_str(&verdict("raised_9_point_over_given", "the device as given"));
    h.push_str("<h2>Design</h2>");
    h.push_str(&img(
        dir,
        &format!("{csv}.png"),
        &format!("the best {csv} ({csv}.csv)"),
    )?);
    h.push_str("<h2>Luminance averaged along each axis</h2>");
    h.push_str(&img(
        dir,
        "luminance-along-u.png",
        "averaged over v, along u",
    )?);
    h.push_str(&img(
        dir,
        "luminance-along-v.png",
        "averaged over u, along v",
    )?);
    h.push_str("<h2>Iterations</h2>");
    h.push_str(&img(
        dir,
        "uniformity-history.png",
        "uniformity per iteration",
    )?);
    let hist = String::from_utf8_lossy(&read(dir, "history.csv")?).into_owned();
    h.push_str("<table>");
    for (k, line) in hist.lines().enumerate() {
        let cells: Vec<&str> = line.split(',').collect();
        let tag = if k == 0 { "th" } else { "td" };
        h.push_str("<tr>");
        for c in cells {
            let _ = write!(h, "<{tag}>{}</{tag}>", esc(c));
        }
        h.push_str("</tr>");
    }
    h.push_str("</table>");
    let _ = write!(
        h,
        "<p class=\"small\">Files: {csv}.csv, history.csv, device-optimized.json (the device with the design, ready to run), optimize.json; full reports: {}.</p></body></html>\n",
        cols.iter()
            .map(|(l, f)| format!("<a href=\"{f}/report.html\">{l}</a>"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    Ok(h)
}

/// Write DIR/optimize.html atomically.
pub fn write_design_report(dir: &Path) -> Result<(), Error> {
    let html = design_html(dir)?;
    super::files::write_files_atomically(dir, &[("optimize.html".into(), html.into_bytes())])
}
