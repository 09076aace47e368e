//! Progress of a run on stderr: rewritten in place on a terminal; in a log
//! (stderr not a terminal) at most one line per second or per 5 % of the
//! batches. Rates count the rays actually traced in this process.

use std::io::{IsTerminal, Write};
use std::sync::Mutex;
use std::time::Instant;

pub struct Progress {
    enabled: bool,
    terminal: bool,
    /// Batches this process will trace, when known (`None`: open-ended run).
    total: Option<u64>,
    start: Instant,
    state: Mutex<State>,
}

#[derive(Default)]
struct State {
    batches: u64,
    rays: u64,
    printed_at_s: f64,
    printed_batches: u64,
    printed_any: bool,
}

impl Progress {
    pub fn new(enabled: bool, total: Option<u64>) -> Progress {
        Progress {
            enabled,
            terminal: std::io::stderr().is_terminal(),
            total,
            start: Instant::now(),
            state: Mutex::new(State::default()),
        }
    }

    /// One batch of `rays` rays finished.
    pub fn batch_done(&self, rays: u64) {
        if !self.enabled {
            return;
        }
        let Ok(mut s) = self.state.lock() else {
            return;
        };
        s.batches += 1;
        s.rays += rays;
        let el = self.start.elapsed().as_secs_f64();
        let last = self.total.is_some_and(|t| s.batches >= t);
        let due = if self.terminal {
            el - s.printed_at_s >= 0.1 || last
        } else {
            let step = self.total.map_or(u64::MAX, |t| (t / 20).max(1));
            el - s.printed_at_s >= 1.0 || s.batches - s.printed_batches >= step || last
        };
        if !due {
            return;
        }
        let count = match self.total {
            Some(t) => format!("batch {}/{t}", s.batches),
            None => format!("batch {}", s.batches),
        };
        let line = format!(
            "  {count}  {el:.1} s  {:.2e} rays/s",
            s.rays as f64 / el.max(1e-9)
        );
        let mut err = std::io::stderr().lock();
        let _ = if self.terminal {
            write!(err, "\r{line}   ")
        } else {
            writeln!(err, "{line}")
        };
        s.printed_at_s = el;
        s.printed_batches = s.batches;
        s.printed_any = true;
    }

    /// Ends the in-place line on a terminal.
    pub fn finish(&self) {
        if self.enabled && self.terminal {
            if let Ok(s) = self.state.lock() {
                if s.printed_any {
                    eprintln!();
                }
            }
        }
    }
}
