//! Every engine that evaluates a map of `rules/faac.fz` gives the same value at NaN, ±∞ and at
//! points 1e-7 … 2e-6 on either side of every breakpoint (term vertices, universe ends), where a
//! silent choice of semantics would show: NaN propagated or defaulted, comparisons exact or within
//! fuzzylite's 1e-6. docs/equivalence.md records this table before and after the one compiler.
//!
//! Under the maps' declared semantics (exact), against the controller's compiled map
//! (`faac_control::maps`, the lattice kernel, what runs on the robot):
//! - `evaluator`: the reference evaluator, which `faac eval`, `faac surface` and the study's
//!   reference engine use;
//! - `eval --engine compiled`: the engine module `faac eval --engine compiled` builds;
//! - `general kernel`: the same maps compiled by the general kernel only.
//!
//! Under fuzzylite's semantics (`--semantics fuzzylite`), the generated code (the general kernel:
//! the lattice kernel needs exact semantics) against the evaluator.
//!
//! `cargo test -p faac-tests --test it semantics_equivalence -- --nocapture` prints the table: per
//! map and probe class, the worst |engine − reference| / output span and the number of points
//! where one side is NaN and the other not. It fails on any NaN mismatch or any error above 1e-12.

use faac_dsl::eval::Evaluator;
use faac_dsl::ir::{Input, Semantics, Shape, System};

/// Offsets around each breakpoint, both sides.
const NEAR: [f64; 5] = [1e-7, 5e-7, 1e-6, 1.5e-6, 2e-6];

const TOL: f64 = 1e-12;

/// The breakpoints of an input: every triangle vertex and both universe ends, deduplicated.
fn breakpoints(v: &Input) -> Vec<f64> {
    let mut xs = vec![v.lo, v.hi];
    for t in &v.terms {
        if let Shape::Triangle { a, b, c } = t.shape {
            xs.extend([a, b, c]);
        }
    }
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    xs
}

/// The probe values of one input: each breakpoint exactly and at every offset of [`NEAR`] on
/// both sides.
fn near(v: &Input) -> Vec<f64> {
    let mut out = Vec::new();
    for b in breakpoints(v) {
        out.push(b);
        for d in NEAR {
            out.extend([b - d, b + d]);
        }
    }
    out
}

/// The two probe classes of a map: `nan/inf` (one input NaN or ±∞, the other at a breakpoint
/// probe or itself special) and `near breakpoints` (both inputs at breakpoint probes).
fn classes(v0: &Input, v1: &Input) -> [(&'static str, Vec<(f64, f64)>); 2] {
    let special = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
    let (n0, n1) = (near(v0), near(v1));
    let mut odd = Vec::new();
    for &s in &special {
        for &b in &n1 {
            odd.push((s, b));
        }
        for &a in &n0 {
            odd.push((a, s));
        }
        for &t in &special {
            odd.push((s, t));
        }
    }
    let grid = n0.iter().flat_map(|&a| n1.iter().map(move |&b| (a, b))).collect();
    [("nan/inf", odd), ("near breakpoints", grid)]
}

/// Worst relative error and NaN mismatches of one engine against the reference.
#[derive(Default, Clone, Copy)]
struct Cell {
    worst: f64,
    nan_mismatch: usize,
}

impl Cell {
    fn add(&mut self, want: f64, got: f64, span: f64) {
        if want.is_nan() || got.is_nan() {
            if want.is_nan() != got.is_nan() {
                self.nan_mismatch += 1;
            }
            return;
        }
        self.worst = self.worst.max((got - want).abs() / span);
    }

    fn ok(&self) -> bool {
        self.nan_mismatch == 0 && self.worst <= TOL
    }

    fn text(&self) -> String {
        let nan =
            if self.nan_mismatch == 0 { String::new() } else { format!(", {} NaN ≠", self.nan_mismatch) };
        format!("{:.1e}{nan}", self.worst)
    }
}

type MapFn = Box<dyn Fn(f64, f64) -> f64>;
/// A compiled map function.
type Compiled = fn(f64, f64) -> f64;
/// A generated engine module's `evaluate`.
type Evaluate = fn([f64; 2]) -> [f64; 1];

/// The compiled function of map `name` in a table of `(name, fn)`.
fn find(table: &[(&str, Compiled)], name: &str) -> MapFn {
    let f = table.iter().find(|(n, _)| *n == name).unwrap_or_else(|| panic!("no compiled `{name}`")).1;
    Box::new(f)
}

/// The engine modules `build.rs` generated for map `name`: (auto kernel, general kernel,
/// fuzzylite's semantics).
fn modules(name: &str) -> [Evaluate; 3] {
    use faac_tests::faac_systems as m;
    match name {
        "mafm" => [m::mafm::evaluate, m::general::mafm::evaluate, m::fuzzylite::mafm::evaluate],
        "dmrfm" => [m::dmrfm::evaluate, m::general::dmrfm::evaluate, m::fuzzylite::dmrfm::evaluate],
        "rqsfm" => [m::rqsfm::evaluate, m::general::rqsfm::evaluate, m::fuzzylite::rqsfm::evaluate],
        other => panic!("no engine module for map {other}"),
    }
}

/// The table of one map: `(semantics, engines)`, each engine `(name, reference, engine)`.
fn engines(system: &System) -> Vec<(&'static str, MapFn, MapFn)> {
    let controller: Vec<(&str, Compiled)> =
        faac_control::maps::MAPS.iter().map(|m| (m.name, m.eval)).collect();
    let general: Vec<(&str, Compiled)> =
        faac_tests::general::faac::MAPS.iter().map(|m| (m.name, m.eval)).collect();
    let [auto, _, fuzzylite] = modules(&system.name);
    let evaluator = |s: System| -> MapFn { Box::new(move |a, b| Evaluator::new(&s).process(&[a, b])[0]) };
    let mut as_fuzzylite = system.clone();
    as_fuzzylite.semantics = Semantics::FUZZYLITE;
    vec![
        (
            "exact: evaluator (eval, surface, study)",
            find(&controller, &system.name),
            evaluator(system.clone()),
        ),
        (
            "exact: eval --engine compiled",
            find(&controller, &system.name),
            Box::new(move |a, b| auto([a, b])[0]),
        ),
        ("exact: general kernel", find(&controller, &system.name), find(&general, &system.name)),
        (
            "fuzzylite: generated vs evaluator",
            evaluator(as_fuzzylite),
            Box::new(move |a, b| fuzzylite([a, b])[0]),
        ),
    ]
}

#[test]
fn every_engine_agrees_at_nan_infinities_and_near_breakpoints_under_both_semantics() {
    let program = faac_tests::shipped_program();
    let mut rows = Vec::new();
    let mut failed = false;
    let names: Vec<&str> = engines(&program.maps[0]).iter().map(|(n, _, _)| *n).collect();
    for m in &program.maps {
        let span = m.outputs[0].hi - m.outputs[0].lo;
        let engines = engines(m);
        for (class, points) in classes(&m.inputs[0], &m.inputs[1]) {
            let mut cells = vec![Cell::default(); engines.len()];
            for &(a, b) in &points {
                for (cell, (_, reference, f)) in cells.iter_mut().zip(&engines) {
                    cell.add(reference(a, b), f(a, b), span);
                }
            }
            failed |= cells.iter().any(|c| !c.ok());
            rows.push((m.name.clone(), class, points.len(), cells));
        }
    }
    println!("| map | probes | points | {} |", names.join(" | "));
    println!("|---|---|---|{}", "---|".repeat(names.len()));
    for (map, class, n, cells) in &rows {
        let cells: Vec<String> = cells.iter().map(Cell::text).collect();
        println!("| {map} | {class} | {n} | {} |", cells.join(" | "));
    }
    assert!(!failed, "an engine disagrees with its reference (table above)");
}

/// The NaN rule of each semantics, on the shipped `mafm`: exact propagates NaN, fuzzylite's
/// falls to the default (the middle of the output range, 0, for this map).
#[test]
fn nan_propagates_under_exact_semantics_and_defaults_under_fuzzylites() {
    let program = faac_tests::shipped_program();
    let mafm = &program.maps[program.map("mafm").expect("mafm")];
    assert!(faac_control::maps::faac::mafm(f64::NAN, 0.0).is_nan());
    assert!(Evaluator::new(mafm).process(&[f64::NAN, 0.0])[0].is_nan());
    let mut fl = mafm.clone();
    fl.semantics = Semantics::FUZZYLITE;
    // fe NaN: no rule reads only dfe, so nothing fires and the default applies.
    assert_eq!(Evaluator::new(&fl).process(&[f64::NAN, 0.0])[0], 0.0);
    assert_eq!(faac_tests::faac_systems::fuzzylite::mafm::evaluate([f64::NAN, 0.0])[0], 0.0);
}
