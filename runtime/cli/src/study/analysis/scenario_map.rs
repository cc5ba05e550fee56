//! The scenario map: which controller ranks first on the polishing pass over a grid of feed
//! speed × crown height, with the wheel-arch lip on and off.
//!
//! Ranking: a run that diverged ranks last; then fewer contact losses ("jumping", Table 9);
//! then the lower force STD. Every cell runs the claim controllers on the same scenario.

use rayon::prelude::*;
use serde::Serialize;

use crate::study::experiments::polishing::{polishing, PolishRow};
use crate::study::setup::bench::{Bench, CLAIM_CONTROLLERS};
use crate::study::setup::options::{Options, SensitivityRun};
use crate::study::setup::progress::Progress;
use crate::study::setup::shard::Shard;

/// The map's cells as jobs, (feed, crown, lip), in job order.
pub fn map_jobs(axes: &Axes) -> Vec<(f64, f64, bool)> {
    let mut jobs = Vec::new();
    for lip in [true, false] {
        for &crown in &axes.crowns {
            for &feed in &axes.feeds {
                jobs.push((feed, crown, lip));
            }
        }
    }
    jobs
}

/// One cell of the map.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Cell {
    /// Feed speed (m/s).
    pub feed: f64,
    /// Crown height (m).
    pub crown: f64,
    /// Whether the wheel-arch lip is on the path.
    pub lip: bool,
    /// The controller that ranks first, if any ran.
    pub first: Option<String>,
    /// Each controller's polishing row, in [`CLAIM_CONTROLLERS`] order.
    pub rows: Vec<PolishRow>,
}

/// Sizes of the map.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Axes {
    /// Feed speeds (m/s).
    pub feeds: Vec<f64>,
    /// Crown heights (m).
    pub crowns: Vec<f64>,
}

impl Axes {
    /// The full map: 5 feeds in 10–50 mm/s × 4 crowns in 0–15 mm (issue #11's grid).
    pub fn full() -> Self {
        Axes { feeds: vec![0.01, 0.02, 0.03, 0.04, 0.05], crowns: vec![0.0, 0.005, 0.01, 0.015] }
    }

    /// The main job's map: 3 feeds × 2 crowns.
    pub fn small() -> Self {
        Axes { feeds: vec![0.01, 0.03, 0.05], crowns: vec![0.0, 0.015] }
    }

    /// The map a run of sensitivity level `run` includes, if any.
    pub fn of(run: SensitivityRun) -> Option<Axes> {
        match run {
            SensitivityRun::Off => None,
            SensitivityRun::Default => Some(Axes::small()),
            SensitivityRun::Full => Some(Axes::full()),
        }
    }
}

/// One controller's polishing rows of a cell, over the seeds: whether any diverged, the mean
/// number of contact losses and the mean force STD (a seed that never touched counts as an
/// infinite STD).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ControllerMean {
    /// Variant.
    pub controller: String,
    /// A run at some seed diverged.
    pub diverged: bool,
    /// Mean contact losses over the seeds.
    pub losses: f64,
    /// Mean force STD over the seeds (N).
    pub std: f64,
}

/// The rows of each controller, averaged over the seeds, in the rows' controller order.
pub fn per_controller(rows: &[PolishRow]) -> Vec<ControllerMean> {
    let mut names: Vec<&str> = Vec::new();
    for r in rows {
        if !names.contains(&r.controller.as_str()) {
            names.push(&r.controller);
        }
    }
    names
        .into_iter()
        .map(|n| {
            let mine: Vec<&PolishRow> = rows.iter().filter(|r| r.controller == n).collect();
            #[allow(clippy::cast_precision_loss, reason = "a few seeds")]
            let count = mine.len().max(1) as f64;
            let std = |r: &&PolishRow| if r.m.force_std.is_finite() { r.m.force_std } else { f64::INFINITY };
            ControllerMean {
                controller: n.to_string(),
                diverged: mine.iter().any(|r| r.m.diverged),
                losses: mine.iter().map(|r| f64::from(r.m.contact_losses)).sum::<f64>() / count,
                std: mine.iter().map(std).sum::<f64>() / count,
            }
        })
        .collect()
}

/// The controllers of `rows`, averaged over the seeds ([`per_controller`]), from the
/// first-ranked to the last: a controller that diverged at any seed ranks last, then fewer mean
/// contact losses, then the lower mean force STD (ties keep their order).
pub fn ranked(rows: &[PolishRow]) -> Vec<ControllerMean> {
    let mut v = per_controller(rows);
    v.sort_by(|a, b| {
        a.diverged.cmp(&b.diverged).then(a.losses.total_cmp(&b.losses)).then(a.std.total_cmp(&b.std))
    });
    v
}

/// The first-ranked controller of `rows` over their seeds ([`ranked`]).
pub fn first(rows: &[PolishRow]) -> Option<String> {
    ranked(rows).into_iter().next().map(|r| r.controller)
}

/// Runs the map over `axes` (every cell, or `shard`'s part) on the base bench's setup.
pub fn scenario_map(base: &Bench, opts: &Options, axes: &Axes, shard: Option<Shard>) -> Vec<Cell> {
    let mut jobs = map_jobs(axes);
    if let Some(s) = shard {
        jobs = s.select(jobs);
    }
    let bar = Progress::new("scenario map", jobs.len() as u64, opts.progress);
    let cells = jobs
        .into_par_iter()
        .map(|(feed, crown, lip)| {
            let names = CLAIM_CONTROLLERS;
            let mut setup = base.setup.clone();
            setup.polish_speed = feed;
            setup.polish_crown = crown;
            if !lip {
                setup.polish_lip.0 = 0.0;
            }
            let rows = polishing(&base.with_setup(setup, &names)).rows;
            bar.inc();
            Cell { feed, crown, lip, first: first(&rows), rows }
        })
        .collect();
    bar.finish();
    cells
}
