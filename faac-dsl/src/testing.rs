//! Test support: the IR of the shipped maps of `rules/faac.fz`, built by hand from the paper's
//! tables, independently of the parser.
//!
//! Tests of the evaluator and the exporters use it as a fixture, and it doubles as a cross-check
//! of the front end: compiling `rules/faac.fz` must give the same variables and maps.

use crate::ir::{
    Activation, Antecedent, Conclusion, Defuzzifier, Input, IntegralKind, Output, Program, Proposition, Role,
    Rule, RuleBlock, SNorm, Sampling, Semantics, Shape, System, TNorm, Term, VarRef, Variable,
};

/// The shipped scale.
pub const SCALE: [&str; 5] = ["NB", "NS", "ZE", "PS", "PB"];

/// The five-term uniform partition of `[lo, hi]` as triangles `(a, b, c)`: peaks
/// `p_k = lo + k·(hi − lo)/4` (the end peaks exactly `lo` and `hi`), feet at the neighbouring
/// peaks, so neighbours share their vertices exactly; the outer feet lie one step
/// `h = (hi − lo)/4` outside the universe.
pub fn uniform_terms(lo: f64, hi: f64) -> Vec<Term> {
    let h = (hi - lo) / 4.0;
    let peak = |k: i32| match k {
        -1 => lo - h,
        0 => lo,
        4 => hi,
        5 => hi + h,
        k => lo + f64::from(k) * (hi - lo) / 4.0,
    };
    (0..5)
        .map(|k| Term {
            name: SCALE[k as usize].to_owned(),
            shape: Shape::Triangle { a: peak(k - 1), b: peak(k), c: peak(k + 1) },
            height: 1.0,
        })
        .collect()
}

fn variable(name: &str, role: Role, lo: f64, hi: f64, unit: Option<&str>) -> Variable {
    Variable {
        name: name.to_owned(),
        role,
        lo,
        hi,
        unit: unit.map(str::to_owned),
        terms: uniform_terms(lo, hi),
        uniform: true,
    }
}

/// A FAAC map's system from a table written as in the paper: `table[row][column]` with the
/// *second* signature input down the side and the *first* across the top (`rules dfe \\ fe` for
/// `mafm(fe, dfe)`), entries as term indices into [`SCALE`].
fn map_from_table(name: &str, inputs: [&Variable; 2], output: &Variable, table: [[usize; 5]; 5]) -> System {
    let mut cells = vec![None; 25];
    for (i1, row) in table.iter().enumerate() {
        for (i0, &k) in row.iter().enumerate() {
            // Signature order: i0 = column term (first input), i1 = row term (second input).
            cells[i0 * 5 + i1] = Some(k);
        }
    }
    faac_map(name, inputs, output, &cells, true, 0.5 * (output.lo + output.hi))
}

/// The system of a FAAC-form map, as lowering builds it: `cells[i0 * n1 + i1]` the consequent of
/// the pair of input terms (signature order), one rule per filled cell in row-major order,
/// inputs clamped if `clamp`, min/min/max, the exact centroid, `default` when nothing fires,
/// exact semantics.
pub fn faac_map(
    name: &str,
    inputs: [&Variable; 2],
    output: &Variable,
    cells: &[Option<usize>],
    clamp: bool,
    default: f64,
) -> System {
    let prop = |input: usize, term: usize| {
        Antecedent::Prop(Proposition { var: VarRef::Input(input), hedges: Vec::new(), term: Some(term) })
    };
    let n1 = inputs[1].terms.len();
    let rules = cells
        .iter()
        .enumerate()
        .filter_map(|(cell, k)| {
            k.map(|k| Rule {
                antecedent: Antecedent::And(Box::new(prop(0, cell / n1)), Box::new(prop(1, cell % n1))),
                conclusions: vec![Conclusion { output: 0, hedges: Vec::new(), term: k }],
                weight: 1.0,
            })
        })
        .collect();
    let input = |v: &Variable| Input {
        name: v.name.clone(),
        lo: v.lo,
        hi: v.hi,
        enabled: true,
        lock_range: clamp,
        terms: v.terms.clone(),
    };
    System {
        name: name.to_owned(),
        inputs: vec![input(inputs[0]), input(inputs[1])],
        outputs: vec![Output {
            name: output.name.clone(),
            lo: output.lo,
            hi: output.hi,
            enabled: true,
            lock_range: false,
            lock_previous: false,
            default,
            aggregation: Some(SNorm::Maximum),
            defuzzifier: Some(Defuzzifier::Integral {
                kind: IntegralKind::Centroid,
                sampling: Sampling::Exact,
            }),
            terms: output.terms.clone(),
        }],
        blocks: vec![RuleBlock {
            name: String::new(),
            enabled: true,
            conjunction: Some(TNorm::Minimum),
            disjunction: None,
            implication: Some(TNorm::Minimum),
            activation: Activation::General,
            rules,
        }],
        semantics: Semantics::EXACT,
    }
}

/// The variables and the three maps of `rules/faac.fz` (no parameter blocks, no variants).
pub fn shipped_maps() -> Program {
    const NB: usize = 0;
    const NS: usize = 1;
    const ZE: usize = 2;
    const PS: usize = 3;
    const PB: usize = 4;
    let variables = vec![
        variable("fe", Role::Input, -5.5, 5.5, Some("N")),
        variable("dfe", Role::Input, -1000.0, 1000.0, Some("N/s")),
        variable("eps", Role::Input, -5e6, 5e6, Some("N")),
        variable("std_pos_err", Role::Input, 0.0, 2e-3, Some("m")),
        variable("d_lambda_m3", Role::Output, -0.5, 0.5, Some("kg")),
        variable("d_r_md", Role::Output, -2.5, 2.5, None),
        variable("d_lambda_s", Role::Output, -0.05, 0.05, Some("kg")),
    ];
    // Table 4 (rows Δf_e, columns f_e).
    let v = &variables;
    let mafm = map_from_table(
        "mafm",
        [&v[0], &v[1]],
        &v[4],
        [
            [PB, PB, PB, PB, ZE],
            [PS, PS, PS, ZE, NB],
            [NB, NS, ZE, NS, NB],
            [NB, ZE, PS, PS, PS],
            [ZE, PB, PB, PB, PB],
        ],
    );
    // Table 5 (rows Δf_e, columns f_e).
    let dmrfm = map_from_table(
        "dmrfm",
        [&v[0], &v[1]],
        &v[5],
        [
            [PB, PB, PB, PB, PB],
            [PS, ZE, PS, ZE, PS],
            [NB, NS, ZE, NS, NB],
            [PS, ZE, PS, ZE, PS],
            [PB, PB, PB, PB, PB],
        ],
    );
    // Table 6 (rows ε, columns STD): the signature is (eps, std_pos_err), so the rows are the
    // FIRST input here; transpose to reuse `map_from_table`.
    let table6 = [
        [ZE, ZE, ZE, ZE, ZE],
        [ZE, ZE, ZE, ZE, ZE],
        [ZE, ZE, NB, ZE, ZE],
        [ZE, ZE, PS, PS, PS],
        [ZE, ZE, PB, PB, PB],
    ];
    let mut transposed = [[0; 5]; 5];
    for (r, row) in table6.iter().enumerate() {
        for (c, &k) in row.iter().enumerate() {
            transposed[c][r] = k;
        }
    }
    let rqsfm = map_from_table("rqsfm", [&v[2], &v[3]], &v[6], transposed);
    Program {
        scale: SCALE.iter().map(|s| (*s).to_owned()).collect(),
        maps: vec![mafm, dmrfm, rqsfm],
        variables,
        param_blocks: Vec::new(),
        choices: Vec::new(),
        variants: Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    /// The hand-built maps are what the front end makes of `rules/faac.fz`: a check of the
    /// parser's table orientation and of this fixture at once.
    #[test]
    fn hand_built_maps_equal_the_compiled_shipped_rules() {
        let compiled = crate::compile(
            "rules/faac.fz",
            include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/../rules/faac.fz")),
        );
        let program = compiled.program.expect("the shipped rules compile");
        let hand = super::shipped_maps();
        assert_eq!(program.scale, hand.scale);
        assert_eq!(program.variables, hand.variables);
        assert_eq!(program.maps, hand.maps);
    }
}
