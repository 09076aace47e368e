//! The optimizer's design report: OUT/optimize.html, one self-contained page
//! (images inlined) built from what `lightguide optimize` wrote — the
//! uniformity of the device as given, the starting design and the result
//! side by side with their errors, the design, the map's averages along
//! both axes, the iteration history, and links to the three full reports.

use std::fmt::Write;
use std::path::Path;

use super::format::est;
use super::html::{CSS, img, read};
use super::svg::esc;
use crate::Error;
use crate::results::Uniformity;
use crate::results::design::{DesignRecord, OptimizeSummary};
use crate::tally::Estimate;

/// A number as JSON writes it (1.0 stays "1.0"), as the page always showed it.
fn json_number(x: f64) -> String {
    serde_json::Value::from(x).to_string()
}

pub fn design_html(dir: &Path) -> Result<String, Error> {
    let o: OptimizeSummary = serde_json::from_slice(&read(dir, "optimize.json")?)
        .map_err(|e| Error::json(dir.join("optimize.json").display(), e))?;
    let device = &o.device;
    let (what, csv) = match &o.design {
        DesignRecord::Dots {
            face,
            reflectance,
            start_coverage,
        } => (
            format!(
                "printed dots on {face} (reflectance {}, from a uniform {} % print)",
                json_number(*reflectance),
                start_coverage * 100.0
            ),
            "pattern",
        ),
        DesignRecord::ConcentrationProfile { medium, axis } => (
            format!("the concentration profile of medium {medium} along {axis}"),
            "profile",
        ),
    };
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>{t}</title><style>{CSS}</style></head><body><h1>{t}</h1>",
        t = esc(&format!("{device}: design of {what}"))
    );
    let sets = &o.set;
    let _ = write!(
        h,
        "<p>{} iterations of {} rays (gain {}, {} queries per map cell), best #{} ({}); final runs of {} rays on another seed; {:.0} s on {} threads.{}</p>",
        o.iterations,
        o.rays_per_iteration,
        json_number(o.gain),
        o.queries_per_cell,
        o.best_iteration,
        esc(&o.selection),
        o.final_rays,
        o.wall_s,
        o.threads,
        if sets.is_empty() {
            String::new()
        } else {
            format!(" Device changed first: {}.", esc(&sets.join(", ")))
        }
    );
    // Figures side by side.
    // (label, folder, uniformity, efficiency) of each run compared.
    let mut cols = vec![("as given", "before", &o.before, o.efficiency_before)];
    if let (Some(u), Some(e)) = (&o.start, o.efficiency_start) {
        cols.push(("start", "start", u, e));
    }
    cols.push(("optimized", "after", &o.after, o.efficiency_after));
    h.push_str("<h2>Uniformity (± SE, jackknife over batches)</h2><table><tr><th></th>");
    for (label, folder, ..) in &cols {
        let _ = write!(h, "<th><a href=\"{folder}/report.html\">{label}</a></th>");
    }
    h.push_str("</tr>");
    let rows: [(&str, fn(&Uniformity) -> Estimate); 6] = [
        ("VESA 9-point", |u| u.vesa_9_point),
        ("13-point", |u| u.vesa_13_point),
        ("L<sub>min</sub>/L<sub>avg</sub>", |u| u.min_over_avg),
        ("L<sub>min</sub>/L<sub>max</sub>", |u| u.min_over_max),
        ("CV", |u| u.cv),
        ("mean luminance (cd/m²)", |u| u.mean_luminance_cd_m2),
    ];
    for (label, figure) in rows {
        let _ = write!(h, "<tr><th>{label}</th>");
        for (_, _, u, _) in &cols {
            let _ = write!(h, "<td>{}</td>", est(figure(u)));
        }
        h.push_str("</tr>");
    }
    h.push_str("<tr><th>efficiency</th>");
    for (.., e) in &cols {
        let _ = write!(h, "<td>{}</td>", est(*e));
    }
    h.push_str("</tr></table>");
    let verdict = |v: Option<bool>, what: &str| match v {
        Some(true) => {
            format!("<p>The 9-point figure rose by more than 2 joint SE over {what}.</p>")
        }
        Some(false) => format!(
            "<p>The 9-point figure did <b>not</b> rise by more than 2 joint SE over {what}.</p>"
        ),
        None => String::new(),
    };
    h.push_str(&verdict(o.raised_9_point_over_start, "the start"));
    h.push_str(&verdict(
        Some(o.raised_9_point_over_given),
        "the device as given",
    ));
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
            .map(|(l, f, ..)| format!("<a href=\"{f}/report.html\">{l}</a>"))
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
