//! `faac replay`'s core: a controller stepped open loop over a recorded run's inputs
//! ([`crate::run_record`]), its commands and parameters written beside the recorded ones.
//!
//! Open loop: the controller gets, cycle by cycle, the F_ext, x, F_d and x_r the run measured
//! and scheduled, whatever it commands; its commands do not move anything. With the recorded
//! variant (the same rules, the same `faac`), each step gets the very inputs the run's step
//! got, so the commands and parameters agree bit for bit; another variant or rules file
//! shows what it would have commanded over the same measurements (not what the arm would
//! then have done: the measured force is the recorded one).
//!
//! The output, `replay.csv`: per cycle `cycle`, `t`, `phase_name`, then for each compared
//! quantity ([`COMPARED`]) its recorded and replayed values side by side (`x_c_rec`,
//! `x_c_rep`, ...), in the trace's number format (shortest round-trip). The summary
//! ([`ReplaySummary`]) holds per quantity the largest |replayed − recorded|, the first cycle
//! that differs, and whether every value is bit-identical.

use std::io::Write;

use faac_control::config::ControllerConfig;
use faac_control::controller::{Controller, StepOutput};
use faac_ur::robot::task::column_index;
use nalgebra::Vector3;

use crate::run_record::{RecordError, RecordedRows, RunRecord};

/// The quantities compared: the command x_c, the applied parameters, the tank, its gates
/// (Eqs. 45–46, as integrated), contact.
pub const COMPARED: [&str; 13] = [
    "x_c",
    "y_c",
    "z_c",
    "lambda_m3",
    "lambda_d3",
    "lambda_k3",
    "r_md",
    "lambda_s",
    "tank",
    "beta_r",
    "beta_f",
    "beta_m",
    "in_contact",
];

/// The replayed values of [`COMPARED`], in order.
fn replayed(o: &StepOutput) -> [f64; 13] {
    [
        o.x_c.x,
        o.x_c.y,
        o.x_c.z,
        o.lambda_m3,
        o.lambda_d3,
        o.lambda_k3,
        o.r_md,
        o.lambda_s,
        o.tank,
        o.beta_r,
        o.beta_f,
        o.beta_m,
        f64::from(u8::from(o.in_contact)),
    ]
}

/// Per compared quantity: the largest difference, the first cycle that differs, bit identity.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Difference {
    /// The quantity ([`COMPARED`]).
    pub name: &'static str,
    /// max |replayed − recorded| over the rows (∞ where one of them is not finite and the
    /// other is, or both are with different bits; serialized as null).
    pub max_abs_diff: f64,
    /// The first cycle whose values differ in any bit.
    pub first_difference: Option<u64>,
    /// Every row's values have the same bits.
    pub bit_identical: bool,
}

/// What a replay found.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ReplaySummary {
    /// Rows replayed.
    pub rows: u64,
    /// The variant replayed.
    pub controller: String,
    /// Per compared quantity.
    pub differences: Vec<Difference>,
}

impl ReplaySummary {
    /// Every compared value of every row is bit-identical.
    pub fn bit_identical(&self) -> bool {
        self.differences.iter().all(|d| d.bit_identical)
    }

    /// A table for the terminal, a line per quantity.
    pub fn table(&self) -> String {
        let mut s =
            format!("{:<10} {:>14} {:>14}  bit-identical\n", "quantity", "max |diff|", "first differs");
        for d in &self.differences {
            let first = d.first_difference.map_or_else(|| "-".into(), |c| format!("cycle {c}"));
            let same = if d.bit_identical { "yes" } else { "no" };
            s.push_str(&format!("{:<10} {:>14.6e} {:>14}  {same}\n", d.name, d.max_abs_diff, first));
        }
        s
    }
}

/// Why a replay failed.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// The run folder's record or trace.
    #[error(transparent)]
    Record(#[from] RecordError),
    /// Writing the output.
    #[error("cannot write the replay: {0}")]
    Write(#[from] std::io::Error),
}

/// The header of `replay.csv`.
pub fn csv_header() -> String {
    let mut h = String::from("cycle,t,phase_name");
    for name in COMPARED {
        h.push_str(&format!(",{name}_rec,{name}_rep"));
    }
    h
}

/// Replays the run `record` of folder `dir` (its trace) with controller `cfg`, writing
/// `replay.csv` to `out`; `cfg`'s sample time must be the run's (checked by the caller).
pub fn replay(
    dir: &std::path::Path,
    record: &RunRecord,
    cfg: ControllerConfig,
    out: &mut impl Write,
) -> Result<ReplaySummary, ReplayError> {
    let controller = cfg.name.clone();
    let mut ctl = Controller::new(cfg, Vector3::from(record.x0), record.r_ee());
    let mut rows = RecordedRows::open(dir, record)?;
    let recorded_at =
        COMPARED.map(|n| column_index(n).unwrap_or_else(|| unreachable!("{n} is a trace column")));
    let (cycle_at, t_at) = (column_index("cycle").unwrap_or(0), column_index("t").unwrap_or(1));
    let mut diffs = COMPARED.map(|name| Difference {
        name,
        max_abs_diff: 0.0,
        first_difference: None,
        bit_identical: true,
    });
    writeln!(out, "{}", csv_header())?;
    let mut n = 0;
    while let Some((input, row)) = rows.next_input()? {
        let out_step = ctl.step(&input);
        let rep = replayed(&out_step);
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss, reason = "checked cycle index")]
        let cycle = row.at(cycle_at) as u64;
        write!(out, "{cycle},{},{}", row.at(t_at), row.phase_name)?;
        for ((d, &at), r) in diffs.iter_mut().zip(&recorded_at).zip(rep) {
            let rec = row.at(at);
            write!(out, ",{rec},{r}")?;
            if rec.to_bits() != r.to_bits() {
                d.bit_identical = false;
                d.first_difference.get_or_insert(cycle);
                let diff = (r - rec).abs();
                d.max_abs_diff = d.max_abs_diff.max(if diff.is_nan() { f64::INFINITY } else { diff });
            }
        }
        writeln!(out)?;
        n += 1;
    }
    out.flush()?;
    Ok(ReplaySummary { rows: n, controller, differences: diffs.into() })
}
