//! What a run folder holds besides the trace, read back as a user's tools read it: the MCAP
//! file (with the `mcap` crate, as Foxglove and PlotJuggler open it) holds every row and field
//! of `trace.csv`, bit for bit, on channels with their JSON schemas; and `faac replay`
//! reproduces a lockstep run's commands bit for bit with the recorded controller, differs with
//! another variant, and refuses a damaged run folder with a positioned diagnostic.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;
use std::time::Duration;

use faac_ur::robot::task::{TraceRow, TraceRows, COLUMNS};

use crate::run_process::{metrics, rig, run, Rig, FAAC};

/// A short lockstep run (1.2 s of approach and polish, 0.2 s of retract) with the part 0.5 mm
/// below the tool, so that contact comes early and the adaptation moves: its output folder.
fn short_run(name: &str) -> (Rig, std::path::PathBuf) {
    short_run_with(name, &[])
}

/// [`short_run`] with `faac run`'s `extra` arguments.
fn short_run_with(name: &str, extra: &[&str]) -> (Rig, std::path::PathBuf) {
    let rig = rig(name, &["--lockstep", "--surface-z", "0.1995"]);
    let text = std::fs::read_to_string(&rig.config).unwrap();
    let short = text.replace("duration = 8.0", "duration = 1.2").replace("duration = 2.0", "duration = 0.2");
    std::fs::write(&rig.config, short).unwrap();
    let (status, err) = run(&rig, "out", extra).finish(Duration::from_secs(120));
    assert_eq!(status.code(), Some(0), "{err}");
    let out = rig.dir.join("out");
    assert_eq!(metrics(&out)["outcome"], "completed");
    (rig, out)
}

/// Every row of `trace.csv`.
fn trace_rows(out: &Path) -> Vec<TraceRow> {
    let mut rows = TraceRows::open(out.join("trace.csv")).unwrap();
    let mut all = Vec::new();
    let mut row = TraceRow::default();
    while rows.next_row(&mut row).unwrap() {
        all.push(row.clone());
    }
    all
}

/// The messages of one channel: its schema's JSON and each message as JSON with its log time.
#[derive(Default)]
struct Topic {
    schema_encoding: String,
    message_encoding: String,
    schema: serde_json::Value,
    messages: Vec<(u64, serde_json::Map<String, serde_json::Value>)>,
}

fn read_mcap(path: &Path) -> BTreeMap<String, Topic> {
    let bytes = std::fs::read(path).unwrap();
    let mut topics: BTreeMap<String, Topic> = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let t = topics.entry(m.channel.topic.clone()).or_default();
        if t.messages.is_empty() {
            let schema = m.channel.schema.as_ref().expect("every channel has a schema");
            t.schema_encoding = schema.encoding.clone();
            t.message_encoding = m.channel.message_encoding.clone();
            t.schema = serde_json::from_slice(&schema.data).unwrap();
        }
        let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
        t.messages.push((m.log_time, v.as_object().unwrap().clone()));
    }
    assert!(mcap::Summary::read(&bytes).unwrap().is_some(), "the MCAP has its summary (a whole file)");
    topics
}

/// A CSV field and the MCAP's value for it are the same: bits for numbers, 0/1 for booleans.
fn same(csv: f64, json: &serde_json::Value) -> bool {
    match json {
        serde_json::Value::Bool(b) => csv == f64::from(u8::from(*b)),
        serde_json::Value::Number(n) => n.as_f64().is_some_and(|v| v.to_bits() == csv.to_bits()),
        serde_json::Value::Null => !csv.is_finite(),
        _ => false,
    }
}

#[test]
fn the_mcap_holds_every_row_of_the_trace_bit_for_bit() {
    let (_rig, out) = short_run("mcap");
    let rows = trace_rows(&out);
    assert!(rows.len() > 1000, "{} rows", rows.len());
    let topics = read_mcap(&out.join("trace.mcap"));
    let names: Vec<&str> = topics.keys().map(String::as_str).collect();
    assert_eq!(names, ["/adaptation", "/events", "/force", "/pose", "/tank", "/timing"]);
    // Each channel has its JSON schema; every message has exactly the schema's fields, each of its type.
    for (topic, t) in &topics {
        assert_eq!(
            (t.schema_encoding.as_str(), t.message_encoding.as_str()),
            ("jsonschema", "json"),
            "{topic}"
        );
        let props = t.schema["properties"].as_object().unwrap();
        let mut required: Vec<&str> =
            t.schema["required"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
        required.sort_unstable();
        let mut fields: Vec<&str> = props.keys().map(String::as_str).collect();
        fields.sort_unstable();
        assert_eq!(required, fields, "{topic}: every field is required");
        assert_eq!(t.schema["type"], "object");
        for (_, m) in &t.messages {
            let mut keys: Vec<&str> = m.keys().map(String::as_str).collect();
            let mut want: Vec<&str> = props.keys().map(String::as_str).collect();
            keys.sort_unstable();
            want.sort_unstable();
            assert_eq!(keys, want, "{topic}");
            for (k, v) in m {
                // A number's type is `["number", "null"]` (null: not finite).
                let ty = props[k]["type"].as_str().unwrap_or("number");
                let ok = match ty {
                    "number" => {
                        props[k]["type"] == serde_json::json!(["number", "null"])
                            && (v.is_number() || v.is_null())
                    }
                    "integer" => v.is_u64(),
                    "boolean" => v.is_boolean(),
                    "string" => v.is_string(),
                    _ => false,
                };
                assert!(ok, "{topic}.{k} = {v} is not a {ty}");
            }
        }
    }
    // Every column of the trace is a field of a channel; every row is one message per channel.
    let signal: Vec<&String> = topics.keys().filter(|t| *t != "/events").collect();
    let mut covered = vec![false; COLUMNS.len()];
    for topic in signal {
        let t = &topics[topic];
        assert_eq!(t.messages.len(), rows.len(), "{topic}: a message per row");
        for (row, (log_time, m)) in rows.iter().zip(&t.messages) {
            let time = (row.values[1] * 1e9).round() as u64;
            assert_eq!(*log_time, time, "{topic}: log time is the cycle clock");
            for (i, name) in COLUMNS.iter().enumerate() {
                let Some(v) = m.get(*name) else { continue };
                covered[i] = true;
                if *name == "phase_name" {
                    assert_eq!(v.as_str(), Some(row.phase_name.as_str()), "{topic} cycle {}", row.values[0]);
                } else {
                    assert!(
                        same(row.values[i], v),
                        "{topic}.{name} at cycle {}: csv {} mcap {v}",
                        row.values[0],
                        row.values[i]
                    );
                }
            }
        }
    }
    let missing: Vec<&str> = COLUMNS.iter().zip(&covered).filter(|(_, c)| !**c).map(|(n, _)| *n).collect();
    assert!(missing.is_empty(), "trace columns on no channel: {missing:?}");
    // The events: each phase's start at its first cycle, contact made, the end with the outcome.
    let events = &topics["/events"].messages;
    let starts: Vec<(u64, &str)> = events
        .iter()
        .filter(|(_, m)| m["event"] == "phase_start")
        .map(|(_, m)| (m["cycle"].as_u64().unwrap(), m["phase_name"].as_str().unwrap()))
        .collect();
    assert_eq!(starts, [(0, "approach"), (600, "polish"), (1200, "retract")]);
    assert!(events.iter().any(|(_, m)| m["event"] == "contact"), "contact is an event");
    let (_, end) = events.last().unwrap();
    assert_eq!((end["event"].as_str(), end["detail"].as_str()), (Some("end"), Some("completed")));
    // The manifest lists the MCAP and the replay record.
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    let files: Vec<&str> =
        manifest["files"].as_array().unwrap().iter().map(|f| f["path"].as_str().unwrap()).collect();
    for f in ["trace.csv", "trace.mcap", "metrics.json", "replay.json", "run.toml"] {
        assert!(files.contains(&f), "{f} not in the manifest: {files:?}");
    }
}

/// `faac replay` with `args`; its status, stdout and stderr.
fn replay(args: &[&std::ffi::OsStr]) -> (Option<i32>, String, String) {
    let o = Command::new(FAAC).arg("replay").args(args).output().unwrap();
    (o.status.code(), String::from_utf8_lossy(&o.stdout).into(), String::from_utf8_lossy(&o.stderr).into())
}

/// `replay.csv`'s columns `<q>_rec` and `<q>_rep` of every row, as text.
fn side_by_side(csv: &str) -> (Vec<String>, Vec<Vec<String>>) {
    let mut lines = csv.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    (header, lines.map(|l| l.split(',').map(String::from).collect()).collect())
}

#[test]
fn replay_reproduces_a_lockstep_run_bit_for_bit_and_another_variant_differs() {
    let (rig, out) = short_run("replay");
    let rows = trace_rows(&out);
    let same_dir = rig.dir.join("same");
    let (status, stdout, err) = replay(&[out.as_os_str(), "--out".as_ref(), same_dir.as_os_str()]);
    assert_eq!(status, Some(0), "{err}");
    assert!(stdout.contains("replayed `faac` (compiled)"), "{stdout}");
    let csv = std::fs::read_to_string(same_dir.join("replay.csv")).unwrap();
    let (header, data) = side_by_side(&csv);
    assert_eq!(data.len(), rows.len());
    let pairs: Vec<(usize, usize)> = header
        .iter()
        .enumerate()
        .filter(|(_, h)| h.ends_with("_rec"))
        .map(|(i, h)| (i, header.iter().position(|g| *g == h.replace("_rec", "_rep")).unwrap()))
        .collect();
    assert_eq!(pairs.len(), 13, "x_c, y_c, z_c, five parameters, the tank, its three gates, contact");
    for (line, row) in data.iter().enumerate() {
        for &(rec, rep) in &pairs {
            let (a, b): (f64, f64) = (row[rec].parse().unwrap(), row[rep].parse().unwrap());
            assert_eq!(
                a.to_bits(),
                b.to_bits(),
                "line {} column {}: {} vs {}",
                line + 2,
                header[rec],
                row[rec],
                row[rep]
            );
        }
    }
    // The recorded columns are the trace's, bit for bit.
    let x_c = faac_ur::robot::task::column_index("x_c").unwrap();
    for (row, r) in data.iter().zip(&rows) {
        assert_eq!(row[pairs[0].0].parse::<f64>().unwrap().to_bits(), r.values[x_c].to_bits());
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(same_dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["bit_identical"], true, "{summary}");
    // A second replay into the same folder is refused; the first is left whole.
    let (status, _, err) = replay(&[out.as_os_str(), "--out".as_ref(), same_dir.as_os_str()]);
    assert_eq!(status, Some(2), "{err}");
    assert!(err.contains("already holds results (replay.csv"), "{err}");
    assert_eq!(std::fs::read_to_string(same_dir.join("replay.csv")).unwrap(), csv);
    // Into the run folder itself: refused, even with --force.
    let (status, _, err) = replay(&[out.as_os_str(), "--out".as_ref(), out.as_os_str(), "--force".as_ref()]);
    assert_eq!(status, Some(2), "{err}");
    assert!(err.contains("is the run folder"), "{err}");
    // Another variant over the same measurements: DMRFM off, so r_MD stays and λ_M,3 follows.
    let other = rig.dir.join("other");
    let (status, stdout, err) = replay(&[
        out.as_os_str(),
        "--controller".as_ref(),
        "faac_no_dmrfm".as_ref(),
        "--out".as_ref(),
        other.as_os_str(),
    ]);
    assert_eq!(status, Some(0), "{err}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(other.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["bit_identical"], false, "{stdout}");
    let r_md =
        summary["summary"]["differences"].as_array().unwrap().iter().find(|d| d["name"] == "r_md").unwrap();
    assert!(r_md["max_abs_diff"].as_f64().unwrap() > 0.0, "{stdout}");
}

/// A damaged run folder: each fault is a positioned diagnostic (file:line:column, the text, a
/// hint), status 2, no panic, and nothing is written.
#[test]
fn replay_refuses_a_damaged_run_folder_with_a_positioned_diagnostic() {
    let (rig, out) = short_run("replay-bad");
    let trace = std::fs::read_to_string(out.join("trace.csv")).unwrap();
    let lines: Vec<&str> = trace.lines().collect();
    let damaged = |name: &str, csv: &str| {
        let dir = rig.dir.join(name);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::copy(out.join("replay.json"), dir.join("replay.json")).unwrap();
        std::fs::write(dir.join("trace.csv"), csv).unwrap();
        let dest = rig.dir.join(format!("{name}-out"));
        let (status, _, err) = replay(&[dir.as_os_str(), "--out".as_ref(), dest.as_os_str()]);
        assert_eq!(status, Some(2), "{name}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        assert!(err.contains("hint:"), "{name}: {err}");
        assert!(!dest.join("replay.csv").exists(), "{name}: no output");
        err
    };
    // Cut mid-row (a copy that stopped).
    let cut = &trace[..trace.len() - 40];
    let err = damaged("cut", cut);
    assert!(err.contains(&format!("trace.csv:{}:", lines.len())) && err.contains("cut short"), "{err}");
    // A field that is not a number: line 5, the field `f_x` (the 11th), its column.
    let mut bad: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
    let mut fields: Vec<&str> = bad[4].split(',').collect();
    fields[10] = "1.2.3";
    let column = fields[..10].iter().map(|f| f.len() + 1).sum::<usize>() + 1;
    bad[4] = fields.join(",");
    let err = damaged("nan", &(bad.join("\n") + "\n"));
    assert!(err.contains(&format!("trace.csv:5:{column}: `f_x` = `1.2.3` is not a number")), "{err}");
    // A row over the size bound.
    let mut long: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
    long[3] = format!("{},{}", long[3], "9".repeat(70_000));
    let err = damaged("long", &(long.join("\n") + "\n"));
    assert!(err.contains("trace.csv:4:1: line longer than 65536 bytes"), "{err}");
    // A row missing in the middle.
    let mut gap: Vec<&str> = lines.clone();
    gap.remove(100);
    let err = damaged("gap", &(gap.join("\n") + "\n"));
    assert!(err.contains("trace.csv:101:1: cycle 100 where cycle 99 was due"), "{err}");
    // No replay.json.
    let dir = rig.dir.join("no-record");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(out.join("trace.csv"), dir.join("trace.csv")).unwrap();
    let (status, _, err) = replay(&[dir.as_os_str(), "--out".as_ref(), rig.dir.join("x").as_os_str()]);
    assert_eq!(status, Some(2));
    assert!(err.contains("replay.json:1:1:") && err.contains("hint:"), "{err}");
    // A corrupt replay.json: positioned by the JSON parser.
    let text = std::fs::read_to_string(out.join("replay.json")).unwrap().replacen(
        "\"sample_time\"",
        "\"sample_time\" 0.002 ,",
        1,
    );
    std::fs::write(dir.join("replay.json"), text).unwrap();
    let (status, _, err) = replay(&[dir.as_os_str(), "--out".as_ref(), rig.dir.join("x").as_os_str()]);
    assert_eq!(status, Some(2));
    assert!(
        err.contains("replay.json:") && err.contains("not a run record") && err.contains("sample_time"),
        "{err}"
    );
}

/// A run with `--rules FILE` records a copy of the file; the replay uses it (the reference
/// evaluator) and reproduces the run bit for bit; the copy is the file's text.
#[test]
fn a_run_with_rules_is_replayed_with_its_rules_copy() {
    let rules = concat!(env!("CARGO_MANIFEST_DIR"), "/../../rules/faac.fz");
    let (rig, out) = short_run_with("replay-rules", &["--rules", rules]);
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("replay.json")).unwrap()).unwrap();
    assert_eq!(record["rules"], "replay-rules.fz");
    // The command line's part of the run is recorded beside run.toml (the file as given).
    let line: Vec<&str> =
        record["command_line"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
    assert_eq!(line, ["--robot", "127.0.0.1", "--rules", rules, "--timing", "simulator"]);
    assert_eq!(
        std::fs::read_to_string(out.join("replay-rules.fz")).unwrap(),
        std::fs::read_to_string(rules).unwrap()
    );
    let dest = rig.dir.join("r");
    let (status, stdout, err) = replay(&[out.as_os_str(), "--out".as_ref(), dest.as_os_str()]);
    assert_eq!(status, Some(0), "{err}");
    assert!(stdout.contains("replayed `faac` (reference)"), "{stdout}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dest.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["bit_identical"], true, "{stdout}");
}
