//! Every engine that evaluates a map of `rules/faac.fz` gives the same value at NaN, ±∞ and at
//! points 1e-7 … 2e-6 on either side of every breakpoint (term vertices, universe ends), where a
//! silent choice of semantics shows: NaN propagated or defaulted, comparisons exact or within
//! fuzzylite's 1e-6.
//!
//! The engines, against the controller's compiled map (`faac_control::maps`, what runs on the
//! robot):
//! - `spec`: the FAAC reference evaluator, which `faac surface` and the study's reference engine
//!   use;
//! - `eval`: the general reference evaluator on `Program.systems`, which `faac eval` uses;
//! - `compiled`: the general generator's code for the same systems, which `faac eval --engine
//!   compiled` builds.
//!
//! The test prints a table (`cargo test -p faac-tests --test semantics_equivalence -- --nocapture`):
//! per map and probe class, the worst |engine − controller| / output span and the number of points
//! where one side is NaN and the other not. It fails on any NaN mismatch or any error above 1e-12.

use faac_dsl::ir::{Program, Variable};

/// Offsets around each breakpoint, both sides.
const NEAR: [f64; 5] = [1e-7, 5e-7, 1e-6, 1.5e-6, 2e-6];

const TOL: f64 = 1e-12;

/// The breakpoints of an input: every term vertex and both universe ends, deduplicated.
fn breakpoints(v: &Variable) -> Vec<f64> {
    let mut xs = vec![v.lo, v.hi];
    for t in &v.terms {
        xs.extend([t.a, t.b, t.c]);
    }
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    xs
}

/// The probe values of one input: each breakpoint exactly and at every offset of [`NEAR`] on
/// both sides.
fn near(v: &Variable) -> Vec<f64> {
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
/// probe or itself special) and `near` (both inputs at breakpoint probes).
fn classes(v0: &Variable, v1: &Variable) -> [(&'static str, Vec<(f64, f64)>); 2] {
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

/// Worst relative error and NaN mismatches of one engine against the controller.
#[derive(Default, Clone, Copy)]
struct Cell {
    worst: f64,
    nan_mismatch: usize,
    points: usize,
}

impl Cell {
    fn add(&mut self, want: f64, got: f64, span: f64) {
        self.points += 1;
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
        let nan = if self.nan_mismatch == 0 { String::new() } else { format!(", {} NaN ≠", self.nan_mismatch) };
        format!("{:.1e}{nan}", self.worst)
    }
}

type Engine<'a> = (&'static str, Box<dyn Fn(f64, f64) -> f64 + 'a>);

/// The engines under test for map `i` of the shipped program.
fn engines(program: &Program, i: usize) -> Vec<Engine<'_>> {
    let system = &program.systems[i];
    let compiled: fn([f64; 2]) -> [f64; 1] = match program.maps[i].name.as_str() {
        "mafm" => faac_tests::faac_systems::mafm::mafm,
        "dmrfm" => faac_tests::faac_systems::dmrfm::dmrfm,
        "rqsfm" => faac_tests::faac_systems::rqsfm::rqsfm,
        other => panic!("no compiled general system for map {other}"),
    };
    vec![
        ("spec (surface, study)", Box::new(move |a, b| faac_dsl::eval::eval(program, i, a, b))),
        ("eval", Box::new(move |a, b| faac_dsl::fuzzy::eval::eval(system, &[a, b])[0])),
        ("eval --engine compiled", Box::new(move |a, b| compiled([a, b])[0])),
    ]
}

#[test]
fn every_engine_agrees_with_the_controller_at_nan_infinities_and_near_breakpoints() {
    let program = faac_tests::shipped_program();
    let mut rows = Vec::new();
    let mut failed = false;
    for (i, m) in program.maps.iter().enumerate() {
        let controller = faac_control::maps::MAPS
            .iter()
            .find(|c| c.name == m.name)
            .map(|c| c.eval)
            .expect("the controller compiles every map");
        let (v0, v1) = (&program.variables[m.inputs[0]], &program.variables[m.inputs[1]]);
        let out = &program.variables[m.output];
        let span = out.hi - out.lo;
        let engines = engines(&program, i);
        for (class, points) in classes(v0, v1) {
            let mut cells = vec![Cell::default(); engines.len()];
            for &(a, b) in &points {
                let want = controller(a, b);
                for (cell, (_, f)) in cells.iter_mut().zip(&engines) {
                    cell.add(want, f(a, b), span);
                }
            }
            failed |= cells.iter().any(|c| !c.ok());
            rows.push((m.name.clone(), class, points.len(), cells));
        }
    }
    let names: Vec<&str> = engines(&program, 0).iter().map(|(n, _)| *n).collect();
    println!("| map | probes | points | {} |", names.join(" | "));
    println!("|---|---|---|{}", "---|".repeat(names.len()));
    for (map, class, n, cells) in &rows {
        let cells: Vec<String> = cells.iter().map(Cell::text).collect();
        println!("| {map} | {class} | {n} | {} |", cells.join(" | "));
    }
    assert!(!failed, "an engine disagrees with the controller's compiled map (table above)");
}
