//! `lightguide dots DEVICE --face BODY.FACE --pitch-mm P`: the printable dot
//! layout of a face's printed-dot coverage (optics/dot_layout.rs), written as
//! dots.csv and a true-scale dots.svg.

use std::path::PathBuf;

use clap::{Args, ValueEnum};

use crate::Error;
use crate::optics::Finish;
use crate::optics::dot_layout::{Grid, LayoutSpec, layout};

#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum GridArg {
    Square,
    Hex,
}

#[derive(Args, Debug)]
pub struct DotsArgs {
    pub device: PathBuf,
    /// The printed face, "<body>.<face>" (its finish must be `dots`).
    #[arg(long)]
    pub face: String,
    /// Distance between neighbouring dots (mm).
    #[arg(long)]
    pub pitch_mm: f64,
    #[arg(long, value_enum, default_value = "square")]
    pub grid: GridArg,
    /// Smallest printable diameter (µm): sites needing less stay empty.
    #[arg(long, default_value_t = 50.0)]
    pub min_um: f64,
    /// Largest diameter (µm; default: the pitch, dots touching).
    #[arg(long)]
    pub max_um: Option<f64>,
    /// Output folder (default: reports/<device name>-dots/).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

pub fn run(a: DotsArgs) -> Result<(), Error> {
    let (device, scene) = super::load(&a.device)?;
    let bad = |m: String| Error::Output(m);
    if !(a.pitch_mm.is_finite() && a.pitch_mm > 0.0 && a.pitch_mm <= 100.0) {
        return Err(bad(format!(
            "--pitch-mm must lie in (0, 100], got {}",
            a.pitch_mm
        )));
    }
    let max_um = a.max_um.unwrap_or(1000.0 * a.pitch_mm);
    if !(a.min_um.is_finite() && a.min_um >= 0.0 && max_um.is_finite() && max_um > a.min_um) {
        return Err(bad(format!(
            "--min-um {} and --max-um {max_um}: need 0 ≤ min < max",
            a.min_um
        )));
    }
    let dotted: Vec<&str> = scene
        .faces
        .iter()
        .filter(|f| matches!(f.finish, Finish::Dots { .. }))
        .map(|f| f.name.as_str())
        .collect();
    let face = scene
        .faces
        .iter()
        .find(|f| f.name == a.face)
        .ok_or_else(|| {
            bad(format!(
                "--face {:?}: no such face; faces with printed dots: {}",
                a.face,
                if dotted.is_empty() {
                    "(none)".into()
                } else {
                    dotted.join(", ")
                }
            ))
        })?;
    let Finish::Dots { pattern, .. } = face.finish else {
        return Err(bad(format!(
            "--face {:?} is {}, not printed dots; faces with printed dots: {}",
            a.face,
            face.finish.describe(),
            if dotted.is_empty() {
                "(none)".into()
            } else {
                dotted.join(", ")
            }
        )));
    };
    let p = match &scene.patterns[pattern as usize] {
        crate::optics::Printing::Coverage(c) => c,
        crate::optics::Printing::Dots(d) => {
            return Err(bad(format!(
                "--face {:?} is printed with the {} dots of {} already: a layout is made from a coverage table",
                a.face,
                d.dots.len(),
                d.file
            )));
        }
    };
    let spec = LayoutSpec {
        grid: match a.grid {
            GridArg::Square => Grid::Square,
            GridArg::Hex => Grid::Hex,
        },
        pitch_mm: a.pitch_mm,
        min_diameter_mm: a.min_um * 1e-3,
        max_diameter_mm: max_um * 1e-3,
    };
    let sites = (p.u.length() / a.pitch_mm) * (p.v.length() / a.pitch_mm);
    if sites > 2e7 {
        return Err(bad(format!(
            "--pitch-mm {} gives about {sites:.0} dots on {}: at most 2e7",
            a.pitch_mm, a.face
        )));
    }
    let l = layout(p, &spec);
    let files = vec![
        (
            "dots.csv".to_string(),
            crate::report::dot_layout::csv(&a.face, p, &spec, &l)?,
        ),
        (
            "dots.svg".to_string(),
            crate::report::dot_layout::svg(&a.face, &l),
        ),
    ];
    let out = a
        .out
        .unwrap_or_else(|| PathBuf::from(format!("reports/{}-dots", device.name)));
    crate::report::files::write_files_atomically(&out, &files)?;
    let worst = l
        .printed_cells
        .iter()
        .zip(&l.sampled_cells)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    println!(
        "{} dots on {} ({} sites left empty below {} µm, {} clamped to {} µm); coverage printed {:.4}, asked by the grid's sites {:.4}, the table's mean {:.4}; worst table cell {:.4} off what its sites ask; wrote dots.csv, dots.svg into {}",
        l.dots.len(),
        a.face,
        l.dropped,
        a.min_um,
        l.clamped,
        max_um,
        l.printed_mean,
        l.sampled_mean,
        l.target_mean,
        worst,
        out.display()
    );
    Ok(())
}
