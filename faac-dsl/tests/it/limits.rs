//! Issue 21, item 3: every size a file sets is a documented limit (`faac_dsl::ir::limits`),
//! checked by every reader before the item is allocated: the variables, the terms of one
//! variable and of all, the rules (and, in `.fz`, the scale's terms and the maps). One past the
//! limit is one error, positioned at the first item too many; at the limit the file reads.
//! Through the binary (`faac eval`, `import`, `check`): `faac-cli`'s `readers_refuse`.

use faac_dsl::diag::Diagnostic;
use faac_dsl::front::{fis, fll};
use faac_dsl::ir::limits::{
    MAX_MAPS, MAX_RULES, MAX_SCALE_TERMS, MAX_TERMS, MAX_TERMS_PER_VARIABLE, MAX_VARIABLES,
};

/// The one error of `errors`: its code and the text it starts at (the first 20 bytes).
fn one_error<'a>(errors: &[Diagnostic], text: &'a str) -> (&'static str, &'a str) {
    let errors: Vec<&Diagnostic> = errors.iter().filter(|d| d.is_error()).collect();
    assert_eq!(errors.len(), 1, "{:?}", errors.iter().take(3).map(|d| &d.message).collect::<Vec<_>>());
    let at = errors[0].span.start;
    (errors[0].code, &text[at..(at + 20).min(text.len())])
}

/// An FLL engine: `inputs` inputs of `terms` terms each (`t0`, `t1`, …), one output of one
/// term, `rules` rules on the first input.
fn fll_text(inputs: usize, terms: usize, rules: usize) -> String {
    let mut s = String::from("Engine: e\n");
    for i in 0..inputs {
        s += &format!("InputVariable: i{i}\n  range: 0 1\n");
        for t in 0..terms {
            s += &format!("  term: t{t} Triangle 0 0.5 1\n");
        }
    }
    s += "OutputVariable: o\n  range: 0 1\n  aggregation: Maximum\n  defuzzifier: Centroid 100\n";
    s += "  term: low Triangle 0 0.5 1\nRuleBlock: b\n  implication: Minimum\n  activation: General\n";
    for r in 0..rules {
        s += &format!("  rule: if i0 is t{} then o is low\n", r % terms.max(1));
    }
    s
}

#[test]
fn fll_sizes_past_their_limits_are_one_error_at_the_first_item_too_many() {
    // Variables: the output is the 1001st.
    let ok = fll_text(MAX_VARIABLES - 1, 1, 1);
    assert!(fll::read(&ok).is_ok(), "{:?}", fll::read(&ok).err());
    let text = fll_text(MAX_VARIABLES, 1, 1);
    assert_eq!(
        one_error(&fll::read(&text).unwrap_err(), &text),
        ("too-many-variables", "OutputVariable: o\n  ")
    );
    // Terms of one variable: the 1001st term, `t1000`.
    assert!(fll::read(&fll_text(1, MAX_TERMS_PER_VARIABLE, 1)).is_ok());
    let text = fll_text(1, MAX_TERMS_PER_VARIABLE + 1, 1);
    assert_eq!(one_error(&fll::read(&text).unwrap_err(), &text), ("too-many-terms", "t1000 Triangle 0 0.5"));
    // Terms of all variables: 10 inputs of 1000 fill the limit, the output's term is one too many.
    let inputs = MAX_TERMS / MAX_TERMS_PER_VARIABLE;
    let text = fll_text(inputs, MAX_TERMS_PER_VARIABLE, 1);
    assert_eq!(one_error(&fll::read(&text).unwrap_err(), &text), ("too-many-terms", "low Triangle 0 0.5 1"));
    assert!(fll::read(&fll_text(inputs, MAX_TERMS_PER_VARIABLE - 1, 1)).is_ok());
    // Rules.
    let ok = fll_text(1, 3, MAX_RULES);
    assert_eq!(fll::read(&ok).unwrap().blocks[0].rules.len(), MAX_RULES);
    let text = fll_text(1, 3, MAX_RULES + 1);
    let (code, at) = one_error(&fll::read(&text).unwrap_err(), &text);
    assert_eq!(code, "too-many-rules");
    assert_eq!(text.rfind("rule: "), Some(at.as_ptr() as usize - text.as_ptr() as usize), "at the last rule");
}

/// A FIS: `inputs` inputs of `terms` MFs each, `outputs` outputs of one MF, `rules` rules.
fn fis_text(inputs: usize, outputs: usize, terms: usize, rules: usize) -> String {
    let mut s = format!(
        "[System]\nName='t'\nType='mamdani'\nNumInputs={inputs}\nNumOutputs={outputs}\nAndMethod='min'\n\
         OrMethod='max'\nImpMethod='min'\nAggMethod='max'\nDefuzzMethod='centroid'\n"
    );
    for i in 1..=inputs {
        s += &format!("\n[Input{i}]\nName='i{i}'\nRange=[0 1]\nNumMFs={terms}\n");
        for t in 1..=terms {
            s += &format!("MF{t}='t{t}':'trimf',[0 0.5 1]\n");
        }
    }
    for o in 1..=outputs {
        s += &format!("\n[Output{o}]\nName='o{o}'\nRange=[0 1]\nNumMFs=1\nMF1='low':'trimf',[0 0.5 1]\n");
    }
    s += "\n[Rules]\n";
    let codes = |c: &str| vec![c; inputs.max(1)].join(" ");
    for _ in 0..rules {
        s += &format!("{}, {} (1) : 1\n", codes("1"), vec!["1"; outputs].join(" "));
    }
    s
}

#[test]
fn fis_sizes_past_their_limits_are_one_error_at_the_first_item_too_many() {
    // Variables: `[Output2]` after 999 inputs is the 1001st (a section index has 3 digits).
    assert!(fis::read(&fis_text(998, 2, 1, 1)).is_ok(), "{:?}", fis::read(&fis_text(998, 2, 1, 1)).err());
    let text = fis_text(999, 2, 1, 1);
    assert_eq!(
        one_error(&fis::read(&text).unwrap_err(), &text),
        ("too-many-variables", "[Output2]\nName='o2'\n")
    );
    // Terms of one variable, then of all.
    assert!(fis::read(&fis_text(1, 1, MAX_TERMS_PER_VARIABLE, 1)).is_ok());
    let text = fis_text(1, 1, MAX_TERMS_PER_VARIABLE + 1, 1);
    assert_eq!(one_error(&fis::read(&text).unwrap_err(), &text), ("too-many-terms", "MF1001='t1001':'trim"));
    let inputs = MAX_TERMS / MAX_TERMS_PER_VARIABLE;
    let text = fis_text(inputs, 1, MAX_TERMS_PER_VARIABLE, 1);
    assert_eq!(one_error(&fis::read(&text).unwrap_err(), &text), ("too-many-terms", "MF1='low':'trimf',[0"));
    // Rules.
    assert_eq!(fis::read(&fis_text(1, 1, 2, MAX_RULES)).unwrap().blocks[0].rules.len(), MAX_RULES);
    let text = fis_text(1, 1, 2, MAX_RULES + 1);
    let (code, at) = one_error(&fis::read(&text).unwrap_err(), &text);
    assert_eq!(code, "too-many-rules");
    assert_eq!(
        text.trim_end().rfind('\n').map(|k| k + 1),
        Some(at.as_ptr() as usize - text.as_ptr() as usize)
    );
}

/// Compiles `.fz` text; its diagnostics.
fn fz(text: &str) -> Vec<Diagnostic> {
    faac_dsl::compile("limits.fz", text).diagnostics
}

/// A `.fz` file of general variables: `inputs` inputs of `terms` terms each, one output, `maps`
/// maps of one rule each.
fn fz_text(inputs: usize, terms: usize, maps: usize) -> String {
    let mut s = String::new();
    for i in 0..inputs {
        let ts: Vec<String> = (0..terms).map(|t| format!("t{t} = triangle(0, 0.5, 1)")).collect();
        s += &format!("input i{i} in [0, 1] {{ {} }}\n", ts.join(" "));
    }
    s += "output o in [0, 1] { low = triangle(0, 0.5, 1) }\n";
    for m in 0..maps {
        s += &format!("map m{m}(i0) -> o {{\n    if i0 is t0 then o is low\n}}\n");
    }
    s
}

#[test]
fn fz_sizes_past_their_limits_are_one_error_at_the_first_item_too_many() {
    let errors =
        |d: &[Diagnostic]| d.iter().filter(|d| d.is_error()).map(|d| d.message.clone()).collect::<Vec<_>>();
    assert_eq!(errors(&fz(&fz_text(1, 2, 1))), Vec::<String>::new());
    // The scale: its 101st term.
    let names: Vec<String> = (0..=MAX_SCALE_TERMS).map(|k| format!("s{k}")).collect();
    let text = format!("scale {}\n", names.join(" "));
    assert_eq!(one_error(&fz(&text), &text), ("too-many-terms", "s100\n"));
    // Variables, terms of one and of all.
    let text = fz_text(MAX_VARIABLES, 1, 1);
    assert_eq!(one_error(&fz(&text), &text), ("too-many-variables", "output o in [0, 1] {"));
    let text = fz_text(1, MAX_TERMS_PER_VARIABLE + 1, 1);
    assert_eq!(one_error(&fz(&text), &text), ("too-many-terms", "t1000 = triangle(0, "));
    assert_eq!(errors(&fz(&fz_text(1, MAX_TERMS_PER_VARIABLE, 1))), Vec::<String>::new());
    let text = fz_text(MAX_TERMS / MAX_TERMS_PER_VARIABLE, MAX_TERMS_PER_VARIABLE, 1);
    assert_eq!(one_error(&fz(&text), &text), ("too-many-terms", "output o in [0, 1] {"));
    // Maps.
    assert_eq!(errors(&fz(&fz_text(1, 2, MAX_MAPS))), Vec::<String>::new());
    let text = fz_text(1, 2, MAX_MAPS + 1);
    assert_eq!(one_error(&fz(&text), &text), ("too-many-maps", "m256(i0) -> o {\n    "));
    // Rules: a rule table counts its whole grid, 1000 × 1000 cells, written or not.
    let text = format!(
        "{}input j in [0, 1] {{ {} }}\nmap m(i0, j) -> o {{\n    rules i0 \\ j {{\n    }}\n}}\n",
        fz_text(1, MAX_TERMS_PER_VARIABLE, 0),
        (0..MAX_TERMS_PER_VARIABLE)
            .map(|t| format!("u{t} = triangle(0, 0.5, 1)"))
            .collect::<Vec<_>>()
            .join(" "),
    );
    assert_eq!(one_error(&fz(&text), &text), ("too-many-rules", "rules i0 \\ j {\n    }"));
}
