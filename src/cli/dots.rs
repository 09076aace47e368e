//! `lightguide dots DEVICE --face BODY.FACE --pitch-mm P`: the printable dot
//! layout of a face's printed-dot coverage (results/dot_layout.rs), written as
//! dots.csv, a true-scale dots.svg and dots.dxf (millimetres).

use std::path::PathBuf;

use clap::{Args, ValueEnum};

use crate::Error;
use crate::results::dot_layout::{Grid, LayoutSpec, coverage_of, diffused, layout};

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
    /// Distance between neighbouring dots (mm): dots on a grid, their
    /// diameters following the coverage.
    #[arg(
        long,
        required_unless_present = "diameter_um",
        conflicts_with = "diameter_um"
    )]
    pub pitch_mm: Option<f64>,
    /// Or: one diameter for every dot (µm), their spacing following the
    /// coverage (error diffusion over a lattice of that pitch; at most π/4
    /// of the face printed).
    #[arg(long, conflicts_with_all = ["grid", "min_um", "max_um"])]
    pub diameter_um: Option<f64>,
    #[arg(long, value_enum)]
    pub grid: Option<GridArg>,
    /// Smallest printable diameter (µm, default 50): sites needing less stay empty.
    #[arg(long)]
    pub min_um: Option<f64>,
    /// Largest diameter (µm; default: the pitch, dots touching).
    #[arg(long)]
    pub max_um: Option<f64>,
    /// Output folder (default: reports/<device name>-dots/).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// The lattice's or grid's pitch (mm): what bounds the number of dots.
fn pitch_mm(a: &DotsArgs) -> Result<f64, Error> {
    match (a.pitch_mm, a.diameter_um) {
        (Some(p), _) => {
            if !(p.is_finite() && p > 0.0 && p <= 100.0) {
                return Err(Error::option(
                    "--pitch-mm",
                    format!("must lie in (0, 100], got {p}"),
                ));
            }
            Ok(p)
        }
        (None, Some(d)) => {
            if !(d.is_finite() && (1.0..=100_000.0).contains(&d)) {
                return Err(Error::option(
                    "--diameter-um",
                    format!("must lie in 1..100000, got {d}"),
                ));
            }
            Ok(d * 1e-3)
        }
        (None, None) => Err(Error::option(
            "--pitch-mm",
            "give --pitch-mm or --diameter-um",
        )),
    }
}

pub fn run(a: DotsArgs) -> Result<(), Error> {
    let super::Loaded { device, scene } = super::load(&a.device)?;
    let pitch_mm = pitch_mm(&a)?;
    let min_um = a.min_um.unwrap_or(50.0);
    let max_um = a.max_um.unwrap_or(1000.0 * pitch_mm);
    if !(min_um.is_finite() && min_um >= 0.0 && max_um.is_finite() && max_um > min_um) {
        return Err(Error::option(
            format!("--min-um {min_um} and --max-um {max_um}"),
            "need 0 ≤ min < max",
        ));
    }
    let p = coverage_of(&scene, &a.face)?;
    let sites = (p.u.length() / pitch_mm) * (p.v.length() / pitch_mm);
    if sites > 2e7 {
        return Err(Error::option(
            format!("--pitch-mm {pitch_mm}"),
            format!("gives about {sites:.0} sites on {}: at most 2e7", a.face),
        ));
    }
    let (l, method) = match a.diameter_um {
        Some(d) => (
            diffused(p, d * 1e-3),
            format!(
                "dots of one diameter {} mm, spaced by error diffusion over a {} mm lattice",
                d * 1e-3,
                d * 1e-3
            ),
        ),
        None => {
            let spec = LayoutSpec {
                grid: match a.grid.unwrap_or(GridArg::Square) {
                    GridArg::Square => Grid::Square,
                    GridArg::Hex => Grid::Hex,
                },
                pitch_mm,
                min_diameter_mm: min_um * 1e-3,
                max_diameter_mm: max_um * 1e-3,
            };
            let method = format!(
                "{} grid, pitch {} mm, diameters {}..{} mm",
                crate::report::dot_layout::grid_name(spec.grid),
                pitch_mm,
                spec.min_diameter_mm,
                spec.max_diameter_mm
            );
            (layout(p, &spec), method)
        }
    };
    let files = vec![
        (
            "dots.csv".to_string(),
            crate::report::dot_layout::csv(&a.face, &method, &l)?,
        ),
        (
            "dots.svg".to_string(),
            crate::report::dot_layout::svg(&a.face, &l),
        ),
        (
            "dots.dxf".to_string(),
            crate::report::dot_layout::dxf(&a.face, &l),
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
        "{} dots on {} ({method}; {} sites left empty below the smallest diameter, {} clamped); coverage printed {:.4}, asked by the sites {:.4}, the table's mean {:.4}; worst table cell {:.4} off what its sites ask; wrote dots.csv, dots.svg, dots.dxf into {}",
        l.dots.len(),
        a.face,
        l.dropped,
        l.clamped,
        l.printed_mean,
        l.sampled_mean,
        l.target_mean,
        worst,
        out.display()
    );
    Ok(())
}
