//! Unit tests of open choices: parsing, lowering to SI, spacing, the reason read from the
//! comments above, sampling, and one test per check.

use crate::ir::{Choice, Program};

const SMALL: &str = include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/small.fz"));

/// `SMALL` with textual replacements (each must apply once).
fn edited(edits: &[(&str, &str)]) -> String {
    let mut text = SMALL.to_string();
    for (old, new) in edits {
        assert!(text.contains(old), "`{old}` not in the base");
        text = text.replacen(old, new, 1);
    }
    text
}

/// The program of `SMALL` with `edits`, which must compile without a diagnostic.
fn program(edits: &[(&str, &str)]) -> Program {
    let text = edited(edits);
    let c = crate::compile("small.fz", &text);
    let rendered = crate::diag::render("small.fz", &text, &c.diagnostics);
    assert!(c.diagnostics.is_empty(), "{rendered}");
    c.program.unwrap_or_else(|| panic!("{rendered}"))
}

/// The error codes of `SMALL` with `edits`.
fn errors(edits: &[(&str, &str)]) -> Vec<&'static str> {
    let c = crate::compile("small.fz", &edited(edits));
    assert_eq!(c.program.is_some(), !c.has_errors());
    c.diagnostics.iter().filter(|d| d.is_error()).map(|d| d.code).collect()
}

/// 1-based line of the first line of `text` containing `needle`.
fn line_of(text: &str, needle: &str) -> usize {
    text.lines().position(|l| l.contains(needle)).expect("needle in text") + 1
}

#[test]
fn a_choice_is_lowered_with_its_range_unit_spacing_reason_and_line() {
    let edits = [(
        "    lambda_d3_init     = 6000 N*s/m",
        "    // Not this paragraph.\n    //\n    // CHOICE: the heavier AAC setting;\n    //   its ratio is 2000 1/s.\n    lambda_d3_init     = 6000 N*s/m choice [600, 20000]",
    )];
    let p = program(&edits);
    let c = p.choice("lambda_d3_init").expect("the choice");
    let want = Choice {
        block: "q".into(),
        name: "lambda_d3_init".into(),
        value: 6000.0,
        lo: 600.0,
        hi: 20000.0,
        log: true,
        unit: "N*s/m".into(),
        unit_factor: 1.0,
        reason: "the heavier AAC setting; its ratio is 2000 1/s.".into(),
        line: line_of(&edited(&edits), "lambda_d3_init"),
    };
    assert_eq!(*c, want);
    assert_eq!(p.choices.len(), 1);
    assert_eq!(p.choice("lambda_m3_init"), None);
    // The value in use is unchanged by its choice.
    assert_eq!(p.variant("v").and_then(|v| v.value("lambda_d3_init")), Some(6000.0));
}

#[test]
fn the_ends_take_the_values_unit_and_are_converted_to_si() {
    let p = program(&[("aac_ref_offset     = 50 mm", "aac_ref_offset     = 50 mm choice [1, 100]")]);
    let c = p.choice("aac_ref_offset").expect("the choice");
    assert_eq!((c.value, c.lo, c.hi, c.unit.as_str()), (0.05, 0.001, 0.1, "mm"));
    let p = program(&[("r_md_init          = 1", "r_md_init          = 1 choice [1, 20]")]);
    let c = p.choice("r_md_init").expect("a unitless choice");
    assert_eq!((c.lo, c.hi, c.unit.as_str()), (1.0, 20.0, ""));
}

#[test]
fn spacing_is_log_for_a_positive_decade_or_more_unless_written() {
    let log_of = |edit: (&str, &str)| {
        let p = program(&[edit]);
        p.choices[0].log
    };
    let tank = "tank_init          = 5 J";
    assert!(log_of((tank, "tank_init          = 5 J choice [0.2, 10]")), "ratio 50");
    assert!(!log_of((tank, "tank_init          = 5 J choice [0.2, 10] lin")), "written lin");
    assert!(!log_of((tank, "tank_init          = 5 J choice [1, 9.99]")), "ratio below 10");
    assert!(log_of((tank, "tank_init          = 5 J choice [1, 9.99] log")), "written log");
    let k3 = "lambda_k3_nom      = 5000 N/m";
    assert!(!log_of((k3, "lambda_k3_nom      = 5000 N/m choice [0, 20000]")), "lo = 0");
    let m3 = "lambda_m3_init     = 3 kg";
    assert!(!log_of((m3, "lambda_m3_init     = 3 kg choice [2, 10]")), "ratio 5");
}

#[test]
fn one_comment_covers_the_group_of_parameters_below_it() {
    let text_edits = [
        (
            "    lambda_m3_init     = 3 kg",
            "    // CHOICE: one reason\n    // for two.\n    lambda_m3_init     = 3 kg choice [2, 10]",
        ),
        ("    lambda_d3_init     = 6000 N*s/m", "    lambda_d3_init     = 6000 N*s/m choice [600, 20000]"),
        // A blank line ends the group: no reason for r_md_init.
        ("    r_md_init          = 1", "\n    r_md_init          = 1 choice [1, 20]"),
        // A comment without CHOICE is no reason.
        (
            "    lambda_s_init      = 2 kg",
            "    // The lower end.\n    lambda_s_init      = 2 kg choice [2, 5]",
        ),
    ];
    let p = program(&text_edits);
    let reason = |n: &str| p.choice(n).map(|c| c.reason.clone()).expect("the choice");
    assert_eq!(reason("lambda_m3_init"), "one reason for two.");
    assert_eq!(reason("lambda_d3_init"), "one reason for two.");
    assert_eq!(reason("r_md_init"), "");
    assert_eq!(reason("lambda_s_init"), "");
    // The block's first entry: the search stops at the block's brace.
    let p = program(&[("sample_time        = 2 ms", "sample_time        = 2 ms choice [1 , 8]")]);
    assert_eq!(p.choices[0].reason, "");
}

#[test]
fn reasons_and_lines_are_read_across_crlf_and_cr_line_ends() {
    let text = edited(&[(
        "    tank_init          = 5 J",
        "    // CHOICE: half\n    // full.\n    tank_init          = 5 J choice [0.2, 10]",
    )]);
    let want_line = line_of(&text, "tank_init");
    for end in ["\r\n", "\r"] {
        let t = text.replace('\n', end);
        let c = crate::compile("small.fz", &t);
        let p = c.program.expect("compiles");
        assert_eq!((p.choices[0].reason.as_str(), p.choices[0].line), ("half full.", want_line), "{end:?}");
    }
}

#[test]
fn samples_run_from_lo_to_hi_with_exact_ends() {
    let choice = |lo: f64, hi: f64, log: bool| Choice {
        block: "b".into(),
        name: "x".into(),
        value: lo,
        lo,
        hi,
        log,
        unit: String::new(),
        unit_factor: 1.0,
        reason: String::new(),
        line: 1,
    };
    assert_eq!(choice(2.0, 10.0, false).samples(5), [2.0, 4.0, 6.0, 8.0, 10.0]);
    let log = choice(600.0, 20000.0, true).samples(4);
    assert_eq!((log.len(), log[0], log[3]), (4, 600.0, 20000.0));
    // Geometric: each step multiplies by the same factor (20000/600)^(1/3).
    let q = (20000.0f64 / 600.0).powf(1.0 / 3.0);
    for w in log.windows(2) {
        assert!((w[1] / w[0] - q).abs() < 1e-12, "{log:?}");
    }
    let three = choice(1.0, 100.0, true).samples(3);
    assert!((three[1] - 10.0).abs() < 1e-12, "{three:?}");
    // Fewer than two points are the two ends; the value is not inserted.
    assert_eq!(choice(1.0, 3.0, false).samples(0), [1.0, 3.0]);
    assert_eq!(choice(1.0, 3.0, false).samples(1), [1.0, 3.0]);
    let mut c = choice(1.0, 3.0, false);
    c.value = 2.5;
    assert_eq!(c.samples(2), [1.0, 3.0]);
}

#[test]
fn each_fault_of_a_choice_has_its_code() {
    let cases: [(&str, &str, &str); 9] = [
        ("lambda_m3    = [2, 10] kg", "lambda_m3    = [2, 10] kg choice [1, 20]", "choice-on-range"),
        (
            "lambda_d3_init     = 6000 N*s/m",
            "lambda_d3_init     = 6000 N*s/m choice [600, 20000] N*s/m",
            "choice-unit",
        ),
        ("r_md_init          = 1", "r_md_init          = 1 choice [20, 1]", "choice-range-order"),
        ("r_md_init          = 1", "r_md_init          = 1 choice [1, 1]", "choice-range-order"),
        (
            "lambda_k3_nom      = 5000 N/m",
            "lambda_k3_nom      = 5000 N/m choice [1000, 4000]",
            "value-outside-choice",
        ),
        (
            "n_w          = 200 samples",
            "n_w          = 200 samples choice [2.5, 400]",
            "choice-out-of-domain",
        ),
        ("sample_time        = 2 ms", "sample_time        = 2 ms choice [1, 2000]", "choice-out-of-domain"),
        (
            "lambda_k3_nom      = 5000 N/m",
            "lambda_k3_nom      = 5000 N/m choice [0, 20000] log",
            "choice-log-nonpositive",
        ),
        ("tank_init          = 5 J", "tank_init          = 5 J choice [0.1, 10]", "choice-cross-check"),
    ];
    for (old, new, code) in cases {
        assert_eq!(errors(&[(old, new)]), [code], "{new}");
    }
    assert_eq!(errors(&[("fixed r_md = 1", "fixed r_md = 1 choice [1, 20]")]), ["choice-in-variant"]);
    assert_eq!(
        errors(&[("tank off", "tank off\n    set tank_init = 5 J choice [1, 9]")]),
        ["choice-in-variant"]
    );
    // A value that fails its own checks is reported alone, not its choice too.
    assert_eq!(
        errors(&[("r_md_init          = 1", "r_md_init          = -1 choice [1, 20]")]),
        ["out-of-domain"]
    );
}

#[test]
fn cross_checks_hold_at_each_end_of_a_choice_read_by_a_variant() {
    let both = |edit: (&str, &str)| {
        let c = crate::compile("small.fz", &edited(&[edit]));
        c.diagnostics.into_iter().filter(|d| d.is_error()).collect::<Vec<_>>()
    };
    // lambda_m3_init must lie in lambda_m3 = [2, 10] at both ends.
    let d = both(("lambda_m3_init     = 3 kg", "lambda_m3_init     = 3 kg choice [2, 12]"));
    assert_eq!(d.len(), 1, "one diagnostic for both variants: {d:?}");
    assert_eq!(d[0].code, "choice-cross-check");
    assert!(d[0].message.contains("upper end") && d[0].message.contains("(12 kg)"), "{}", d[0].message);
    // At the ends of the band it is inside (closed), so [0.2, 10] passes.
    program(&[("tank_init          = 5 J", "tank_init          = 5 J choice [0.2, 10]")]);
    // A block no variant uses is not cross-checked.
    let unused =
        edited(&[("params q {", "params unused {\n    tank_init = 5 J choice [0.1, 10]\n}\n\nparams q {")]);
    let c = crate::compile("small.fz", &unused);
    assert!(!c.has_errors(), "{:?}", c.diagnostics);
    // A variant's `set` replaces the block's value and its choice.
    let set = edited(&[
        ("tank_init          = 5 J", "tank_init          = 5 J choice [0.2, 10]"),
        ("    tank off", "    tank off\n    set tank_init = 1 J"),
    ]);
    assert!(!crate::compile("small.fz", &set).has_errors());
}

#[test]
fn every_choice_of_the_shipped_rules_has_a_reason_and_the_value_in_use() {
    let c = crate::compile("faac.fz", include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/../rules/faac.fz")));
    let p = c.program.expect("the shipped rules compile");
    let faac = p.variant("faac").expect("faac");
    for name in [
        "lambda_m3_init",
        "lambda_d3_init",
        "r_md_init",
        "lambda_s_init",
        "lambda_k3_nom",
        "lambda_m_trans",
        "lambda_d_trans",
        "lambda_k_trans",
        "tank_init",
        "aac_gain",
        "aac_stiffness_init",
    ] {
        let ch = p.choice(name).unwrap_or_else(|| panic!("{name} has no choice"));
        assert!(!ch.reason.is_empty(), "{name} has no reason");
        assert_eq!(faac.value(name), Some(ch.value), "{name}");
        assert!(ch.lo < ch.value || ch.value < ch.hi, "{name}: a range of one point");
    }
    // Δ_r comes from each scenario of the study (docs/study.md, "AAC's Δ_r"): no range here.
    assert!(p.choice("aac_ref_offset").is_none());
    let d = p.choice("lambda_d3_init").expect("lambda_d3_init");
    assert_eq!((d.lo, d.hi, d.log), (600.0, 20000.0, true));
    assert!(d.reason.starts_with("initial and nominal contact-axis mass and damping."), "{}", d.reason);
}
