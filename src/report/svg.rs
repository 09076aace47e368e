//! Small SVG charts for the HTML report, written as text (no dependencies):
//! a false-colour map with its colour bar and sample points, x–y line charts
//! with error bars, and an orthographic sketch of the device's boxes.

use std::fmt::Write;

use super::format::num;
use super::ramp::ramp;

/// Escape text for XML.
pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn ticks(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if !(hi > lo) {
        return vec![lo];
    }
    let raw = (hi - lo) / n as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|k| k * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let mut t = (lo / step).ceil() * step;
    let mut out = Vec::new();
    while t <= hi + 1e-9 * step {
        out.push(t);
        t += step;
    }
    out
}

/// A map of `nu × nv` cells (first index fastest) over a `width × height`
/// mm face, coloured from 0 to its maximum, with a colour bar in `unit` and
/// the sampled-uniformity points (fractions of the face) drawn on it:
/// circles for the 9 points, squares for the four more of the 13.
pub fn heatmap(
    values: &[f64],
    nu: usize,
    nv: usize,
    width_mm: f64,
    height_mm: f64,
    unit: &str,
    points9: &[[f64; 2]],
    points13: &[[f64; 2]],
) -> String {
    let plot_w = 720.0;
    let plot_h = (plot_w * height_mm / width_mm.max(1e-9)).clamp(120.0, 720.0);
    let (ml, mt, mb) = (60.0, 20.0, 45.0);
    let (w, h) = (ml + plot_w + 130.0, mt + plot_h + mb);
    let vmax = values
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max)
        .max(1e-300);
    let mut s = String::new();
    let _ = write!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" class="chart" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif" font-size="12">"#
    );
    let (cw, ch) = (plot_w / nu as f64, plot_h / nv as f64);
    for j in 0..nv {
        for i in 0..nu {
            let v = values[j * nu + i];
            let c = ramp(if v.is_finite() { v / vmax } else { 0.0 });
            // v grows upward: row j = 0 at the bottom.
            let y = mt + plot_h - (j + 1) as f64 * ch;
            let _ = write!(
                s,
                r#"<rect x="{:.2}" y="{:.2}" width="{:.2}" height="{:.2}" fill="rgb({},{},{})"><title>cell ({i}, {j}): {} {unit}</title></rect>"#,
                ml + i as f64 * cw,
                y,
                cw + 0.3,
                ch + 0.3,
                c.0,
                c.1,
                c.2,
                num(v)
            );
        }
    }
    let _ = write!(
        s,
        r##"<rect x="{ml}" y="{mt}" width="{plot_w}" height="{plot_h}" fill="none" stroke="#333"/>"##
    );
    for t in ticks(0.0, width_mm, 8) {
        let x = ml + t / width_mm * plot_w;
        let _ = write!(
            s,
            r##"<line x1="{x:.1}" y1="{:.1}" x2="{x:.1}" y2="{:.1}" stroke="#333"/><text x="{x:.1}" y="{:.1}" text-anchor="middle">{}</text>"##,
            mt + plot_h,
            mt + plot_h + 5.0,
            mt + plot_h + 18.0,
            num(t)
        );
    }
    for t in ticks(0.0, height_mm, 6) {
        let y = mt + plot_h - t / height_mm * plot_h;
        let _ = write!(
            s,
            r##"<line x1="{:.1}" y1="{y:.1}" x2="{ml}" y2="{y:.1}" stroke="#333"/><text x="{:.1}" y="{:.1}" text-anchor="end">{}</text>"##,
            ml - 5.0,
            ml - 8.0,
            y + 4.0,
            num(t)
        );
    }
    let _ = write!(
        s,
        r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">u (mm, face coordinates)</text>"#,
        ml + plot_w / 2.0,
        h - 6.0
    );
    let _ = write!(
        s,
        r#"<text x="14" y="{:.1}" text-anchor="middle" transform="rotate(-90 14 {:.1})">v (mm)</text>"#,
        mt + plot_h / 2.0,
        mt + plot_h / 2.0
    );
    for (k, p) in points9.iter().chain(points13.iter()).enumerate() {
        let (x, y) = (ml + p[0] * plot_w, mt + plot_h - p[1] * plot_h);
        if k < points9.len() {
            let _ = write!(
                s,
                r#"<circle cx="{x:.1}" cy="{y:.1}" r="7" fill="none" stroke="white" stroke-width="2"/><circle cx="{x:.1}" cy="{y:.1}" r="9" fill="none" stroke="black" stroke-width="1"/>"#
            );
        } else {
            let _ = write!(
                s,
                r#"<rect x="{:.1}" y="{:.1}" width="12" height="12" fill="none" stroke="white" stroke-width="2"/><rect x="{:.1}" y="{:.1}" width="16" height="16" fill="none" stroke="black"/>"#,
                x - 6.0,
                y - 6.0,
                x - 8.0,
                y - 8.0
            );
        }
    }
    // Colour bar.
    let (bx, bw) = (ml + plot_w + 25.0, 18.0);
    let steps = 64;
    for k in 0..steps {
        let t = (k as f64 + 0.5) / steps as f64;
        let c = ramp(t);
        let y = mt + plot_h * (1.0 - (k + 1) as f64 / steps as f64);
        let _ = write!(
            s,
            r#"<rect x="{bx}" y="{y:.2}" width="{bw}" height="{:.2}" fill="rgb({},{},{})"/>"#,
            plot_h / steps as f64 + 0.3,
            c.0,
            c.1,
            c.2
        );
    }
    for t in ticks(0.0, vmax, 6) {
        let y = mt + plot_h * (1.0 - t / vmax);
        let _ = write!(
            s,
            r##"<line x1="{:.1}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="#333"/><text x="{:.1}" y="{:.1}">{}</text>"##,
            bx + bw,
            bx + bw + 4.0,
            bx + bw + 7.0,
            y + 4.0,
            num(t)
        );
    }
    let _ = write!(
        s,
        r#"<text x="{bx}" y="{:.1}">{}</text></svg>"#,
        mt + plot_h + 18.0,
        esc(unit)
    );
    s
}

/// One series of a line chart: points (x, y, ±err) and a colour.
pub struct Series<'a> {
    pub name: &'a str,
    pub colour: &'a str,
    pub points: Vec<(f64, f64, f64)>,
}

pub fn line_chart(
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    y_from_zero: bool,
) -> String {
    let (w, h) = (560.0, 320.0);
    let (ml, mr, mt, mb) = (70.0, 20.0, 30.0, 45.0);
    let (pw, ph) = (w - ml - mr, h - mt - mb);
    let all = series
        .iter()
        .flat_map(|s| s.points.iter())
        .filter(|p| p.1.is_finite());
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for p in all {
        x0 = x0.min(p.0);
        x1 = x1.max(p.0);
        let e = if p.2.is_finite() { p.2 } else { 0.0 };
        y0 = y0.min(p.1 - e);
        y1 = y1.max(p.1 + e);
    }
    if !x0.is_finite() {
        (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
    }
    if y_from_zero {
        y0 = y0.min(0.0);
    }
    if !(x1 > x0) {
        x1 = x0 + 1.0;
    }
    if !(y1 > y0) {
        y1 = y0 + 1.0;
    }
    let pad = 0.05 * (y1 - y0);
    let (y0, y1) = (
        if y_from_zero && y0 >= 0.0 {
            0.0
        } else {
            y0 - pad
        },
        y1 + pad,
    );
    let sx = |x: f64| ml + (x - x0) / (x1 - x0) * pw;
    let sy = |y: f64| mt + ph - (y - y0) / (y1 - y0) * ph;
    let mut s = String::new();
    let _ = write!(
        s,
        r##"<svg xmlns="http://www.w3.org/2000/svg" class="chart" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif" font-size="12"><text x="{:.1}" y="18" text-anchor="middle" font-size="14">{}</text><rect x="{ml}" y="{mt}" width="{pw}" height="{ph}" fill="none" stroke="#333"/>"##,
        w / 2.0,
        esc(title)
    );
    for t in ticks(x0, x1, 7) {
        let _ = write!(
            s,
            r##"<line x1="{0:.1}" y1="{1:.1}" x2="{0:.1}" y2="{2:.1}" stroke="#ddd"/><text x="{0:.1}" y="{3:.1}" text-anchor="middle">{4}</text>"##,
            sx(t),
            mt,
            mt + ph,
            mt + ph + 16.0,
            num(t)
        );
    }
    for t in ticks(y0, y1, 6) {
        let _ = write!(
            s,
            r##"<line x1="{0:.1}" y1="{1:.1}" x2="{2:.1}" y2="{1:.1}" stroke="#ddd"/><text x="{3:.1}" y="{4:.1}" text-anchor="end">{5}</text>"##,
            ml,
            sy(t),
            ml + pw,
            ml - 6.0,
            sy(t) + 4.0,
            num(t)
        );
    }
    let _ = write!(
        s,
        r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
        ml + pw / 2.0,
        h - 8.0,
        esc(x_label)
    );
    let _ = write!(
        s,
        r#"<text x="14" y="{0:.1}" text-anchor="middle" transform="rotate(-90 14 {0:.1})">{1}</text>"#,
        mt + ph / 2.0,
        esc(y_label)
    );
    for (k, se) in series.iter().enumerate() {
        let pts: Vec<String> = se
            .points
            .iter()
            .filter(|p| p.1.is_finite())
            .map(|p| format!("{:.1},{:.1}", sx(p.0), sy(p.1)))
            .collect();
        let _ = write!(
            s,
            r#"<polyline points="{}" fill="none" stroke="{}" stroke-width="2"/>"#,
            pts.join(" "),
            se.colour
        );
        for p in se
            .points
            .iter()
            .filter(|p| p.1.is_finite() && p.2.is_finite())
        {
            let _ = write!(
                s,
                r#"<line x1="{0:.1}" y1="{1:.1}" x2="{0:.1}" y2="{2:.1}" stroke="{3}"/>"#,
                sx(p.0),
                sy(p.1 - p.2),
                sy(p.1 + p.2),
                se.colour
            );
        }
        let ly = mt + 14.0 + 16.0 * k as f64;
        let _ = write!(
            s,
            r#"<line x1="{0:.1}" y1="{1:.1}" x2="{2:.1}" y2="{1:.1}" stroke="{3}" stroke-width="2"/><text x="{4:.1}" y="{5:.1}">{6}</text>"#,
            ml + pw - 150.0,
            ly,
            ml + pw - 130.0,
            se.colour,
            ml + pw - 125.0,
            ly + 4.0,
            esc(se.name)
        );
    }
    s.push_str("</svg>");
    s
}

/// An orthographic view of boxes (name, min, max in the two chosen axes)
/// and source points with their directions.
pub fn sketch(
    title: &str,
    axes: (usize, usize),
    axis_names: (&str, &str),
    boxes: &[(String, [f64; 3], [f64; 3])],
    sources: &[([f64; 3], [f64; 3])],
) -> String {
    let (a, b) = axes;
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for (_, mn, mx) in boxes {
        lo = [lo[0].min(mn[a]), lo[1].min(mn[b])];
        hi = [hi[0].max(mx[a]), hi[1].max(mx[b])];
    }
    for (p, _) in sources {
        lo = [lo[0].min(p[a]), lo[1].min(p[b])];
        hi = [hi[0].max(p[a]), hi[1].max(p[b])];
    }
    if !lo[0].is_finite() {
        return String::new();
    }
    let span = [(hi[0] - lo[0]).max(1e-9), (hi[1] - lo[1]).max(1e-9)];
    let pw = 520.0;
    // Thin devices: exaggerate the second axis so the layers show; say so.
    let aspect = span[1] / span[0];
    let (ph, stretch) = if aspect * pw < 60.0 {
        (60.0, 60.0 / (aspect * pw))
    } else {
        ((aspect * pw).min(400.0), 1.0)
    };
    let (ml, mt) = (20.0, 30.0);
    let (w, h) = (pw + 2.0 * ml + 160.0, ph + mt + 40.0);
    let sx = |x: f64| ml + (x - lo[0]) / span[0] * pw;
    let sy = |y: f64| mt + ph - (y - lo[1]) / span[1] * ph;
    let mut s = String::new();
    let _ = write!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" class="chart" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif" font-size="11"><text x="{ml}" y="16" font-size="13">{}{}</text>"#,
        esc(title),
        if stretch > 1.0 {
            format!(" ({} stretched ×{stretch:.0})", axis_names.1)
        } else {
            String::new()
        }
    );
    let colours = [
        "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
    ];
    for (k, (name, mn, mx)) in boxes.iter().enumerate() {
        let c = colours[k % colours.len()];
        let (x, y) = (sx(mn[a]), sy(mx[b]));
        let _ = write!(
            s,
            r#"<rect x="{x:.1}" y="{y:.1}" width="{:.1}" height="{:.1}" fill="{c}" fill-opacity="0.25" stroke="{c}"><title>{}</title></rect>"#,
            (sx(mx[a]) - x).max(0.5),
            (sy(mn[b]) - y).max(0.5),
            esc(name)
        );
        let ly = mt + 12.0 + 14.0 * k as f64;
        let _ = write!(
            s,
            r#"<rect x="{:.1}" y="{:.1}" width="10" height="10" fill="{c}" fill-opacity="0.5"/><text x="{:.1}" y="{:.1}">{}</text>"#,
            ml + pw + 20.0,
            ly - 9.0,
            ml + pw + 34.0,
            ly,
            esc(name)
        );
    }
    for (p, d) in sources {
        let (x, y) = (sx(p[a]), sy(p[b]));
        let len = 14.0;
        let n = (d[a] * d[a] + d[b] * d[b]).sqrt().max(1e-9);
        let _ = write!(
            s,
            r#"<circle cx="{x:.1}" cy="{y:.1}" r="3" fill="crimson"/><line x1="{x:.1}" y1="{y:.1}" x2="{:.1}" y2="{:.1}" stroke="crimson" stroke-width="1.5"/>"#,
            x + len * d[a] / n,
            y - len * d[b] / n
        );
    }
    let _ = write!(
        s,
        r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{} (mm): {} … {}</text><text x="{:.1}" y="{:.1}">{}: {} … {} mm</text></svg>"#,
        ml + pw / 2.0,
        h - 8.0,
        axis_names.0,
        num(lo[0]),
        num(hi[0]),
        ml + pw + 20.0,
        h - 8.0,
        axis_names.1,
        num(lo[1]),
        num(hi[1])
    );
    s
}
