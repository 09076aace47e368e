//! Command line: raw arguments (clap) → validated device → run → report.
//! Physics lives in the library; this module prints and sets exit codes.

use std::path::{Path, PathBuf};

use clap::{Parser, Subcommand};

mod args;
mod dots;
mod optimize;
mod outdir;
mod simulate;
mod sweep;

use crate::Error;
use crate::run::Loaded;

#[derive(Parser, Debug)]
#[command(
    name = "lightguide",
    version,
    about = "Spectral Monte Carlo tracer for diffuse light guides and scattering devices"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Run a device and write summary.json, goniometric.csv and plots.
    Simulate(simulate::SimulateArgs),
    /// Combine the batch records of `simulate --batches` runs into one report,
    /// identical bit for bit to the single run with the same seed.
    Merge {
        /// Output folders of the batch-range runs.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Where the merged report goes (default: reports/<device name>/).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Validate a device file and print its run plan, without running.
    Check { device: PathBuf },
    /// Measure run time against error, throughput, scaling and the plan's
    /// skips on built-in devices; write CSV, plots and a README table.
    Bench {
        /// Output folder.
        #[arg(long, default_value = "reports/bench")]
        out: PathBuf,
        /// A few minutes instead of the full size (~15 min on 2 cores).
        #[arg(long)]
        quick: bool,
        /// Threads for the estimator study, 0 = all cores.
        #[arg(long, default_value_t = 0)]
        threads: usize,
        #[arg(long, short)]
        quiet: bool,
    },
    /// Run a device over a grid of parameter values set at JSON paths; write
    /// a table and plots of efficiency, uniformity and luminance with errors.
    Sweep(sweep::SweepArgs),
    /// Design a printed-dot pattern on one face that flattens a luminance map:
    /// iterate, then report the device as given and with the pattern.
    Optimize(optimize::OptimizeArgs),
    /// Write DIR/report.html: one self-contained HTML uniformity report of the
    /// run whose outputs are in DIR (an optimizer's folder: DIR/optimize.html).
    Report {
        dir: PathBuf,
        /// Also print it to DIR/report.pdf with headless Chromium (needs `chromium` on PATH).
        #[arg(long)]
        pdf: bool,
    },
    /// Write the printable dot layout (CSV, true-scale SVG) of a face's
    /// printed-dot coverage: dots on a square or hexagonal grid.
    Dots(dots::DotsArgs),
    /// Print the JSON Schema of the device format (generated from the parser's types).
    Schema,
    /// Print what each medium amounts to per wavelength (σ_s, σ_a, σ_t,
    /// albedo, g, mean free path; number density and size parameter for particles).
    Media {
        device: PathBuf,
        /// JSON instead of a table.
        #[arg(long)]
        json: bool,
    },
}

/// The device at `path` and its scene.
pub(crate) fn load(path: &Path) -> Result<Loaded, Error> {
    Loaded::read(path)
}

pub fn run(cli: Cli) -> Result<(), Error> {
    match cli.command {
        Command::Check { device } => {
            let Loaded { device: d, scene } = load(&device)?;
            let plan = crate::plan::Plan::new(&d, &scene, &crate::run::RunOptions::default())?;
            println!(
                "{}: valid device {:?}: {} bodies, {} sources, {} far-field observers",
                device.display(),
                d.name,
                d.bodies.len(),
                d.sources.len(),
                d.far_fields.len()
            );
            print!("{plan}");
            let checks = crate::warnings::check_sources(&scene);
            for c in &checks {
                println!(
                    "source {:?}: in {}; {:.1} % of {} pilot rays meet a body",
                    c.name,
                    c.regions.join(", "),
                    100.0 * c.hit_fraction,
                    crate::warnings::PILOT_RAYS
                );
            }
            for w in crate::warnings::load_warnings(&scene, &checks) {
                println!("warning: {w}");
            }
            Ok(())
        }
        Command::Bench {
            out,
            quick,
            threads,
            quiet,
        } => {
            let size = if quick {
                crate::bench::Size::Quick
            } else {
                crate::bench::Size::Full
            };
            let rep = crate::bench::run(&crate::bench::BenchOptions {
                size,
                threads,
                progress: !quiet,
            })?;
            crate::report::files::write_files_atomically(&out, &rep.files)?;
            println!(
                "bench ({}) done in {:.0} s; wrote {} files into {}",
                size.name(),
                rep.summary["wall_s"].as_f64().unwrap_or(0.0),
                rep.files.len(),
                out.display()
            );
            Ok(())
        }
        Command::Sweep(args) => sweep::run(args),
        Command::Optimize(args) => optimize::run(args),
        Command::Dots(args) => dots::run(args),
        Command::Report { dir, pdf } => {
            // An optimizer's folder: its design page (the three runs inside
            // have their own reports).
            if dir.join("optimize.json").is_file() && !dir.join("summary.json").exists() {
                if pdf {
                    return Err(Error::option(
                        "--pdf",
                        "prints a run's report.html; give one of the optimizer's before/, start/, after/",
                    ));
                }
                crate::report::design::write_design_report(&dir)?;
                println!("wrote {}", dir.join("optimize.html").display());
                return Ok(());
            }
            crate::report::html::write_report(&dir)?;
            println!("wrote {}", dir.join("report.html").display());
            if pdf {
                crate::report::pdf::print_pdf(&dir)?;
                println!("wrote {}", dir.join("report.pdf").display());
            }
            Ok(())
        }
        Command::Schema => {
            println!("{}", crate::device::schema_json());
            Ok(())
        }
        Command::Media { device, json } => {
            let r = crate::results::media::media_of_file(&device)?;
            if json {
                let text =
                    serde_json::to_string_pretty(&r).map_err(|e| Error::json("media --json", e))?;
                println!("{text}");
            } else {
                print!("{}", crate::report::media::media_text(&r));
            }
            Ok(())
        }
        Command::Simulate(args) => simulate::run(args),
        Command::Merge { dirs, out } => simulate::merge(&dirs, out),
    }
}

/// "90s", "2m", "1.5h" or plain seconds.
pub(crate) fn parse_duration(s: &str) -> Result<f64, String> {
    let s = s.trim();
    let (num, k) = match s.chars().last() {
        Some('s') => (&s[..s.len() - 1], 1.0),
        Some('m') => (&s[..s.len() - 1], 60.0),
        Some('h') => (&s[..s.len() - 1], 3600.0),
        _ => (s, 1.0),
    };
    match num.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v * k),
        _ => Err(format!("not a duration: {s:?} (e.g. 90s, 2m, 1h)")),
    }
}

/// "1%" or "0.01".
pub(crate) fn parse_fraction(s: &str) -> Result<f64, String> {
    let s = s.trim();
    let v = match s.strip_suffix('%') {
        Some(p) => p.trim().parse::<f64>().map(|v| v / 100.0),
        None => s.parse::<f64>(),
    };
    match v {
        Ok(v) if v.is_finite() && v > 0.0 && v < 1.0 => Ok(v),
        _ => Err(format!("not a relative error: {s:?} (e.g. 1% or 0.01)")),
    }
}
