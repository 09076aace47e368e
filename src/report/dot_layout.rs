//! A dot layout's files (optics/dot_layout.rs): dots.csv (each dot's centre
//! in the world and on the face, its diameter and the coverage it was sized
//! for) and dots.svg at true scale (millimetres, the face's u axis to the
//! right and v up the page, as the luminance maps draw the face).

use std::fmt::Write;

use crate::Error;
use crate::optics::CoveragePattern;
use crate::optics::dot_layout::{DotLayout, Grid};

pub fn grid_name(g: Grid) -> &'static str {
    match g {
        Grid::Square => "square",
        Grid::Hex => "hexagonal",
    }
}

pub fn csv(face: &str, p: &CoveragePattern, method: &str, l: &DotLayout) -> Result<Vec<u8>, Error> {
    let mut out = format!(
        "# dot layout for {face}: {method}; {} dots, {} sites left empty (below the smallest diameter), {} clamped; coverage printed {:.5}, asked by the sites {:.5}, the table's mean {:.5}; u_mm, v_mm from the face's origin {:?} along u {:?}, v {:?}\n",
        l.dots.len(),
        l.dropped,
        l.clamped,
        l.printed_mean,
        l.sampled_mean,
        l.target_mean,
        p.origin.to_array(),
        p.u.normalize().to_array(),
        p.v.normalize().to_array(),
    )
    .into_bytes();
    let mut w = csv::Writer::from_writer(&mut out);
    let e = |x: csv::Error| Error::Output(format!("dots CSV: {x}"));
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
    let (eu, ev) = (p.u.normalize(), p.v.normalize());
    for d in &l.dots {
        let x = p.origin + d.u_mm * eu + d.v_mm * ev;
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
    w.flush()
        .map_err(|x| Error::Output(format!("dots CSV: {x}")))?;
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
