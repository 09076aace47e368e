//! Write the BTDF and BRDF tables of a model diffuser film: the files bundled
//! as devices/measured/diffuser-btdf.csv and diffuser-brdf.csv, which
//! devices/measured-led-guide.json lays over its guide as a `measured` film.
//!
//!     cargo run --release --example film_tables -- devices/measured
//!
//! A measured film's tables would come from a scatterometer; these are drawn
//! from a model with what such tables hold — a forward lobe in transmission,
//! a broad one in reflection — and what the tool demands of them:
//! reciprocity (each f is symmetric in θ_in and θ_out: it depends on the
//! angle γ between the scattered ray and the straight-through or specular
//! one, cos γ = cos θi cos θo + sin θi sin θo cos Δφ) and R + T ≤ 1.
//! BTDF 0.30 e^(2.5 (cos γ − 1)), BRDF 0.035 (1 + 0.5 cos γ), per sr, on
//! θ_in 0…80°, θ_out 0…90° in 10° steps, Δφ 0…180° in 15° steps.

use std::fmt::Write;

fn table(f: impl Fn(f64) -> f64) -> String {
    let mut s = String::from("theta_in_deg,theta_out_deg,dphi_deg,brdf_per_sr\n");
    for a in (0..=80).step_by(10) {
        for b in (0..=90).step_by(10) {
            for p in (0..=180).step_by(15) {
                let (ar, br, pr) = (
                    (a as f64).to_radians(),
                    (b as f64).to_radians(),
                    (p as f64).to_radians(),
                );
                let cos_g = ar.cos() * br.cos() + ar.sin() * br.sin() * pr.cos();
                let _ = writeln!(s, "{a},{b},{p},{:.6}", f(cos_g));
            }
        }
    }
    s
}

fn main() {
    let Some(dir) = std::env::args().nth(1) else {
        eprintln!("usage: film_tables OUT_DIR");
        std::process::exit(2);
    };
    let dir = std::path::Path::new(&dir);
    let files = [
        (
            "diffuser-btdf.csv",
            table(|c| 0.30 * (2.5 * (c - 1.0)).exp()),
        ),
        ("diffuser-brdf.csv", table(|c| 0.035 * (1.0 + 0.5 * c))),
    ];
    for (name, text) in files {
        let path = dir.join(name);
        if let Err(e) = std::fs::write(&path, text) {
            eprintln!("{}: {e}", path.display());
            std::process::exit(1);
        }
        println!("wrote {}", path.display());
    }
}
