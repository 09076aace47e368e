//! The `lightguide` binary: a thin layer over the library. Errors print as
//! one chain and exit with status 1; nothing is written on failure.

use clap::Parser;

fn main() {
    quiet_on_closed_pipe();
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
        // 130: stopped by SIGINT, as a shell reports it.
        let code = if matches!(e, lightguide::Error::Interrupted(_)) {
            130
        } else {
            1
        };
        std::process::exit(code);
    }
}

/// `lightguide schema | head -2`: when the reader of stdout goes away, the
/// standard library's print macros panic on the broken pipe. That is no
/// error of ours: exit quietly with the shell's status for SIGPIPE (128 + 13)
/// instead of printing a panic. Every other panic keeps the default report.
fn quiet_on_closed_pipe() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let msg = info
            .payload()
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| info.payload().downcast_ref::<&str>().copied())
            .unwrap_or("");
        if msg.starts_with("failed printing to stdout") && msg.contains("Broken pipe") {
            std::process::exit(141);
        }
        default(info);
    }));
}
