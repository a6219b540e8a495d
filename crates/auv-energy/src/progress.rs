//! Progress of long commands on stderr: a bar on a terminal, else a line at each tenth of the
//! work once it has lasted a second (so quick runs print nothing). `AUV_ENERGY_PROGRESS`
//! chooses: `auto` (that, the default), `lines` (lines from the start, terminal or not), `off`.

use auv_app::progress::Tenths;
use std::io::IsTerminal;
use std::time::{Duration, Instant};

/// Lines only once the work has lasted this long (in `auto`).
const QUIET_FOR: Duration = Duration::from_secs(1);

/// Reports one command's progress.
pub struct Reporter {
    what: &'static str,
    bar: Option<indicatif::ProgressBar>,
    lines: Option<Duration>,
    tenths: Tenths,
    start: Instant,
}

impl Reporter {
    /// Progress of `what` (`sweep`, `robust plan`), in `unit`s (`plans`).
    pub fn new(what: &'static str, unit: &'static str) -> Self {
        let mode = std::env::var("AUV_ENERGY_PROGRESS").unwrap_or_default();
        let terminal = std::io::stderr().is_terminal();
        let (bar, lines) = match mode.as_str() {
            "off" => (false, None),
            "lines" => (false, Some(Duration::ZERO)),
            _ if terminal => (true, None),
            _ => (false, Some(QUIET_FOR)),
        };
        let bar = bar.then(|| {
            let b = indicatif::ProgressBar::new(0);
            b.set_style(
                indicatif::ProgressStyle::with_template(&format!(
                    "{what}: {{bar:40}} {{pos}}/{{len}} {unit}, {{elapsed}} (about {{eta}} left)"
                ))
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            b
        });
        Self {
            what,
            bar,
            lines,
            tenths: Tenths::new(),
            start: Instant::now(),
        }
    }

    /// One more unit done: `done` of `total` (from any thread).
    pub fn report(&self, done: usize, total: usize) {
        if let Some(b) = &self.bar {
            b.set_length(total as u64);
            b.inc(1);
        }
        if let Some(after) = self.lines {
            let elapsed = self.start.elapsed();
            if elapsed >= after {
                if let Some(pct) = self.tenths.crossed(done, total) {
                    eprintln!(
                        "{}: {pct} % ({done} of {total}), {:.1} s",
                        self.what,
                        elapsed.as_secs_f64()
                    );
                }
            }
        }
    }
}

impl Drop for Reporter {
    fn drop(&mut self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}
