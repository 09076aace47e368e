//! The `lightguide` binary: a thin layer over the library. Errors print as
//! one chain and exit with status 1; nothing is written on failure.

use clap::Parser;

fn main() {
    let cli = lightguide::cli::Cli::parse();
    if let Err(e) = lightguide::cli::run(cli) {
        let mut msg = format!("error: {e}");
        let mut src = std::error::Error::source(&e);
        while let Some(s) = src {
            let t = s.to_string();
            if !msg.contains(&t) {
                msg.push_str(&format!(": {t}"));
            }
            src = s.source();
        }
        eprintln!("{msg}");
        std::process::exit(1);
    }
}
