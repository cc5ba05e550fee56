//! Hand-built [`Program`]s for code-generator tests that must not depend on the parser: the
//! shipped maps of `rules/faac.fz` (uniform 5-term partitions, Tables 4–6, from
//! `faac_dsl::testing`) and a `skewed`
//! program with irregular triangles, `-` cells and `outside extend`, which exercises the general
//! exact-centroid form. Used by `build.rs` (to generate code) and by the tests (as reference).

use faac_dsl::ir::{
    Mechanisms, Param, ParamBlock, ParamValue, Program, Role, Shape, System, Term, Variable, Variant,
};
use faac_dsl::testing::faac_map;

const SCALE: [&str; 5] = ["NB", "NS", "ZE", "PS", "PB"];

fn term(name: &str) -> usize {
    SCALE.iter().position(|s| *s == name).unwrap_or(usize::MAX)
}

/// Converts a table written `rows \ columns` into signature-order cells.
fn rules(table: [[&str; 5]; 5], rows_input: usize) -> Vec<Option<usize>> {
    let mut out = vec![None; 25];
    for (r, row) in table.iter().enumerate() {
        for (c, cell) in row.iter().enumerate() {
            let (i0, i1) = if rows_input == 0 { (r, c) } else { (c, r) };
            out[i0 * 5 + i1] = (*cell != "-").then(|| term(cell));
        }
    }
    out
}

/// A FAAC map of `vars` (inputs `inputs`, output `output`) from a table `rows \\ columns` whose rows
/// are input `rows_input` of the two, clamped or not, with `default` (else the middle of the output
/// universe) when nothing fires.
fn map(
    vars: &[Variable],
    name: &str,
    (inputs, output): ([usize; 2], usize),
    (table, rows_input): ([[&str; 5]; 5], usize),
    clamp: bool,
    default: Option<f64>,
) -> System {
    let out = &vars[output];
    let default = default.unwrap_or(0.5 * (out.lo + out.hi));
    faac_map(name, [&vars[inputs[0]], &vars[inputs[1]]], out, &rules(table, rows_input), clamp, default)
}

/// Scale-named triangles `(a, b, c)`.
fn triangles(t: [(f64, f64, f64); 5]) -> Vec<Term> {
    t.iter()
        .zip(SCALE)
        .map(|(&(a, b, c), name)| Term { name: name.into(), shape: Shape::Triangle { a, b, c }, height: 1.0 })
        .collect()
}

/// The maps and universes of `rules/faac.fz` (`faac_dsl::testing::shipped_maps`), with one
/// parameter block and one variant added so that every generated item is exercised.
pub fn shipped() -> Program {
    let mut program = faac_dsl::testing::shipped_maps();
    program.param_blocks = vec![ParamBlock {
        name: "table7".into(),
        entries: vec![
            Param { name: "lambda_m3".into(), value: ParamValue::Range(2.0, 10.0) },
            Param { name: "f_contact".into(), value: ParamValue::Scalar(2.0) },
            Param { name: "n_w".into(), value: ParamValue::Scalar(200.0) },
        ],
    }];
    program.variants = vec![Variant {
        name: "faac".into(),
        parent: None,
        mafm: Some(0),
        dmrfm: Some(1),
        rqsfm: Some(2),
        mechanisms: Mechanisms {
            tank: true,
            recovery: true,
            stiffness_adaptation: false,
            eps_measured: false,
        },
        fixed: vec![],
        values: vec![("lambda_m3_min".into(), 2.0), ("lambda_m3_max".into(), 10.0)],
    }];
    program
}

/// A program with irregular triangles (up to three output terms overlap, feet beyond the
/// universe on both sides), empty cells, one clamped map and one `outside extend` map with a
/// default.
pub fn skewed() -> Program {
    let x = Variable {
        name: "x".into(),
        role: Role::Input,
        lo: -1.0,
        hi: 1.0,
        unit: None,
        terms: triangles([
            (-1.6, -1.0, -0.2),
            (-0.9, -0.5, 0.3),
            (-0.4, 0.1, 0.5),
            (0.0, 0.6, 0.9),
            (0.5, 1.0, 1.7),
        ]),
        uniform: false,
    };
    let y = Variable {
        name: "y".into(),
        role: Role::Input,
        lo: 0.0,
        hi: 10.0,
        unit: Some("m".into()),
        terms: triangles([
            (-3.0, 0.5, 2.5),
            (1.0, 3.0, 6.0),
            (2.0, 5.0, 7.0),
            (5.5, 7.5, 9.0),
            (7.0, 9.5, 12.0),
        ]),
        uniform: false,
    };
    let z = Variable {
        name: "z".into(),
        role: Role::Output,
        lo: -1.0,
        hi: 2.0,
        unit: Some("kg".into()),
        terms: triangles([
            (-1.5, -1.0, 0.2),
            (-0.8, -0.1, 0.9),
            (-0.3, 0.4, 1.0),
            (0.2, 1.1, 1.6),
            (0.9, 1.8, 2.6),
        ]),
        uniform: false,
    };
    let table = [
        ["PB", "PS", "-", "NS", "NB"],
        ["PS", "ZE", "NS", "-", "NS"],
        ["-", "NS", "ZE", "PS", "PB"],
        ["NB", "-", "PS", "ZE", "PS"],
        ["NS", "NB", "PB", "PS", "-"],
    ];
    let vars = vec![x, y, z];
    let clamped = map(&vars, "skew", ([0, 1], 2), (table, 0), true, None);
    let extended = map(&vars, "skew_extend", ([1, 0], 2), (table, 1), false, Some(0.25));
    Program {
        scale: SCALE.iter().map(|s| s.to_string()).collect(),
        variables: vars,
        maps: vec![clamped, extended],
        param_blocks: vec![],
        choices: vec![],
        variants: vec![],
    }
}

/// A uniform 5-term partition of `[lo, hi]` (feet at the neighbouring peaks).
fn uniform_variable(name: &str, role: Role, lo: f64, hi: f64) -> Variable {
    let h = (hi - lo) / 4.0;
    let t = |k: usize| {
        let p = lo + k as f64 * h;
        (p - h, p, p + h)
    };
    let terms = triangles([t(0), t(1), t(2), t(3), t(4)]);
    Variable { name: name.into(), role, lo, hi, unit: None, terms, uniform: true }
}

/// A program that exercises the uniform-partition specialisations of the generator on what the
/// shipped rules do not contain: uniform inputs with `outside extend` (the hat memberships
/// without clamping), a map mixing a uniform and an irregular input, and a uniform output with
/// terms no rule uses (the per-term centroid with inactive terms).
pub fn uniform_mix() -> Program {
    let mut skew = skewed();
    let x = skew.variables.remove(0);
    let u = uniform_variable("u", Role::Input, -2.0, 2.0);
    // Far from zero (the `(x − lo)/h` normalisation), unlike u.
    let v = uniform_variable("v", Role::Input, 1000.0, 1010.0);
    let out = uniform_variable("out", Role::Output, -1.0, 3.0);
    let table = [
        ["NB", "NS", "-", "NS", "NB"],
        ["NS", "ZE", "NS", "-", "NS"],
        ["-", "NS", "ZE", "PB", "PB"],
        ["NB", "-", "PB", "ZE", "NS"],
        ["NS", "NB", "PB", "NS", "-"],
    ];
    let vars = vec![u, v, x, out];
    let extend = map(&vars, "hat_extend", ([0, 1], 3), (table, 0), false, None);
    let mixed = map(&vars, "mixed", ([2, 0], 3), (table, 1), true, None);
    Program {
        scale: SCALE.iter().map(|s| s.to_string()).collect(),
        variables: vars,
        maps: vec![extend, mixed],
        param_blocks: vec![],
        choices: vec![],
        variants: vec![],
    }
}
