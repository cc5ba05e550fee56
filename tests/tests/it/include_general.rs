//! `include_fz!` compiles general maps: engines imported from FLL and FIS (`faac import`, the
//! `.fz` files pinned in `tests/fixtures/import/fz/`) and the general language's example, as
//! branch-free Rust, equal to the datasets pyfuzzylite and MATLAB's evalfis recorded and to the
//! reference evaluator.

use faac_dsl::eval::Evaluator;

faac_macros::include_fz!("fixtures/import/fz/tipper_fll.fz");
faac_macros::include_fz!("fixtures/import/fz/tipper_fis.fz");
faac_macros::include_fz!("fixtures/import/fz/sugeno_linear_fll.fz");
faac_macros::include_fz!("fixtures/import/fz/hybrid_blocks_fll.fz");
faac_macros::include_fz!("fixtures/import/fz/tsukamoto_mix_fll.fz");
faac_macros::include_fz!("../faac-dsl/tests/data/tipper.fz");

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// The `.fld` table: header, rows.
fn dataset(name: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(format!("{ROOT}/fixtures/import/{name}")).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split_whitespace().map(str::to_string).collect();
    let rows = lines.map(|l| l.split_whitespace().map(|t| t.parse().unwrap()).collect()).collect();
    (header, rows)
}

fn system(fz: &str, map: &str) -> faac_dsl::ir::System {
    let text = std::fs::read_to_string(format!("{ROOT}/{fz}")).unwrap();
    let program = faac_dsl::compile(fz, &text).program.unwrap();
    program.maps.into_iter().find(|s| s.name == map).unwrap()
}

fn close(a: f64, b: f64, range: f64) -> bool {
    (a.is_nan() && b.is_nan()) || a == b || (a - b).abs() <= 1e-12 * range
}

/// Every row of `data` through the compiled `process` and the reference evaluator of `fz`'s map:
/// both equal the recorded outputs within 1e-12 of each output's range.
fn check<const N: usize, const M: usize>(
    fz: &str,
    map: &str,
    data: &str,
    mut process: impl FnMut([f64; N]) -> [f64; M],
) {
    let s = system(fz, map);
    let (header, rows) = dataset(data);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let ins: Vec<usize> = s.inputs.iter().map(|v| col(&v.name)).collect();
    let outs: Vec<usize> = s.outputs.iter().map(|v| col(&v.name)).collect();
    let mut reference = Evaluator::new(&s);
    let mut worst = 0.0f64;
    for row in &rows {
        let x: [f64; N] = std::array::from_fn(|i| row[ins[i]]);
        let compiled = process(x);
        let want = reference.process(&x);
        for (k, o) in s.outputs.iter().enumerate() {
            let range = o.hi - o.lo;
            let recorded = row[outs[k]];
            assert!(
                close(compiled[k], recorded, range),
                "{map} {}: {x:?}: compiled {} recorded {recorded}",
                o.name,
                compiled[k]
            );
            assert!(
                close(want[k], compiled[k], range),
                "{map} {}: {x:?}: reference {} compiled {}",
                o.name,
                want[k],
                compiled[k]
            );
            if compiled[k].is_finite() {
                worst = worst.max((compiled[k] - recorded).abs() / range);
            }
        }
    }
    eprintln!("{fz}: {} rows, worst |compiled - recorded| / range = {worst:.2e}", rows.len());
}

#[test]
fn imported_engines_compile_to_their_tools_values() {
    let mut e = tipper_fll::tipper::Engine::new();
    check("fixtures/import/fz/tipper_fll.fz", "tipper", "tipper.fld", |x| e.process(x));
    let mut e = tipper_fis::tipper::Engine::new();
    check("fixtures/import/fz/tipper_fis.fz", "tipper", "tipper.matlab.fld", |x| e.process(x));
    let mut e = sugeno_linear_fll::sugeno_linear::Engine::new();
    check("fixtures/import/fz/sugeno_linear_fll.fz", "sugeno_linear", "sugeno_linear.fld", |x| e.process(x));
    let mut e = hybrid_blocks_fll::hybrid_blocks::Engine::new();
    check("fixtures/import/fz/hybrid_blocks_fll.fz", "hybrid_blocks", "hybrid_blocks.fld", |x| e.process(x));
    let mut e = tsukamoto_mix_fll::tsukamoto_mix::Engine::new();
    check("fixtures/import/fz/tsukamoto_mix_fll.fz", "tsukamoto_mix", "tsukamoto_mix.fld", |x| e.process(x));
}

#[test]
fn matlab_tipper_compiled_gives_the_documented_value() {
    // MATLAB's documentation: evalfis(tipper, [1 2]) = 5.5586.
    let y = tipper_fis::tipper::evaluate([1.0, 2.0])[0];
    assert!((y - 5.5586).abs() < 5e-5, "{y}");
}

#[test]
fn the_general_example_compiles_beside_nothing_else() {
    let s = system("../faac-dsl/tests/data/tipper.fz", "tipper");
    let mut reference = Evaluator::new(&s);
    let mut compiled = tipper::tipper::Engine::new();
    for i in 0..=40 {
        for j in 0..=40 {
            let x = [f64::from(i) * 0.3 - 1.0, f64::from(j) * 0.3 - 1.0];
            let (a, b) = (compiled.process(x), reference.process(&x));
            for k in 0..2 {
                assert!(close(a[k], b[k], 30.0), "{x:?} output {k}: compiled {} reference {}", a[k], b[k]);
            }
        }
    }
}
