//! What `faac run` shows while it runs: the status line and the missed-cycle warnings, and at
//! the end the per-phase table.
//!
//! [`StatusSink`] is a [`RecordSink`] of the log writer: it sees the records in the writer's
//! thread, a few milliseconds after the control loop queued them, so nothing here runs, formats
//! or blocks in the control cycle. On a terminal the status line is redrawn in place every
//! [`TERMINAL_EVERY`] (10 times a second); piped or redirected it is one line every
//! [`PIPED_EVERY`]. A missed cycle is warned about on its own line when its record comes in, at
//! most one warning line per [`WARN_EVERY`]: the cycles missed in between are added up and
//! reported with the next warning (or at the end), so a burst does not flood the terminal.
//! Terminal errors (a closed pipe) end the display, never the run.

use std::io::Write;
use std::time::{Duration, Instant};

use faac_ur::robot::task::{Record, RecordSink};

/// How often the status line is redrawn on a terminal.
pub const TERMINAL_EVERY: Duration = Duration::from_millis(100);
/// How often a status line is printed when stderr is not a terminal.
pub const PIPED_EVERY: Duration = Duration::from_secs(1);
/// At most one missed-cycle warning line per this long.
pub const WARN_EVERY: Duration = Duration::from_secs(1);

/// The status line and the missed-cycle warnings of a run (module doc).
pub struct StatusSink {
    out: Box<dyn Write + Send>,
    terminal: bool,
    show_status: bool,
    phases: Vec<String>,
    total_s: f64,
    next_draw: Option<Instant>,
    /// The missed count of the last record seen.
    missed: u64,
    /// Cycles missed since the last warning line, the run time of the first of them and its
    /// phase.
    unreported: u64,
    unreported_at: (f64, usize),
    last_warning: Option<Instant>,
    /// The last record seen, for the final line.
    last: Option<Record>,
    /// The line on a terminal is waiting for its newline.
    open_line: bool,
    closed: bool,
}

impl std::fmt::Debug for StatusSink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StatusSink").field("terminal", &self.terminal).field("missed", &self.missed).finish()
    }
}

impl StatusSink {
    /// The display of a run of `phases` lasting `total_s` seconds on `out`; `terminal` redraws
    /// one line in place, otherwise a line per [`PIPED_EVERY`]; `show_status` false keeps only
    /// the warnings (`faac run --quiet`).
    pub fn new(
        out: Box<dyn Write + Send>,
        terminal: bool,
        show_status: bool,
        phases: Vec<String>,
        total_s: f64,
    ) -> Self {
        Self {
            out,
            terminal,
            show_status,
            phases,
            total_s,
            next_draw: None,
            missed: 0,
            unreported: 0,
            unreported_at: (0.0, 0),
            last_warning: None,
            last: None,
            open_line: false,
            closed: false,
        }
    }

    /// The status of `stderr`: redrawn in place when it is a terminal.
    pub fn stderr(show_status: bool, phases: Vec<String>, total_s: f64) -> Self {
        let terminal = crate::console::stderr_is_terminal();
        Self::new(Box::new(crate::console::Stderr), terminal, show_status, phases, total_s)
    }

    fn phase(&self, i: usize) -> &str {
        self.phases.get(i).map_or("?", String::as_str)
    }

    /// One status line of record `r`.
    pub fn line(&self, r: &Record) -> String {
        format!(
            "{:<10} {:>7.1}/{:.1} s  F {:7.2} N  F_d {:6.2} N  λ_M,3 {:7.3} kg  r_MD {:6.3}  tank {:7.3} J  contact {}  missed {}",
            self.phase(r.phase),
            r.t,
            self.total_s,
            r.f,
            r.f_d,
            r.out.lambda_m3,
            r.out.r_md,
            r.out.tank,
            if r.out.in_contact { "yes" } else { "no " },
            r.missed
        )
    }

    fn write(&mut self, text: &str) {
        if self.closed {
            return;
        }
        if self.out.write_all(text.as_bytes()).and_then(|()| self.out.flush()).is_err() {
            self.closed = true;
        }
    }

    /// A line of its own: on a terminal the status line is cleared first.
    fn say(&mut self, text: &str) {
        let clear = if self.terminal && self.open_line { "\r\x1b[K" } else { "" };
        self.open_line = false;
        self.write(&format!("{clear}{text}\n"));
    }

    fn draw(&mut self, r: &Record) {
        let line = self.line(r);
        if self.terminal {
            self.write(&format!("\r{line}\x1b[K"));
            self.open_line = true;
        } else {
            self.write(&format!("{line}\n"));
        }
    }

    fn warn(&mut self) {
        if self.unreported == 0 {
            return;
        }
        let (t, phase) = self.unreported_at;
        let text = format!(
            "warning: {} missed cycle{} from {t:.3} s (phase {}); {} missed in all",
            self.unreported,
            if self.unreported == 1 { "" } else { "s" },
            self.phase(phase).to_owned(),
            self.missed
        );
        self.say(&text);
        self.unreported = 0;
    }

    /// Takes `batch` as seen at wall time `now`.
    pub fn records_at(&mut self, batch: &[Record], now: Instant) {
        for r in batch {
            if r.missed > self.missed {
                if self.unreported == 0 {
                    self.unreported_at = (r.t, r.phase);
                }
                self.unreported += r.missed - self.missed;
                self.missed = r.missed;
            }
        }
        let Some(last) = batch.last() else { return };
        self.last = Some(*last);
        if self.unreported > 0 && self.last_warning.is_none_or(|w| now.duration_since(w) >= WARN_EVERY) {
            self.warn();
            self.last_warning = Some(now);
        }
        if self.show_status && self.next_draw.is_none_or(|d| now >= d) {
            self.draw(last);
            let every = if self.terminal { TERMINAL_EVERY } else { PIPED_EVERY };
            self.next_draw = Some(now + every);
        }
    }
}

impl RecordSink for StatusSink {
    fn records(&mut self, batch: &[Record]) -> std::io::Result<()> {
        self.records_at(batch, Instant::now());
        Ok(())
    }

    /// The last state and the missed cycles not yet reported; never an error.
    fn finish(&mut self) -> std::io::Result<()> {
        if let (true, Some(last)) = (self.show_status, self.last) {
            self.draw(&last);
            if self.terminal {
                self.write("\n");
                self.open_line = false;
            }
        }
        self.warn();
        Ok(())
    }
}

/// One row of the end-of-run table (and of metrics.json `phase_table`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PhaseRow {
    /// Phase name.
    pub phase: String,
    /// F_d applied in the phase.
    pub contact: bool,
    /// Records of the phase.
    pub records: u64,
    /// Mean, population STD, minimum and maximum of the measured force along F_d over the
    /// whole phase, N (NaN for an empty phase).
    pub force_mean: f64,
    /// See `force_mean`.
    pub force_std: f64,
    /// See `force_mean`.
    pub force_min: f64,
    /// See `force_mean`.
    pub force_max: f64,
    /// Falling crossings of the force below F_contact after the phase's first contact
    /// (`faac_cli::metrics`, the study's definition).
    pub contact_losses: u32,
    /// Cycles missed during the phase.
    pub missed: u64,
    /// 99.9th percentile of the controller's compute time in the phase, µs.
    pub compute_p99_9_us: f64,
}

/// The end-of-run table as text: a header and one aligned line per phase.
pub fn phase_table(rows: &[PhaseRow]) -> String {
    let mut s = format!(
        "{:<12} {:>7} {:>9} {:>8} {:>9} {:>9} {:>7} {:>7} {:>13}\n",
        "phase", "cycles", "F mean N", "F STD N", "F min N", "F max N", "losses", "missed", "compute p99.9"
    );
    for r in rows {
        s.push_str(&format!(
            "{:<12} {:>7} {:>9.3} {:>8.3} {:>9.3} {:>9.3} {:>7} {:>7} {:>10.1} µs\n",
            r.phase,
            r.records,
            r.force_mean,
            r.force_std,
            r.force_min,
            r.force_max,
            r.contact_losses,
            r.missed,
            r.compute_p99_9_us
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::{Arc, Mutex};

    /// A writer the test reads back.
    #[derive(Clone, Default)]
    struct Shared(Arc<Mutex<Vec<u8>>>);
    impl Write for Shared {
        fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
            self.0.lock().unwrap().extend_from_slice(b);
            Ok(b.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }
    impl Shared {
        fn text(&self) -> String {
            String::from_utf8(self.0.lock().unwrap().clone()).unwrap()
        }
    }

    fn record(cycle: u64, missed: u64, phase: usize) -> Record {
        use nalgebra::{Matrix3, Vector3};
        let cfg = faac_control::variants::config("faac").unwrap();
        let mut ctl = faac_control::controller::Controller::new(cfg, Vector3::zeros(), Matrix3::identity());
        let input = faac_control::controller::StepInput {
            f_ext: Vector3::zeros(),
            x: Vector3::zeros(),
            r_ee: Matrix3::identity(),
            f_d: Vector3::zeros(),
            x_r: Vector3::zeros(),
        };
        let out = ctl.step(&input);
        Record {
            cycle,
            t: cycle as f64 * 0.002,
            timestamp: 0.0,
            phase,
            f_d: 10.0,
            f_d_vector: [0.0, 0.0, 10.0],
            f: 9.5,
            f_ext: [0.0, 0.0, 9.5],
            x: [0.0; 3],
            x_r: [0.0; 3],
            out,
            missed,
            period: 0.002,
            compute: 1e-6,
        }
    }

    /// Piped: one status line a second of wall time, whatever the batches; a burst of missed
    /// cycles gives one warning line a second with the cycles added up, and the rest at the end.
    #[test]
    fn piped_status_is_one_line_a_second_and_warnings_are_rate_limited() {
        let out = Shared::default();
        let mut s = StatusSink::new(
            Box::new(out.clone()),
            false,
            true,
            vec!["approach".into(), "polish".into()],
            10.0,
        );
        let t0 = Instant::now();
        // 3 s of wall time in batches of 5 records every 10 ms; a cycle missed every 50 ms in the
        // second second.
        let mut missed = 0;
        for b in 0..300u64 {
            let batch: Vec<Record> = (0..5)
                .map(|i| {
                    let k = b * 5 + i;
                    if (100..200).contains(&b) && i == 0 && b % 5 == 0 {
                        missed += 1;
                    }
                    record(k, missed, usize::from(b >= 150))
                })
                .collect();
            s.records_at(&batch, t0 + Duration::from_millis(10 * b));
        }
        s.finish().unwrap();
        let text = out.text();
        let status: Vec<&str> = text.lines().filter(|l| l.contains("λ_M,3")).collect();
        // Draws at 0, 1, 2 s and the final line.
        assert_eq!(status.len(), 4, "{text}");
        assert!(status[0].starts_with("approach") && status[3].starts_with("polish"), "{text}");
        let warnings: Vec<&str> = text.lines().filter(|l| l.starts_with("warning:")).collect();
        assert_eq!(warnings.len(), 2, "one warning a second at most: {text}");
        assert!(
            warnings[0].starts_with("warning: 1 missed cycle from 1.000 s (phase approach); 1 missed in all"),
            "{text}"
        );
        assert!(warnings[1].contains("; 20 missed in all"), "{text}");
        let reported: u64 =
            warnings.iter().map(|w| w.split_whitespace().nth(1).unwrap().parse::<u64>().unwrap()).sum();
        assert_eq!(reported, 20, "every missed cycle is reported once");
        assert!(!text.contains('\r'));
    }

    /// On a terminal the line is redrawn in place at 10 Hz, cleared before a warning.
    #[test]
    fn terminal_status_redraws_ten_times_a_second() {
        let out = Shared::default();
        let mut s = StatusSink::new(Box::new(out.clone()), true, true, vec!["polish".into()], 2.0);
        let t0 = Instant::now();
        for b in 0..100u64 {
            s.records_at(&[record(b, u64::from(b >= 50), 0)], t0 + Duration::from_millis(10 * b));
        }
        s.finish().unwrap();
        let text = out.text();
        assert_eq!(text.matches("\rpolish").count(), 11, "10 redraws in 1 s and the final one: {text:?}");
        assert!(text.contains("\r\x1b[Kwarning: 1 missed cycle from 0.100 s (phase polish)"), "{text:?}");
        assert!(text.ends_with('\n'));
    }

    #[test]
    fn the_table_has_a_line_per_phase() {
        let row = PhaseRow {
            phase: "polish".into(),
            contact: true,
            records: 4000,
            force_mean: 10.01,
            force_std: 0.52,
            force_min: 8.9,
            force_max: 11.2,
            contact_losses: 0,
            missed: 3,
            compute_p99_9_us: 12.5,
        };
        let t = phase_table(&[row]);
        assert_eq!(t.lines().count(), 2);
        assert!(t.lines().nth(1).unwrap().starts_with("polish          4000    10.010    0.520"), "{t}");
    }
}
