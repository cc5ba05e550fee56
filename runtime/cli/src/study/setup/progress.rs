//! Progress of a long experiment: a labelled bar with ETA on a terminal (stderr), else one line
//! on stderr every few seconds, so that a batch job's log shows how far it is.

use std::io::IsTerminal as _;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// How often a non-terminal progress line is written.
const LINE_EVERY: Duration = Duration::from_secs(3);

/// Progress over a known number of runs; shared by the threads doing them.
pub struct Progress {
    label: String,
    len: u64,
    done: AtomicU64,
    start: Instant,
    mode: Mode,
}

enum Mode {
    /// Nothing is shown.
    Hidden,
    /// An indicatif bar on stderr.
    Bar(indicatif::ProgressBar),
    /// A line on stderr at most every [`LINE_EVERY`]; the time of the last one.
    Lines(Mutex<Instant>),
}

impl Progress {
    /// Progress over `len` runs labelled `label`; shown only when `show` (on a terminal as a
    /// bar, else as lines).
    pub fn new(label: &str, len: u64, show: bool) -> Self {
        let mode = if !show {
            Mode::Hidden
        } else if std::io::stderr().is_terminal() {
            let bar = indicatif::ProgressBar::new(len);
            let style = indicatif::ProgressStyle::with_template(
                "{msg:>18} [{bar:40}] {pos}/{len} runs, {elapsed} elapsed, ETA {eta}",
            )
            .map(|s| s.progress_chars("=> "));
            if let Ok(style) = style {
                bar.set_style(style);
            }
            bar.set_message(label.to_string());
            Mode::Bar(bar)
        } else {
            Mode::Lines(Mutex::new(Instant::now()))
        };
        Progress { label: label.to_string(), len, done: AtomicU64::new(0), start: Instant::now(), mode }
    }

    /// One run finished.
    pub fn inc(&self) {
        let done = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        match &self.mode {
            Mode::Hidden => {}
            Mode::Bar(bar) => bar.inc(1),
            Mode::Lines(last) => {
                let Ok(mut last) = last.lock() else { return };
                if last.elapsed() >= LINE_EVERY {
                    *last = Instant::now();
                    // Progress only: a closed stderr does not stop the study.
                    let _ = crate::stderrln!("{}", self.line(done));
                }
            }
        }
    }

    /// The progress line after `done` runs: label, count, percentage, elapsed time and ETA.
    pub fn line(&self, done: u64) -> String {
        let elapsed = self.start.elapsed().as_secs_f64();
        #[allow(clippy::cast_precision_loss, reason = "run counts")]
        let (d, n) = (done as f64, self.len.max(1) as f64);
        let eta = if done > 0 { elapsed * (n - d) / d } else { f64::NAN };
        format!(
            "{}: {done}/{} runs ({:.0} %), {elapsed:.1} s elapsed, ETA {}",
            self.label,
            self.len,
            100.0 * d / n,
            if eta.is_finite() { format!("{eta:.1} s") } else { "unknown".into() }
        )
    }

    /// All runs finished: clears the bar, or writes a last line.
    pub fn finish(&self) {
        match &self.mode {
            Mode::Hidden => {}
            Mode::Bar(bar) => bar.finish_and_clear(),
            Mode::Lines(_) => {
                let _ = crate::stderrln!("{}", self.line(self.done.load(Ordering::Relaxed)));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_line_counts_and_estimates() {
        let p = Progress::new("ablation sweep", 200, false);
        assert!(p.line(0).starts_with("ablation sweep: 0/200 runs (0 %)"), "{}", p.line(0));
        assert!(p.line(0).ends_with("ETA unknown"));
        for _ in 0..50 {
            p.inc();
        }
        let l = p.line(p.done.load(Ordering::Relaxed));
        assert!(l.starts_with("ablation sweep: 50/200 runs (25 %)"), "{l}");
        assert!(l.contains("ETA ") && l.ends_with(" s"), "{l}");
    }
}
