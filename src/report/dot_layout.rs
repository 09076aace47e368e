//! A dot layout's files (results/dot_layout.rs): dots.csv (each dot's centre
//! in the world and on the face, its diameter and the coverage it was sized
//! for), dots.svg at true scale (millimetres, the face's u axis to the
//! right and v up the page, as the luminance maps draw the face) and
//! dots.dxf for CAD and print tooling (R12 ASCII, millimetres, u along x and
//! v along y: the face's outline on layer OUTLINE, a CIRCLE per dot on DOTS).

use std::fmt::Write;

use crate::Error;
use crate::results::dot_layout::{DotLayout, Grid};

pub fn grid_name(g: Grid) -> &'static str {
    match g {
        Grid::Square => "square",
        Grid::Hex => "hexagonal",
    }
}

pub fn csv(face: &str, method: &str, l: &DotLayout) -> Result<Vec<u8>, Error> {
    let mut out = format!(
        "# dot layout for {face}: {method}; {} dots, {} sites left empty (below the smallest diameter), {} clamped; coverage printed {:.5}, asked by the sites {:.5}, the table's mean {:.5}; u_mm, v_mm from the face's origin {:?} along u {:?}, v {:?}\n",
        l.dots.len(),
        l.dropped,
        l.clamped,
        l.printed_mean,
        l.sampled_mean,
        l.target_mean,
        l.origin.to_array(),
        l.u.to_array(),
        l.v.to_array(),
    )
    .into_bytes();
    let mut w = csv::Writer::from_writer(&mut out);
    let e = |x: csv::Error| Error::csv("dots CSV", x);
    w.write_record([
        "x_mm",
        "y_mm",
        "z_mm",
        "u_mm",
        "v_mm",
        "diameter_mm",
        "target_coverage",
    ])
    .map_err(e)?;
    for d in &l.dots {
        let x = l.origin + d.u_mm * l.u + d.v_mm * l.v;
        w.write_record([
            format!("{:.6}", x.x),
            format!("{:.6}", x.y),
            format!("{:.6}", x.z),
            format!("{:.6}", d.u_mm),
            format!("{:.6}", d.v_mm),
            format!("{:.6}", d.diameter_mm),
            format!("{:.6}", d.target),
        ])
        .map_err(e)?;
    }
    w.flush().map_err(|x| Error::csv("dots CSV", x))?;
    drop(w);
    Ok(out)
}

pub fn svg(face: &str, l: &DotLayout) -> Vec<u8> {
    let [wu, hv] = l.size_mm;
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{wu}mm\" height=\"{hv}mm\" viewBox=\"0 0 {wu} {hv}\">\n<title>dot layout for {}: {} dots, true scale (mm)</title>\n<rect x=\"0\" y=\"0\" width=\"{wu}\" height=\"{hv}\" fill=\"none\" stroke=\"black\" stroke-width=\"0.05\"/>\n",
        crate::report::svg::esc(face),
        l.dots.len()
    );
    for d in &l.dots {
        let _ = writeln!(
            s,
            "<circle cx=\"{:.5}\" cy=\"{:.5}\" r=\"{:.5}\"/>",
            d.u_mm,
            hv - d.v_mm,
            0.5 * d.diameter_mm
        );
    }
    s.push_str("</svg>\n");
    s.into_bytes()
}

/// The layout as an AutoCAD R12 ASCII DXF (AC1009): group-code/value line
/// pairs; a HEADER (version, millimetres: $INSUNITS 4, $MEASUREMENT 1) and
/// the ENTITIES: the face's outline as four LINEs, each dot a CIRCLE
/// (10/20/30 centre, 40 radius). Coordinates in mm from the face's origin.
pub fn dxf(face: &str, l: &DotLayout) -> Vec<u8> {
    let [wu, hv] = l.size_mm;
    let mut s = String::with_capacity(200 + 90 * l.dots.len());
    let pair = |s: &mut String, code: i32, value: &str| {
        let _ = writeln!(s, "{code:>3}\n{value}");
    };
    pair(
        &mut s,
        999,
        &format!("dot layout for {face}: {} dots, mm", l.dots.len()),
    );
    for (code, value) in [
        (0, "SECTION"),
        (2, "HEADER"),
        (9, "$ACADVER"),
        (1, "AC1009"),
        (9, "$INSUNITS"),
        (70, "4"),
        (9, "$MEASUREMENT"),
        (70, "1"),
        (0, "ENDSEC"),
        (0, "SECTION"),
        (2, "ENTITIES"),
    ] {
        pair(&mut s, code, value);
    }
    let corners = [(0.0, 0.0), (wu, 0.0), (wu, hv), (0.0, hv)];
    for k in 0..4 {
        let ((x0, y0), (x1, y1)) = (corners[k], corners[(k + 1) % 4]);
        pair(&mut s, 0, "LINE");
        pair(&mut s, 8, "OUTLINE");
        for (code, v) in [(10, x0), (20, y0), (30, 0.0), (11, x1), (21, y1), (31, 0.0)] {
            pair(&mut s, code, &format!("{v:.6}"));
        }
    }
    for d in &l.dots {
        pair(&mut s, 0, "CIRCLE");
        pair(&mut s, 8, "DOTS");
        for (code, v) in [
            (10, d.u_mm),
            (20, d.v_mm),
            (30, 0.0),
            (40, 0.5 * d.diameter_mm),
        ] {
            pair(&mut s, code, &format!("{v:.6}"));
        }
    }
    pair(&mut s, 0, "ENDSEC");
    pair(&mut s, 0, "EOF");
    s.into_bytes()
}
