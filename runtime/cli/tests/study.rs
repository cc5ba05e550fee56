//! End-to-end tests of the study (`--quick`-sized runs): every output file, the Table 9
//! comparison labels, and agreement of the compiled and reference engines.

use std::path::PathBuf;
use std::sync::Arc;

use faac_cli::study::engine::{compile_program, Engine};
use faac_cli::study::run::{run, Options, FIG_CONTROLLERS};
use faac_cli::study::{SHIPPED_RULES, SHIPPED_RULES_NAME};
use faac_control::plant::SensingCase;

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("faac-study-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn options(out: PathBuf, cases: Vec<SensingCase>, engine: Engine) -> Options {
    Options {
        out,
        cases,
        controllers: FIG_CONTROLLERS.iter().map(|s| (*s).to_string()).collect(),
        quick: true,
        engine,
        progress: false,
    }
}

#[test]
fn quick_study_writes_every_file_and_labels_table_9() {
    let out = temp_dir("e2e");
    let cases = vec![SensingCase::Ideal, SensingCase::Noisy, SensingCase::Filtered];
    let o = run(&options(out.clone(), cases, Engine::Compiled)).expect("the study runs");
    for f in &o.files {
        let meta = std::fs::metadata(out.join(f)).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        assert!(meta.len() > 0, "{} is empty", f.display());
    }
    for stem in
        ["fig_case_A", "fig_case_B", "fig_case_C", "fig8_aac1", "fig8_aac2", "fig8_faac_m", "fig8_faac"]
            .iter()
            .chain(&["map_mafm", "map_dmrfm", "map_rqsfm", "sweep_std", "sweep_overshoot", "sweep_losses"])
    {
        for ext in ["svg", "png"] {
            assert!(out.join(format!("plots/{stem}.{ext}")).is_file(), "{stem}.{ext} missing");
        }
    }
    for stem in ["mechanisms_coverage"] {
        for ext in ["svg", "png"] {
            assert!(out.join(format!("plots/{stem}.{ext}")).is_file(), "{stem}.{ext} missing");
        }
    }
    for f in ["mechanisms_activity.csv", "mechanisms_coverage.csv", "mechanisms.json"] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let activity = std::fs::read_to_string(out.join("mechanisms_activity.csv")).unwrap();
    assert_eq!(activity.lines().count(), 1 + o.mechanisms.activity.len(), "header + one line per run");
    for f in ["metrics.csv", "metrics.json", "polishing.csv", "sweep.csv", "sweep_summary.json"] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    assert_eq!(o.figs.len(), 3 * 3 * 3 * 2, "cases × controllers × stiffnesses × segments");
    assert_eq!(o.polish.len(), 4);
    assert_eq!(o.sweep.len(), 8);
    let md = std::fs::read_to_string(&o.report_md).unwrap();
    let html = std::fs::read_to_string(&o.report_html).unwrap();
    for text in [&md, &html] {
        assert!(text.contains("paper, hardware"), "paper column label");
        assert!(text.contains("this project, simulation"), "our column label");
        assert!(text.contains("11.28"), "the paper's AAC 2 STD is quoted");
        assert!(text.contains("Mechanisms") && text.contains("Universe coverage"), "mechanisms section");
    }
    assert!(html.contains("data:image/png;base64,"), "figures embedded");
    assert!(!html.contains("src=\"plots/"), "self-contained");
    let metrics: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    assert_eq!(metrics.as_array().map(Vec::len), Some(o.figs.len()));
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn compiled_and_reference_engines_give_the_same_metrics() {
    let program =
        Arc::new(compile_program(SHIPPED_RULES_NAME, SHIPPED_RULES).expect("shipped rules compile"));
    let cases = vec![SensingCase::Filtered];
    let a = run(&options(temp_dir("compiled"), cases.clone(), Engine::Compiled)).unwrap();
    let b = run(&options(temp_dir("reference"), cases, Engine::Reference(program))).unwrap();
    // Tolerance: 1e-6 N on forces, 1e-6 % on overshoot (the engines may differ in the last bits
    // of a defuzzified value, which the closed loop can amplify slightly).
    let close = |x: f64, y: f64| (x.is_nan() && y.is_nan()) || (x - y).abs() <= 1e-6 * (1.0 + x.abs());
    let pairs = a.figs.iter().map(|r| (&r.m, &r.controller)).zip(b.figs.iter().map(|r| &r.m));
    let pairs =
        pairs.chain(a.polish.iter().map(|r| (&r.m, &r.controller)).zip(b.polish.iter().map(|r| &r.m)));
    let mut n = 0;
    for ((x, name), y) in pairs {
        for (u, v) in [
            (x.overshoot_pct, y.overshoot_pct),
            (x.ss_mean_error, y.ss_mean_error),
            (x.ss_std, y.ss_std),
            (x.max_abs_error, y.max_abs_error),
            (x.min_force, y.min_force),
            (x.max_force, y.max_force),
            (x.force_std, y.force_std),
        ] {
            assert!(close(u, v), "{name}: {u} vs {v}");
        }
        assert_eq!(x.contact_losses, y.contact_losses, "{name}");
        assert_eq!(x.diverged, y.diverged, "{name}");
        n += 1;
    }
    assert_eq!(n, a.figs.len() + a.polish.len());
    for (x, y) in a.sweep.iter().zip(&b.sweep) {
        assert!(close(x.median_ss_std, y.median_ss_std), "{}", x.controller);
        assert_eq!(x.contact_losses, y.contact_losses, "{}", x.controller);
    }
}

/// A tank of 1e308 J passes the checks but overflows in the first step: every run of a
/// variant with the tank is diverged (not NaN metrics with `diverged = false`), and the report
/// says so instead of printing numbers.
#[test]
fn a_non_finite_simulation_is_diverged_in_the_metrics_and_the_report() {
    let rules = SHIPPED_RULES
        .replace("tank_max     = 10 J", "tank_max     = 1e308 J")
        .replace("tank_init       = 5 J", "tank_init       = 1e308 J");
    assert_ne!(rules, SHIPPED_RULES, "the tank values were replaced");
    let program = Arc::new(compile_program("huge_tank.fz", &rules).expect("1e308 J is accepted"));
    let out = temp_dir("huge-tank");
    let o = run(&options(out.clone(), vec![SensingCase::Ideal], Engine::Reference(program))).unwrap();
    let faac: Vec<_> = o.figs.iter().filter(|r| r.controller == "faac").collect();
    assert!(!faac.is_empty());
    assert!(faac.iter().all(|r| r.m.diverged), "every FAAC segment diverged");
    assert!(o.figs.iter().filter(|r| r.controller == "aac1").all(|r| !r.m.diverged), "AAC has no tank");
    assert!(o.polish.iter().find(|r| r.controller == "faac").is_some_and(|r| r.m.diverged));
    let md = std::fs::read_to_string(&o.report_md).unwrap();
    let faac_row = md.lines().find(|l| l.starts_with("| FAAC |")).expect("a FAAC row");
    assert!(faac_row.contains("| diverged |") && faac_row.ends_with("| yes |"), "{faac_row}");
    let _ = std::fs::remove_dir_all(&out);
}
