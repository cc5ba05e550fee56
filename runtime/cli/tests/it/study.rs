//! End-to-end tests of the study (`--quick`-sized runs): every output file, the Table 9
//! comparison labels, and agreement of the compiled and reference engines.

use std::path::PathBuf;
use std::sync::Arc;

use faac_cli::engine::{Engine, Rules};
use faac_cli::engine::{SHIPPED_RULES, SHIPPED_RULES_NAME};
use faac_cli::study::run::run;
use faac_cli::study::setup::bench::FIG_CONTROLLERS;
use faac_cli::study::setup::options::{Options, SensitivityRun};
use faac_cli::study::setup::provenance::sha256_hex;
use faac_cli::study::setup::scenarios::Setup;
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
        sensitivity: SensitivityRun::Off,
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
            .chain(&["sweep_ke_std", "sweep_ke_overshoot"])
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
    for f in [
        "mechanisms_activity.csv",
        "mechanisms_activity_summary.csv",
        "mechanisms_coverage.csv",
        "mechanisms_combos.csv",
        "mechanisms_combos_summary.csv",
        "mechanisms.json",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let lines = |f: &str| std::fs::read_to_string(out.join(f)).unwrap().lines().count();
    let m = &o.mechanisms;
    assert_eq!(lines("mechanisms_activity.csv"), 1 + m.activity.len(), "header + one line per run");
    assert_eq!(m.activity.len(), m.scenarios.len() * 10 * m.seeds.len(), "every scenario × variant × seed");
    assert_eq!(m.seeds, Setup::new(true).seeds(), "the mechanisms runs use the study's paired seeds");
    assert_eq!(
        lines("mechanisms_activity_summary.csv"),
        1 + m.scenarios.len() * 10,
        "one per scenario × variant"
    );
    assert_eq!(
        lines("mechanisms_combos_summary.csv"),
        1 + m.scenarios.len() * 7,
        "one per scenario × combination"
    );
    for f in ["metrics.csv", "metrics.json", "polishing.csv", "sweep.csv", "sweep_summary.json"] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let variants = faac_control::variants::names();
    assert_eq!(variants.len(), 10, "{variants:?}");
    let seeds = Setup::new(true).seeds().len();
    assert!(seeds >= 2, "the noisy runs repeat on several seeds");
    // Case A is noise-free and runs once; Cases B and C on every seed.
    let runs = 1 + 2 * seeds;
    assert_eq!(o.figs.len(), runs * 10 * 3 * 2, "case runs × variants × stiffnesses × segments");
    assert_eq!(o.polish.len(), 10 * seeds, "every variant polishes on every seed");
    assert_eq!(o.sweep.len(), 10, "every variant in the sweep");
    assert!(o.sweep.iter().zip(&variants).all(|(s, v)| s.controller == *v), "file order");
    let md = std::fs::read_to_string(&o.report_md).unwrap();
    let html = std::fs::read_to_string(&o.report_html).unwrap();
    for text in [&md, &html] {
        assert!(text.contains("paper, hardware"), "paper column label");
        assert!(text.contains("this project, simulation"), "our column label");
        assert!(text.contains("11.28"), "the paper's AAC 2 STD is quoted");
        assert!(text.contains("Mechanisms") && text.contains("Universe coverage"), "mechanisms section");
        assert!(
            text.contains("Where RQ-SFM acts") && text.contains("Where a tank gate closes"),
            "regime part"
        );
    }
    assert!(html.contains("data:image/png;base64,"), "figures embedded");
    assert!(!html.contains("src=\"plots/"), "self-contained");
    let metrics: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    assert_eq!(metrics["rows"].as_array().map(Vec::len), Some(o.figs.len()));
    let sha = sha256_hex(SHIPPED_RULES);
    assert_eq!(metrics["provenance"]["rules_sha256"], sha.as_str());
    assert_eq!(metrics["provenance"]["engine"], "compiled");
    let _ = std::fs::remove_dir_all(&out);
}

/// README's ablation workflow: a variant added to a copy of the rules runs in every experiment,
/// and every output names the file and its SHA-256.
#[test]
fn a_new_variant_runs_everywhere_and_outputs_name_its_rules() {
    let text = format!("{SHIPPED_RULES}\nvariant mine : faac {{\n    tank off\n}}\n");
    let rules = Arc::new(Rules::compile("my.fz", &text).expect("the edited rules compile"));
    let out = temp_dir("mine");
    let mut opts = options(out.clone(), vec![SensingCase::Filtered], Engine::Reference(rules));
    opts.controllers = vec!["mine".into(), "faac".into()];
    let o = run(&opts).expect("the study runs with a new variant");
    assert!(o.figs.iter().any(|r| r.controller == "mine"));
    assert!(o.polish.iter().any(|r| r.controller == "mine"));
    assert!(o.sweep.iter().any(|s| s.controller == "mine" && s.runs > 0));
    let sha = sha256_hex(&text);
    assert_ne!(sha, sha256_hex(SHIPPED_RULES));
    for f in [
        "metrics.csv",
        "polishing.csv",
        "sweep.csv",
        "metrics.json",
        "polishing.json",
        "sweep_summary.json",
        "setup.json",
        "report.md",
        "traces/polish_mine.csv",
    ] {
        let body = std::fs::read_to_string(out.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert!(body.contains(&sha), "{f} lacks the rules' SHA-256");
        assert!(body.contains("my.fz"), "{f} lacks the rules' path");
    }
    let setup: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("setup.json")).unwrap()).unwrap();
    assert_eq!(setup["provenance"]["engine"], "reference");
    assert!(setup["provenance"]["variants"].as_array().unwrap().iter().any(|v| v == "mine"));
    assert!(setup["fig_duration"].is_number(), "the setup's own fields stay at the top level");
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn an_undeclared_controller_is_refused_with_the_declared_ones() {
    let mut opts = options(temp_dir("unknown"), vec![SensingCase::Ideal], Engine::Compiled);
    opts.controllers = vec!["nope".into()];
    let err = run(&opts).expect_err("refused").to_string();
    assert!(err.contains("unknown controller `nope`") && err.contains("faac_cb3"), "{err}");
}

#[test]
fn compiled_and_reference_engines_give_the_same_metrics() {
    let program = Arc::new(Rules::compile(SHIPPED_RULES_NAME, SHIPPED_RULES).expect("shipped rules compile"));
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
        .replace("tank_init       = 5 J            choice [0.2, 10] lin", "tank_init       = 1e308 J");
    assert!(
        rules.contains("tank_max     = 1e308 J") && rules.contains("tank_init       = 1e308 J"),
        "both replaced"
    );
    let program = Arc::new(Rules::compile("huge_tank.fz", &rules).expect("1e308 J is accepted"));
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

/// A study split into two shards and merged writes the same sweep, sensitivity points,
/// scenario map and summaries as one run, byte for byte.
#[test]
fn two_shards_merged_equal_one_run() {
    use faac_cli::study::merge::{merge, run_shard};
    use faac_cli::study::setup::shard::Shard;
    let cases = vec![SensingCase::Ideal, SensingCase::Noisy];
    let mut one = options(temp_dir("one"), cases.clone(), Engine::Compiled);
    one.sensitivity = SensitivityRun::Full;
    run(&one).expect("the unsharded run");
    let mut parts = Vec::new();
    for k in 1..=2 {
        let mut o = one.clone();
        o.out = temp_dir(&format!("shard{k}"));
        run_shard(&o, Shard { k, n: 2 }).expect("a shard runs");
        parts.push(o.out);
    }
    let merged = temp_dir("merged");
    // Given in the wrong order: merge sorts the parts.
    merge(&[parts[1].clone(), parts[0].clone()], merged.clone(), false).expect("the parts merge");
    for f in [
        "sweep.csv",
        "sweep_summary.json",
        "sensitivity.csv",
        "sensitivity_summary.json",
        "sensitivity_morris.csv",
        "sensitivity_sobol.csv",
        "sensitivity_box.csv",
        "scenario_map.csv",
        "metrics.csv",
        "polishing.csv",
        "claims.csv",
    ] {
        let a = std::fs::read_to_string(one.out.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        let b = std::fs::read_to_string(merged.join(f)).unwrap_or_else(|e| panic!("merged {f}: {e}"));
        assert!(a == b, "{f} differs after the merge");
    }
    // Each shard ran part of the sweep, not all of it.
    let rows = |d: &PathBuf| std::fs::read_to_string(d.join("sweep.csv")).unwrap().lines().count() - 1;
    assert_eq!(rows(&parts[0]) + rows(&parts[1]), rows(&one.out));
    assert!(rows(&parts[0]) > 0 && rows(&parts[1]) > 0);
    // A part missing, or a part of another run, is refused.
    let err = merge(&parts[..1], temp_dir("merged-missing"), false).expect_err("part 2 missing").to_string();
    assert!(err.contains("every part 1..=2"), "{err}");
    let mut other = one.clone();
    other.quick = false;
    other.out = temp_dir("other");
    std::fs::create_dir_all(&other.out).unwrap();
    let manifest = std::fs::read_to_string(parts[1].join("shard.json"))
        .unwrap()
        .replace("\"quick\": true", "\"quick\": false");
    std::fs::write(other.out.join("shard.json"), manifest).unwrap();
    let err = merge(&[parts[0].clone(), other.out.clone()], temp_dir("merged-other"), false)
        .expect_err("another run")
        .to_string();
    assert!(err.contains("not parts of one run: a --quick run merged with a full run"), "{err}");
    for d in parts.iter().chain([&one.out, &merged, &other.out]) {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// The sensitivity baseline re-runs the claim controllers on the declared values: its verdicts
/// are those of the report's results; every design of the global sensitivity ran, and the
/// indices and box fractions are written.
#[test]
fn the_sensitivity_baseline_reproduces_the_claims_and_every_design_runs() {
    let mut o = options(
        temp_dir("baseline"),
        vec![SensingCase::Ideal, SensingCase::Noisy, SensingCase::Filtered],
        Engine::Compiled,
    );
    o.sensitivity = SensitivityRun::Full;
    let out = run(&o).unwrap();
    let claims = faac_cli::study::analysis::claims::evaluate(&out.figs, &out.polish);
    let csv = std::fs::read_to_string(o.out.join("sensitivity.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let baseline: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(baseline[0], "baseline");
    for v in &claims {
        let col = header.iter().position(|h| *h == v.claim.id).unwrap();
        let want = v.verdict.map_or("", |v| v.label());
        // A label with a parenthesis is quoted by the CSV writer only when it holds a comma.
        assert_eq!(baseline[col], want, "{}", v.claim.id);
    }
    let designs: Vec<&str> = csv.lines().skip(1).map(|l| l.split(',').next().unwrap()).collect();
    for d in ["baseline", "morris", "box", "sobol", "grid"] {
        assert!(designs.contains(&d), "design {d} missing");
    }
    for f in ["sensitivity_morris.csv", "sensitivity_sobol.csv", "sensitivity_box.csv"] {
        let text = std::fs::read_to_string(o.out.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert!(text.lines().count() > 1, "{f} has no rows");
    }
    let md = std::fs::read_to_string(&out.report_md).unwrap();
    assert!(md.contains("## Open choices: global sensitivity of each claim"));
    assert!(md.contains("Morris screening") && md.contains("Sobol' indices"));
    assert!(md.contains("polish_speed") && md.contains("## Scenario map"));
    assert!(md.contains("`tuned`"), "arm (e) runs under --sensitivity");
    assert!(o.out.join("plots/sensitivity_grid.png").is_file());
    let _ = std::fs::remove_dir_all(&o.out);
}

/// The fairness arms: the literal arm is the study's own Table 9, Δ_r from the rules moves only
/// AAC, the rules move FAAC, their values are critical damping, and every claim is measured
/// under every arm in claims.csv.
#[test]
fn the_fairness_arms_run_beside_the_literal_values() {
    let out = temp_dir("fair");
    let cases = vec![SensingCase::Ideal, SensingCase::Noisy, SensingCase::Filtered];
    run(&options(out.clone(), cases, Engine::Compiled)).expect("the study runs");
    let csv = |f: &str| -> Vec<Vec<String>> {
        let mut r = csv::Reader::from_path(out.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        r.records().map(|x| x.unwrap().iter().map(String::from).collect()).collect()
    };
    let polishing = csv("polishing.csv");
    let fair = csv("fairness.csv");
    let row = |setting: &str, c: &str| -> Vec<String> {
        fair.iter()
            .find(|r| r[0] == setting && r[1] == c && r[2] == "1")
            .unwrap_or_else(|| panic!("{setting} {c} missing"))[3..]
            .to_vec()
    };
    let seeds = polishing.iter().filter(|r| r[0] == "faac").count();
    assert!(seeds >= 2, "the polishing pass repeats on several seeds");
    assert_eq!(fair.len(), 5 * 4 * seeds, "five settings × the four claim controllers × the seeds");
    for c in ["aac1", "aac2", "faac_m", "faac"] {
        let ours = polishing.iter().find(|r| r[0] == c && r[1] == "1").expect("polishing row")[3..].to_vec();
        assert_eq!(row("literal", c), ours, "{c}: the literal arm is the study's result");
    }
    // Δ_r is read by the AAC law only.
    assert_eq!(row("rules_offset", "faac"), row("literal", "faac"));
    assert_ne!(row("rules_offset", "aac1"), row("literal", "aac1"));
    // The rules change FAAC's initial damping; (c) also AAC's; (b) and (d) leave AAC's stated one.
    assert_ne!(row("rule_faac", "faac"), row("literal", "faac"));
    assert_ne!(row("rule_all", "aac1"), row("rule_faac", "aac1"));
    assert_eq!(row("agnostic", "aac2")[..], row("rule_faac", "aac2")[..], "(b) and (d) treat AAC alike");
    let values = csv("fairness_values.csv");
    assert_eq!(values.len(), 3 * 4, "three arms × (three Figs. 4–6 columns and the polishing panel)");
    for v in &values {
        let (k, d): (f64, f64) = (v[2].parse().unwrap(), v[3].parse().unwrap());
        assert!((d - 2.0 * (3.0 * k).sqrt()).abs() < 1e-9 * d, "ζ = 1 at λ_M,3(0) = 3 kg: {v:?}");
        if v[0] == "agnostic" {
            assert_eq!(k, 1e4, "one k_e for every column");
        }
        assert_eq!(v[6].is_empty(), v[0] != "rule_all", "only (c) sets AAC's damping: {v:?}");
    }
    let claims = csv("claims.csv");
    let n = faac_cli::study::analysis::claims::CLAIMS.len();
    assert_eq!(claims.len(), 5 * n, "every claim under every setting");
    assert_eq!(&claims[0][..2], ["t9_std", "literal"]);
    let arms = csv("fairness_arms.csv");
    assert!(arms.iter().all(|a| a[2].len() >= 7), "each arm names the commit its rule was fixed at");
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("Fairness: the claims under five arms"), "report section");
    assert!(md.contains("Normal velocity each scenario demands"), "demand table");
    let first = md.find("## Results").expect("the results section");
    assert!(first < md.find("## About this report").unwrap(), "the results come first");
    let _ = std::fs::remove_dir_all(&out);
}

/// Copies the folder `from` to `to` (flat but for nothing: shard folders have no subfolders
/// with data).
fn copy_dir(from: &std::path::Path, to: &std::path::Path) {
    let _ = std::fs::remove_dir_all(to);
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        if e.file_type().unwrap().is_file() {
            std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
        }
    }
}

/// Rewrites `dir/name` with `edit` and records the new content in `dir/manifest.json`, as a
/// shard of another (buggy) build would have: the file is consistent with its manifest, so
/// only the check of every row against its job can catch it.
fn rewrite_recorded(dir: &std::path::Path, name: &str, edit: impl FnOnce(&str) -> String) {
    let text = edit(&std::fs::read_to_string(dir.join(name)).unwrap());
    std::fs::write(dir.join(name), &text).unwrap();
    let path = dir.join("manifest.json");
    let mut m: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let rec = m["files"].as_array_mut().unwrap().iter_mut().find(|f| f["path"] == name).unwrap();
    rec["sha256"] = sha256_hex(&text).into();
    rec["bytes"] = text.len().into();
    rec["rows"] = (text.lines().count() - 1).into();
    std::fs::write(&path, serde_json::to_string_pretty(&m).unwrap()).unwrap();
}

/// Every mismatch class of a merge is named, and refused before anything is written: a part
/// missing, a part given twice, parts of different splits (1/2 with 1/3), quick against full,
/// a file changed after its shard wrote it, a file missing, a row missing or duplicated (the
/// file consistent with its manifest), `--out` one of the inputs or inside one. A byte-order
/// mark an editor added to a CSV file is dropped, and such parts merge.
#[test]
fn a_merge_names_every_mismatch_and_writes_nothing() {
    use faac_cli::study::merge::{merge, run_shard};
    use faac_cli::study::setup::shard::Shard;
    let base = temp_dir("merge-classes");
    std::fs::create_dir_all(&base).unwrap();
    let o = options(PathBuf::new(), vec![SensingCase::Ideal], Engine::Compiled);
    let shard = |tag: &str, k, n| {
        let mut x = o.clone();
        x.out = base.join(tag);
        run_shard(&x, Shard { k, n }).expect("a shard runs");
        x.out
    };
    let (a1, a2, b1) = (shard("a1", 1, 2), shard("a2", 2, 2), shard("b1", 1, 3));
    let out = base.join("out");
    let refuse = |dirs: &[&PathBuf]| {
        let dirs: Vec<PathBuf> = dirs.iter().map(|d| (*d).clone()).collect();
        let err = merge(&dirs, out.clone(), false).expect_err("refused").to_string();
        assert!(!out.exists(), "nothing written before refusing: {err}");
        err
    };
    let err = refuse(&[&a1]);
    assert!(err.contains("every part 1..=2: part 2/2 missing"), "{err}");
    let err = refuse(&[&a1, &b1]);
    assert!(err.contains("part 1/2 merged with part 1/3"), "{err}");
    let a1_again = base.join("a1-again");
    copy_dir(&a1, &a1_again);
    let err = refuse(&[&a1, &a1_again, &a2]);
    assert!(err.contains("part 1/2 given twice"), "{err}");
    let edited = base.join("edited");
    let fresh = || copy_dir(&a2, &edited);
    fresh();
    let shard_json = std::fs::read_to_string(edited.join("shard.json")).unwrap();
    std::fs::write(edited.join("shard.json"), shard_json.replace("\"quick\": true", "\"quick\": false"))
        .unwrap();
    let err = refuse(&[&a1, &edited]);
    assert!(err.contains("a --quick run merged with a full run"), "{err}");
    fresh();
    let sweep = std::fs::read_to_string(edited.join("sweep.csv")).unwrap();
    std::fs::write(edited.join("sweep.csv"), sweep.replacen(",false,", ",true,", 1)).unwrap();
    let err = refuse(&[&a1, &edited]);
    assert!(err.contains("sweep.csv was changed after its shard wrote it"), "{err}");
    fresh();
    std::fs::remove_file(edited.join("sweep.csv")).unwrap();
    let err = refuse(&[&a1, &edited]);
    assert!(err.contains("cannot read") && err.contains("sweep.csv"), "{err}");
    fresh();
    rewrite_recorded(&edited, "sweep.csv", |t| {
        let mut lines: Vec<&str> = t.lines().collect();
        lines.remove(2);
        lines.join("\n") + "\n"
    });
    let err = refuse(&[&a1, &edited]);
    assert!(err.contains("sweep.csv: row 2 is") && err.contains("a row missing"), "{err}");
    fresh();
    rewrite_recorded(&edited, "sweep.csv", |t| {
        let mut lines: Vec<&str> = t.lines().collect();
        lines.insert(2, lines[1]);
        lines.join("\n") + "\n"
    });
    let err = refuse(&[&a1, &edited]);
    assert!(err.contains("a row duplicated"), "{err}");
    fresh();
    rewrite_recorded(&edited, "sweep.csv", |t| {
        let lines: Vec<&str> = t.lines().collect();
        lines[..lines.len() - 1].join("\n") + "\n"
    });
    let err = refuse(&[&a1, &edited]);
    assert!(err.contains("1 row(s) missing from"), "{err}");
    // --out one of the inputs, or inside one: refused by `faac study merge` before reading.
    let manifest_before = std::fs::read(a1.join("manifest.json")).unwrap();
    for (target, what) in [(a1.clone(), "is the input"), (a1.join("merged"), "is inside the input")] {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_faac"))
            .args(["study", "merge"])
            .arg(&a1)
            .arg(&a2)
            .arg("--out")
            .arg(&target)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains(what), "{err}");
    }
    assert_eq!(std::fs::read(a1.join("manifest.json")).unwrap(), manifest_before);
    assert!(!a1.join("merged").exists());
    // An editor's byte-order mark is dropped; the parts merge.
    fresh();
    let sweep = std::fs::read(edited.join("sweep.csv")).unwrap();
    std::fs::write(edited.join("sweep.csv"), [&b"\xef\xbb\xbf"[..], &sweep].concat()).unwrap();
    merge(&[a1.clone(), edited.clone()], out.clone(), false).expect("a BOM is no change");
    let _ = std::fs::remove_dir_all(&base);
}

/// A variant with `fixed lambda_m3 = 1e-300 kg` diverges on the polishing path. The plant's
/// surface lookup panicked on the NaN position ("attempt to subtract with overflow",
/// plant.rs); now the simulation ends and the run is diverged.
#[test]
fn a_diverging_variant_is_a_diverged_run_not_a_crash() {
    use faac_cli::study::setup::scenarios::{polish_scenario, Setup};
    let rules = format!("{SHIPPED_RULES}\nvariant tiny : faac {{\n    fixed lambda_m3 = 1e-300 kg\n}}\n");
    let rules = Rules::compile("tiny.fz", &rules).expect("1e-300 kg is accepted");
    let cfg = faac_cli::reference::config_from_program(&rules.program, "tiny").expect("the variant");
    let setup = Setup::new(true);
    let tr = faac_control::sim::simulate(&cfg, &polish_scenario(&setup, cfg.params.sample_time, setup.seed));
    assert!(!tr.finite_over(0..tr.f_true.len()), "the run diverges");
}
