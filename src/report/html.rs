//! The uniformity report: one self-contained HTML file per run (images
//! inlined as data URIs, charts as inline SVG, no scripts or fonts fetched),
//! built from what a run wrote into its folder (summary.json, the CSVs and
//! PNGs), so `lightguide report DIR` can rebuild it at any time.

use std::fmt::Write;
use std::path::Path;

use base64::Engine;
use serde_json::Value;

use super::format::est;
use super::svg::{Series, esc, heatmap, line_chart, sketch};
use crate::Error;
use crate::results::Summary;
use crate::results::colour::MapColour;
use crate::results::illuminance::IlluminanceSummary;
use crate::results::maps::MapSummary;
use crate::results::summary::FarFieldSummary;
use crate::results::viewing::{PlaneCurve, ViewingAngle};

pub(crate) fn read(dir: &Path, name: &str) -> Result<Vec<u8>, Error> {
    let p = dir.join(name);
    std::fs::read(&p).map_err(|e| Error::io(&p, e))
}

pub(crate) fn img(dir: &Path, name: &str, alt: &str) -> Result<String, Error> {
    let b = read(dir, name)?;
    Ok(format!(
        r#"<figure><img alt="{}" src="data:image/png;base64,{}"><figcaption>{}</figcaption></figure>"#,
        esc(alt),
        base64::engine::general_purpose::STANDARD.encode(b),
        esc(alt)
    ))
}

/// Rows of a CSV whose comment lines start with '#', as header → column.
fn table(bytes: &[u8]) -> Result<(Vec<String>, Vec<Vec<f64>>), Error> {
    let text = String::from_utf8_lossy(bytes);
    let body: String = text
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| format!("{l}\n"))
        .collect();
    let mut rd = csv::Reader::from_reader(body.as_bytes());
    let head: Vec<String> = rd
        .headers()
        .map_err(|e| Error::csv("report: CSV header", e))?
        .iter()
        .map(String::from)
        .collect();
    let mut rows = Vec::new();
    for r in rd.records() {
        let r = r.map_err(|e| Error::csv("report: CSV", e))?;
        rows.push(
            r.iter()
                .map(|x| x.parse::<f64>().unwrap_or(f64::NAN))
                .collect(),
        );
    }
    Ok((head, rows))
}

fn col(head: &[String], name: &str) -> Option<usize> {
    head.iter().position(|h| h == name)
}

pub(crate) const CSS: &str = "body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222;line-height:1.4}\
table{border-collapse:collapse;margin:0.5em 0}td,th{border:1px solid #ccc;padding:3px 8px;text-align:left}\
th{background:#f3f3f3}figure{display:inline-block;margin:0.5em}img{max-width:100%}\
h2{border-bottom:2px solid #ddd;padding-bottom:3px;margin-top:1.6em}pre{background:#f6f6f6;padding:0.6em;white-space:pre-wrap}\
.small{color:#666;font-size:90%}";

/// The report of the run in `dir`, from its summary.json and the files it names.
pub fn report_html(dir: &Path) -> Result<String, Error> {
    let s = read_summary(dir)?;
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>{} — lightguide report</title><style>{CSS}</style></head><body>",
        esc(&s.device)
    );
    let _ = write!(h, "<h1>{}</h1>", esc(&s.device));
    if let Some(d) = &s.description {
        let _ = write!(h, "<p>{}</p>", esc(d));
    }
    let _ = write!(
        h,
        "<p class=\"small\">lightguide {} · {} rays in {} batches (seed {}) · {} threads · {:.1} s · stopped on: {}</p>",
        esc(&s.lightguide_version),
        s.rays,
        s.batches,
        s.seed,
        s.threads,
        s.wall_s,
        esc(&s.stop_reason)
    );
    device_section(&mut h, &s);
    plan_section(&mut h, &s.plan);
    flux_section(&mut h, &s);
    for m in &s.luminance_maps {
        map_section(&mut h, dir, m)?;
    }
    for ff in &s.far_field {
        far_field_section(&mut h, dir, ff)?;
    }
    for m in &s.illuminance_maps {
        illuminance_section(&mut h, dir, m)?;
    }
    for st in &s.film_stacks {
        super::films::film_section(&mut h, st);
    }
    for c in &s.cameras {
        let _ = write!(h, "<h2>Camera “{}”</h2>", esc(&c.name));
        h.push_str(&img(
            dir,
            &c.image,
            &format!(
                "mean {:.0} cd/m², mean relative SE {:.1} % per pixel; tone map: {}",
                c.mean_luminance_cd_m2,
                100.0 * c.mean_relative_std_err,
                c.tone_map
            ),
        )?);
    }
    // A check a headless browser can read back: every image decoded, every chart laid out.
    h.push_str("<p id=\"render-check\" class=\"small\">render check: not run (scripts off)</p><script>window.addEventListener('load',function(){var i=document.images,ok=0;for(var k=0;k<i.length;k++){if(i[k].complete&&i[k].naturalWidth>0)ok++;}var s=document.querySelectorAll('svg.chart'),sv=0;for(var k=0;k<s.length;k++){var b=s[k].getBoundingClientRect();if(b.width>0&&b.height>0)sv++;}document.getElementById('render-check').textContent='render check: '+ok+'/'+i.length+' images, '+sv+'/'+s.length+' charts';});</script>");
    h.push_str("</body></html>\n");
    Ok(h)
}

/// summary.json of `dir` through the type it was written from.
fn read_summary(dir: &Path) -> Result<Summary, Error> {
    let path = dir.join("summary.json");
    Summary::from_json(&read(dir, "summary.json")?).map_err(|e| {
        Error::json(
            format!("{}: not a lightguide run's summary", path.display()),
            e,
        )
    })
}

/// Sketches of the bodies and emitters, and the tables of bodies and sources.
fn device_section(h: &mut String, s: &Summary) {
    h.push_str("<h2>Device</h2>");
    let g = &s.geometry;
    let boxes: Vec<(String, [f64; 3], [f64; 3])> = g
        .bodies
        .iter()
        .map(|b| (b.name.clone(), b.min_mm, b.max_mm))
        .collect();
    let srcs: Vec<([f64; 3], [f64; 3])> = g
        .sources
        .iter()
        .flat_map(|x| x.centers_mm.iter().map(|c| (*c, x.direction)))
        .collect();
    h.push_str(&sketch("top view (x–y)", (0, 1), ("x", "y"), &boxes, &srcs));
    h.push_str(&sketch(
        "side view (x–z)",
        (0, 2),
        ("x", "z"),
        &boxes,
        &srcs,
    ));
    h.push_str("<table><tr><th>body</th><th>shape</th><th>size (mm)</th><th>material</th><th>medium</th></tr>");
    for b in &g.bodies {
        let size: Vec<String> = (0..3)
            .map(|k| {
                format!("{:.4}", b.max_mm[k] - b.min_mm[k])
                    .trim_end_matches('0')
                    .trim_end_matches('.')
                    .to_string()
            })
            .collect();
        let _ = write!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            esc(&b.name),
            esc(&b.shape),
            size.join(" × "),
            esc(b.material.as_deref().unwrap_or("opaque")),
            esc(b.medium.as_deref().unwrap_or("–"))
        );
    }
    h.push_str("</table><table><tr><th>source</th><th>copies</th><th>flux (lm)</th><th>flux (W)</th><th>efficacy (lm/W)</th><th>ray file</th></tr>");
    for x in &s.sources {
        let _ = write!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{:.3}</td><td>{:.4}</td><td>{:.1}</td><td>{}</td></tr>",
            esc(&x.name),
            x.copies,
            x.flux_lm,
            x.flux_w,
            x.luminous_efficacy_lm_per_w,
            esc(x.ray_file.as_deref().unwrap_or("–"))
        );
    }
    h.push_str("</table>");
}

/// The run plan, key by key as it was printed.
fn plan_section(h: &mut String, plan: &Value) {
    h.push_str("<h2>Run plan</h2><pre>");
    if let Some(p) = plan.as_object() {
        for (k, v) in p {
            let text = match v {
                Value::String(t) => t.clone(),
                Value::Array(a) if a.is_empty() => "–".into(),
                Value::Array(a) => a
                    .iter()
                    .map(|x| x.as_str().map_or(x.to_string(), String::from))
                    .collect::<Vec<_>>()
                    .join("\n    "),
                o => o.to_string(),
            };
            let _ = writeln!(h, "{:18}{}", esc(k), esc(&text));
        }
    }
    h.push_str("</pre>");
}

/// Efficiency, where the flux went, and the colour of the light.
fn flux_section(h: &mut String, s: &Summary) {
    h.push_str("<h2>Efficiency and flux balance</h2><table>");
    if let (Some(eff), Some(eff_lm)) = (s.efficiency, s.efficiency_lm) {
        let _ = write!(
            h,
            "<tr><th>efficiency ({} / emitted), W</th><td>{}</td></tr><tr><th>efficiency, lm</th><td>{}</td></tr>",
            esc(s.emitting_face.as_deref().unwrap_or("")),
            est(eff),
            est(eff_lm)
        );
    }
    let fl = &s.flux;
    let _ = write!(
        h,
        "<tr><th>emitted</th><td>{} W · {} lm</td></tr>",
        est(fl.emitted_w),
        est(fl.emitted_lm)
    );
    for (terms, label) in [
        (&fl.escaped_lm, "escaped through"),
        (&fl.absorbed_lm, "absorbed in"),
    ] {
        for (face, v) in terms {
            if v.mean > 0.0 {
                let _ = write!(
                    h,
                    "<tr><th>{label} {}</th><td>{} lm</td></tr>",
                    esc(face),
                    est(*v)
                );
            }
        }
    }
    let _ = write!(
        h,
        "<tr><th>truncated · roulette</th><td>{} · {} lm</td></tr><tr><th>balance residual (relative)</th><td>{:.2e} (W) · {:.2e} (lm)</td></tr></table>",
        est(fl.truncated_lm),
        est(fl.roulette_lm),
        fl.balance_relative_residual_w,
        fl.balance_relative_residual_lm
    );
    for (c, label) in [
        (Some(&s.colour.emitted), "emitted light"),
        (
            s.colour.emitting_face.as_ref(),
            "light leaving the emitting face",
        ),
    ] {
        if let Some(c) = c {
            let _ = write!(
                h,
                "<p>Colour of the {label}: x = {}, y = {}, CCT {:.0} K, Duv {:.4}</p>",
                est(c.x),
                est(c.y),
                c.cct_k.unwrap_or(f64::NAN),
                c.duv.unwrap_or(f64::NAN)
            );
        }
    }
}

/// A luminance map: heat map with the measuring points, figures, profiles.
fn map_section(h: &mut String, dir: &Path, m: &MapSummary) -> Result<(), Error> {
    let _ = write!(h, "<h2>Luminance map “{}”</h2>", esc(&m.name));
    let u = &m.uniformity;
    let e = u.estimator.name();
    let (head, rows) = table(&read(dir, &m.file)?)?;
    let [nu, nv] = m.cells;
    let (li, si) = (
        col(&head, &format!("{e}_luminance_cd_m2")),
        col(&head, &format!("{e}_luminance_cd_m2_std_err")),
    );
    let (Some(li), Some(si), Some(xi)) = (li, si, col(&head, "x_mm")) else {
        return Err(Error::file(
            &m.file,
            format!("lacks the {e} luminance columns the report reads"),
        ));
    };
    if rows.len() != nu * nv {
        return Err(Error::file(
            &m.file,
            format!("has {} rows, the report expects {}", rows.len(), nu * nv),
        ));
    }
    let pos = |k: usize| [rows[k][xi], rows[k][xi + 1], rows[k][xi + 2]];
    let dist = |a: [f64; 3], b: [f64; 3]| {
        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
    };
    let pu = if nu > 1 { dist(pos(0), pos(1)) } else { 1.0 };
    let pv = if nv > 1 { dist(pos(0), pos(nu)) } else { pu };
    let lum: Vec<f64> = rows.iter().map(|r| r[li]).collect();
    let se: Vec<f64> = rows.iter().map(|r| r[si]).collect();
    let (p9, p13) = (&u.sample_points_uv.nine, &u.sample_points_uv.thirteen);
    h.push_str(&heatmap(
        &lum,
        nu,
        nv,
        pu * nu as f64,
        pv * nv as f64,
        "cd/m²",
        p9,
        p13.get(9..).unwrap_or(&[]),
    ));
    let _ = write!(
        h,
        "<p class=\"small\">{e} estimator; circles: the 9 points, squares: the 4 more of the 13 (each reads its cell). {} queries per cell per batch; kernel radius {:.3} → {:.3} mm (point–point, volume rule), {:.3} → {:.3} mm (ray, point–beam and surface, area rule).</p>",
        m.queries_per_cell_per_batch,
        m.radius_schedule.volume_kernel.first_batch_mm,
        m.radius_schedule.volume_kernel.last_batch_mm,
        m.radius_schedule.area_kernel.first_batch_mm,
        m.radius_schedule.area_kernel.last_batch_mm
    );
    if let Some(bar) = m.error_bars.get(&u.estimator) {
        let _ = write!(
            h,
            "<p class=\"small\">Error bars of the {e} map: {}.</p>",
            esc(bar)
        );
    }
    h.push_str("<table><tr><th>figure</th><th>as read ± SE (jackknife over batches)</th><th>bias-corrected ± error (bootstrap over batches)</th></tr>");
    let corrected = u.bias_corrected.named();
    for ((name, v), label) in u.named().into_iter().zip([
        "mean luminance (cd/m²)",
        "L_min / L_max",
        "L_min / L_avg",
        "coefficient of variation",
        "9-point uniformity (min/max)",
        "13-point uniformity (min/max)",
    ]) {
        let c = corrected
            .iter()
            .find(|(n, _)| *n == name)
            .map_or("— (linear: no bias)".to_string(), |(_, c)| est(*c));
        let _ = write!(
            h,
            "<tr><td>{label}</td><td>{}</td><td>{c}</td></tr>",
            est(v)
        );
    }
    h.push_str("</table>");
    h.push_str("<p class=\"small\">A figure picked from noisy cells (a minimum, a maximum, a spread) reads low or high by the cells' noise, which the jackknife SE does not include; the right-hand column removes that bias (docs/method.md §7) and its error includes the size of the correction. Both columns are in summary.json (<code>uniformity</code>, <code>uniformity.bias_corrected</code>).</p>");
    if let Some(c) = &m.colour {
        colour_section(h, dir, m, c, [pu * nu as f64, pv * nv as f64])?;
    }
    let row = nv / 2;
    let column = nu / 2;
    let prof_u: Vec<(f64, f64, f64)> = (0..nu)
        .map(|i| ((i as f64 + 0.5) * pu, lum[row * nu + i], se[row * nu + i]))
        .collect();
    let prof_v: Vec<(f64, f64, f64)> = (0..nv)
        .map(|j| {
            (
                (j as f64 + 0.5) * pv,
                lum[j * nu + column],
                se[j * nu + column],
            )
        })
        .collect();
    for (title, axis, colour, points) in [
        (
            format!("profile along u (row {row} of {nv})"),
            "u (mm)",
            "#1f77b4",
            prof_u,
        ),
        (
            format!("profile along v (column {column} of {nu})"),
            "v (mm)",
            "#d62728",
            prof_v,
        ),
    ] {
        h.push_str(&line_chart(
            &title,
            axis,
            "luminance (cd/m²)",
            &[Series {
                name: "luminance ± SE",
                colour,
                points,
            }],
            true,
        ));
    }
    Ok(())
}

/// A map's colour: Δu′v′ from its mean colour per cell, and the figures.
fn colour_section(
    h: &mut String,
    dir: &Path,
    m: &MapSummary,
    c: &MapColour,
    size_mm: [f64; 2],
) -> Result<(), Error> {
    let (head, rows) = table(&read(dir, &c.file)?)?;
    let Some(di) = col(&head, "duv_from_mean") else {
        return Err(Error::file(
            &c.file,
            "lacks duv_from_mean, which the report reads",
        ));
    };
    let duv: Vec<f64> = rows
        .iter()
        .map(|r| if r[di].is_finite() { r[di] } else { 0.0 })
        .collect();
    let [nu, nv] = m.cells;
    let p = &m.uniformity.sample_points_uv;
    let _ = write!(h, "<h3>Colour</h3>");
    h.push_str(&heatmap(
        &duv,
        nu,
        nv,
        size_mm[0],
        size_mm[1],
        "Δu′v′ from the mean colour",
        &p.nine,
        p.thirteen.get(9..).unwrap_or(&[]),
    ));
    let mc = &c.mean;
    let cct = mc.cct_k.map_or("— (off the Planckian locus)".into(), |t| {
        format!("{} K, Duv {:+.4}", est(t), mc.duv.unwrap_or(f64::NAN))
    });
    let _ = write!(
        h,
        "<p>Mean colour ({} estimator): x = {}, y = {}; u′ = {}, v′ = {}; CCT {cct}. Per cell: {}.</p>",
        c.estimator.name(),
        est(mc.x),
        est(mc.y),
        est(mc.u_prime),
        est(mc.v_prime),
        esc(&c.file)
    );
    h.push_str("<table><tr><th>colour uniformity</th><th>as read ± SE (jackknife)</th><th>bias-corrected ± error (bootstrap)</th></tr>");
    for ((_, raw, corrected), label) in c.named().into_iter().zip([
        "largest Δu′v′ between two cells",
        "largest Δu′v′ from the mean colour",
        "largest Δu′v′ among the 9 points",
        "largest Δu′v′ among the 13 points",
    ]) {
        let _ = write!(
            h,
            "<tr><td>{label}</td><td>{}</td><td>{}</td></tr>",
            est(raw),
            est(corrected)
        );
    }
    h.push_str("</table><p class=\"small\">A largest Δu′v′ is an extreme of noisy cells and reads high by their noise; the right-hand column removes that bias as for the luminance figures (it can fall below 0 where the noise is all there is). summary.json: <code>colour</code>.</p>");
    Ok(())
}

/// A far field: flux, polar plot, polarization and colour over angle.
fn far_field_section(h: &mut String, dir: &Path, ff: &FarFieldSummary) -> Result<(), Error> {
    let _ = write!(
        h,
        "<h2>Far field “{}”</h2><p>{} lm ({} W) reach the far field; data: {}, IES and LDT beside it.</p>",
        esc(&ff.name),
        format!("{:.3}", ff.flux_lm),
        format!("{:.4}", ff.flux_w),
        esc(&ff.file)
    );
    let stem = ff.file.trim_end_matches(".csv");
    if dir.join(format!("{stem}.png")).exists() {
        h.push_str(&img(
            dir,
            &format!("{stem}.png"),
            "polar intensity, C-planes (cd)",
        )?);
    }
    let pol = crate::results::file_name(crate::results::Output::Polarization, &ff.name, "png");
    if dir.join(&pol).exists() {
        h.push_str(&img(dir, &pol, "degree of linear polarization")?);
    }
    let (head, rows) = table(&read(dir, &ff.colour_file)?)?;
    if let (Some(t), Some(x), Some(y)) = (
        col(&head, "theta_deg"),
        col(&head, "cie_x"),
        col(&head, "cie_y"),
    ) {
        let series = |k: usize, name: &'static str, colour: &'static str| Series {
            name,
            colour,
            points: rows.iter().map(|r| (r[t], r[k], r[k + 1])).collect(),
        };
        h.push_str(&line_chart(
            "colour over angle (per θ ring)",
            "θ (deg)",
            "CIE 1931 chromaticity",
            &[series(x, "x", "#d62728"), series(y, "y", "#2ca02c")],
            false,
        ));
    }
    if let Some(v) = &ff.viewing_angle {
        viewing_section(h, v);
        if let Some(c) = &v.conoscope {
            let png = c.file.replace(".csv", ".png");
            if dir.join(&png).exists() {
                h.push_str(&img(
                    dir,
                    &png,
                    &format!(
                        "conoscope: luminance in every bin out to 80° ({}; data: {})",
                        v.face, c.file
                    ),
                )?);
            }
        }
    }
    Ok(())
}

/// A face's luminance and colour shift against viewing angle.
/// An illuminance map: its figures (raw and bias-corrected) and picture.
fn illuminance_section(h: &mut String, dir: &Path, m: &IlluminanceSummary) -> Result<(), Error> {
    let _ = write!(
        h,
        "<h2>Illuminance map “{}”</h2><p class=\"small\">{} ({:.1} × {:.1} mm, {}×{} cells): the light arriving at it{}; {}.</p>",
        esc(&m.name),
        esc(&m.surface),
        m.size_mm[0],
        m.size_mm[1],
        m.cells[0],
        m.cells[1],
        if m.surface == "rectangle" {
            " on the side its normal faces"
        } else {
            " from outside the body"
        },
        esc(&m.error_bar)
    );
    let bc = &m.bias_corrected;
    let _ = write!(
        h,
        "<table><tr><th>figure</th><th>value ± SE</th><th>bias-corrected ± SE</th></tr>\
         <tr><td>mean illuminance (lx)</td><td>{}</td><td></td></tr>\
         <tr><td>mean irradiance (W/m²)</td><td>{}</td><td></td></tr>\
         <tr><td>flux arriving (lm)</td><td>{}</td><td></td></tr>",
        est(m.mean_illuminance_lx),
        est(m.mean_irradiance_w_m2),
        est(m.flux_lm)
    );
    for (name, raw, c) in [
        (
            "E<sub>min</sub>/E<sub>max</sub>",
            m.min_over_max,
            bc.min_over_max,
        ),
        (
            "E<sub>min</sub>/E<sub>avg</sub>",
            m.min_over_avg,
            bc.min_over_avg,
        ),
        ("CV", m.cv, bc.cv),
        ("9-point min/max", m.vesa_9_point, bc.vesa_9_point),
        ("13-point min/max", m.vesa_13_point, bc.vesa_13_point),
    ] {
        let _ = write!(
            h,
            "<tr><td>{name}</td><td>{}</td><td>{}</td></tr>",
            est(raw),
            est(c)
        );
    }
    h.push_str("</table>");
    h.push_str(&img(
        dir,
        &m.image,
        &format!("illuminance on {} (lx)", m.name),
    )?);
    Ok(())
}

fn viewing_section(h: &mut String, v: &ViewingAngle) {
    let _ = write!(h, "<h3>Viewing angle of face {}</h3>", esc(&v.face));
    let plane = |c: &PlaneCurve, colour_shift: bool| -> Vec<(f64, f64, f64)> {
        let q = if colour_shift {
            &c.duv_from_normal
        } else {
            &c.luminance_cd_m2
        };
        c.theta_deg
            .iter()
            .zip(q)
            .map(|(t, e)| (*t, e.mean, e.std_err))
            .collect()
    };
    for (title, unit, colour_shift) in [
        (
            "luminance against viewing angle (face average)",
            "luminance (cd/m²)",
            false,
        ),
        (
            "colour shift against viewing angle",
            "Δu′v′ from the normal",
            true,
        ),
    ] {
        h.push_str(&line_chart(
            title,
            "θ (deg)",
            unit,
            &[
                Series {
                    name: "horizontal",
                    colour: "#1f77b4",
                    points: plane(&v.horizontal, colour_shift),
                },
                Series {
                    name: "vertical",
                    colour: "#d62728",
                    points: plane(&v.vertical, colour_shift),
                },
            ],
            true,
        ));
    }
    let half = |c: &PlaneCurve| {
        c.half_luminance_deg
            .iter()
            .map(|x| {
                x.map_or("beyond the last angle".to_string(), |e| {
                    format!("{}°", est(e))
                })
            })
            .collect::<Vec<_>>()
            .join(" and ")
    };
    let _ = write!(
        h,
        "<p>Half-luminance angles (negative and positive side): horizontal {}, vertical {}. Data: {}. <span class=\"small\">{}.</span></p>",
        half(&v.horizontal),
        half(&v.vertical),
        esc(&v.file),
        esc(&v.method)
    );
}

/// Write DIR/report.html atomically.
pub fn write_report(dir: &Path) -> Result<(), Error> {
    let html = report_html(dir)?;
    super::files::write_files_atomically(dir, &[("report.html".into(), html.into_bytes())])?;
    super::files::add_run_outputs(dir, &["report.html"])
}
