//! Command line: raw arguments (clap) → validated device → run → report.
//! Physics lives in the library; this module prints and sets exit codes.

use std::path::{Path, PathBuf};

use clap::{Parser, Subcommand};

use crate::Error;
use crate::device::Device;
use crate::run::{RunOptions, simulate};
use crate::scene::Scene;
use crate::tally::Unit;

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
    Simulate {
        device: PathBuf,
        /// Output folder (default: reports/<device name>/).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Number of rays (overrides simulation.rays).
        #[arg(long)]
        rays: Option<u64>,
        /// Random seed (overrides simulation.seed).
        #[arg(long)]
        seed: Option<u64>,
        /// Worker threads, 0 = all cores (overrides simulation.threads).
        #[arg(long)]
        threads: Option<usize>,
        /// No progress output.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Validate a device file and print its run plan, without running.
    Check { device: PathBuf },
    /// Print what each medium amounts to per wavelength (σ_s, σ_a, σ_t,
    /// albedo, g, mean free path; number density and size parameter for particles).
    Media {
        device: PathBuf,
        /// JSON instead of a table.
        #[arg(long)]
        json: bool,
    },
}

fn load(path: &Path) -> Result<(Device, Scene), Error> {
    let device = Device::load(path)?;
    let scene = Scene::build(&device, &path.display().to_string())?;
    Ok((device, scene))
}

pub fn run(cli: Cli) -> Result<(), Error> {
    match cli.command {
        Command::Check { device } => {
            let (d, scene) = load(&device)?;
            let plan = crate::plan::Plan::new(&d, &scene);
            println!(
                "{}: valid device {:?}: {} bodies, {} sources, {} far-field observers",
                device.display(),
                d.name,
                d.bodies.len(),
                d.sources.len(),
                d.far_fields.len()
            );
            print!("{plan}");
            Ok(())
        }
        Command::Media { device, json } => {
            let d = Device::load(&device)?;
            let r = crate::report::media::media_report(&d);
            if json {
                let text =
                    serde_json::to_string_pretty(&r).map_err(|e| Error::Output(e.to_string()))?;
                println!("{text}");
            } else {
                print!("{}", crate::report::media::media_text(&r));
            }
            Ok(())
        }
        Command::Simulate {
            device,
            out,
            rays,
            seed,
            threads,
            quiet,
        } => {
            let (d, scene) = load(&device)?;
            let out = out.unwrap_or_else(|| PathBuf::from("reports").join(&d.name));
            let opts = RunOptions {
                rays,
                seed,
                threads,
                progress: !quiet,
            };
            let plan = crate::plan::Plan::new(&d, &scene);
            if !quiet {
                print!("{plan}");
            }
            let r = simulate(&d, &scene, &opts)?;
            let files = crate::report::write_all(&out, &d, &scene, &r)?;
            let l = &r.layout;
            let em = r.stats.get(l.emitted(Unit::W));
            let em_lm = r.stats.get(l.emitted(Unit::Lm));
            println!(
                "{} rays in {} batches, {} threads: {:.2} s, {:.3e} rays/s, {:.3e} segments/s",
                r.rays,
                r.batches,
                r.threads,
                r.wall_s,
                r.rays as f64 / r.wall_s.max(1e-12),
                r.counters.segments as f64 / r.wall_s.max(1e-12)
            );
            println!(
                "emitted {:.6} W ({:.4} ± {:.4} lm)",
                em.mean, em_lm.mean, em_lm.std_err
            );
            if let Some(f) = r.emitting_face {
                let e = r.stats.get(l.efficiency(Unit::W));
                println!(
                    "efficiency ({}): {:.5} ± {:.5}",
                    scene.faces[f].name, e.mean, e.std_err
                );
            }
            println!(
                "flux balance residual: {:.2e} (relative)",
                l.balance_residual(r.stats.means(), Unit::W) / em.mean
            );
            println!("wrote {} into {}", files.join(", "), out.display());
            Ok(())
        }
    }
}
