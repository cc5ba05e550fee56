//! `faac run` as a process against `faac virtual-robot` on loopback: the README's quickstart
//! completes with contact, a fault or a stop signal (SIGINT, SIGTERM, SIGHUP) ends in a
//! controlled stop after which the process exits having written its report, a second signal
//! exits at once, a closed pipe ends a command quietly with status 141, and a run's folder is
//! never reused or written through a link.
//!
//! Nothing here sleeps to wait for the process: the tests read its stderr as it comes and act
//! on the lines it prints (control started, stop request taken). Where a duration is checked it
//! is the one the process measured of each bounded step of the stop (ramp, stop handshake,
//! log-writer wait: metrics.json), tightly; the wall time only loosely, so that the tests hold
//! on a loaded two-core machine.

use std::io::{BufRead, BufReader, Read};
use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{Receiver, RecvTimeoutError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

pub(crate) const FAAC: &str = env!("CARGO_BIN_EXE_faac");
pub(crate) const EXAMPLE: &str = include_str!("../../../examples/polishing.toml");

/// The virtual robot's world for polishing.toml: a flat plane 5 mm below the home pose, 10⁴ N/m,
/// an ideal sensor.
const POLISHING_WORLD: [&str; 7] =
    ["--surface", "flat", "--surface-z", "0.195", "--stiffness", "1e4", "--sensor-noise=0"];

/// [`POLISHING_WORLD`] without the options that `extra` sets itself (a test's own
/// `--surface-z`), so that each option is given once.
fn world_with(extra: &[&str]) -> Vec<&'static str> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < POLISHING_WORLD.len() {
        let flag = POLISHING_WORLD[i];
        let takes_value = !flag.contains('=');
        if !extra.contains(&flag) {
            out.push(flag);
            if takes_value {
                out.push(POLISHING_WORLD[i + 1]);
            }
        }
        i += if takes_value { 2 } else { 1 };
    }
    out
}

/// The line `faac run` prints when the control loop starts.
const STARTED: &str = "control started: ";

/// Three free loopback ports (bound, then released for the virtual robot).
fn free_ports() -> [u16; 3] {
    let l: Vec<TcpListener> = (0..3).map(|_| TcpListener::bind("127.0.0.1:0").unwrap()).collect();
    [0, 1, 2].map(|i| l[i].local_addr().unwrap().port())
}

pub(crate) struct Rig {
    pub(crate) dir: PathBuf,
    pub(crate) config: PathBuf,
    robot: Child,
    /// The robot's RTDE, script and dashboard ports.
    ports: [u16; 3],
}

impl Drop for Rig {
    fn drop(&mut self) {
        let _ = self.robot.kill();
        let _ = self.robot.wait();
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

/// The virtual robot with `extra` arguments, and the example config pointed at its ports.
pub(crate) fn rig(name: &str, extra: &[&str]) -> Rig {
    let dir = std::env::temp_dir().join(format!("faac-run-process-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let [rtde, script, dashboard] = free_ports();
    let robot = Command::new(FAAC)
        .args(["virtual-robot", "--port", &rtde.to_string(), "--script-port", &script.to_string()])
        .args(["--dashboard-port", &dashboard.to_string(), "--seconds", "120"])
        // The flat, noise-free part polishing.toml is written for (the default world is the
        // study's fender, for runtime/examples/fender.toml).
        .args(world_with(extra))
        .args(extra)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let text = EXAMPLE
        .replace("rtde_port = 30004", &format!("rtde_port = {rtde}"))
        .replace("script_port = 30002", &format!("script_port = {script}"))
        .replace("dashboard_port = 29999", &format!("dashboard_port = {dashboard}"));
    let config = dir.join("run.toml");
    std::fs::write(&config, text).unwrap();
    // Wait until the robot listens (connect attempts, not a guessed delay).
    let deadline = Instant::now() + Duration::from_secs(20);
    while std::net::TcpStream::connect(("127.0.0.1", rtde)).is_err() {
        assert!(Instant::now() < deadline, "the virtual robot did not start");
        std::thread::sleep(Duration::from_millis(20));
    }
    Rig { dir, config, robot, ports: [rtde, script, dashboard] }
}

/// A running `faac` whose stderr is read line by line as it comes.
pub(crate) struct Proc {
    child: Child,
    lines: Receiver<String>,
    reader: Option<JoinHandle<String>>,
}

/// Starts `faac run` on the rig writing to `rig.dir/out` (and `extra` arguments).
pub(crate) fn run(rig: &Rig, out: &str, extra: &[&str]) -> Proc {
    let mut cmd = Command::new(FAAC);
    cmd.args(["run", "--robot", "127.0.0.1", "--timing", "simulator", "--quiet", "--config"])
        .arg(&rig.config)
        .arg("--out")
        .arg(rig.dir.join(out))
        .args(extra);
    spawn(cmd)
}

fn spawn(mut cmd: Command) -> Proc {
    let mut child = cmd.stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
    let stderr = child.stderr.take().unwrap();
    let (tx, lines) = std::sync::mpsc::channel();
    let reader = std::thread::spawn(move || {
        let mut all = String::new();
        let mut r = BufReader::new(stderr);
        let mut line = String::new();
        while r.read_line(&mut line).is_ok_and(|n| n > 0) {
            all.push_str(&line);
            let _ = tx.send(std::mem::take(&mut line));
        }
        all
    });
    Proc { child, lines, reader: Some(reader) }
}

impl Proc {
    /// Waits for a stderr line containing `what` (at most `limit`, a bound for a broken build,
    /// not a timing); panics with what came if none does.
    fn wait_for(&self, what: &str, limit: Duration) -> String {
        let deadline = Instant::now() + limit;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            match self.lines.recv_timeout(left) {
                Ok(line) if line.contains(what) => return line,
                Ok(_) => {}
                Err(RecvTimeoutError::Timeout) => panic!("no `{what}` on stderr within {limit:?}"),
                Err(RecvTimeoutError::Disconnected) => panic!("faac exited before printing `{what}`"),
            }
        }
    }

    /// Sends the signal `name` (`INT`, `TERM`, `HUP`) to the process (not yet waited for, so
    /// its pid is still its own).
    fn signal(&self, name: &str) {
        let ok = Command::new("kill").args(["-s", name, &self.child.id().to_string()]).status().unwrap();
        assert!(ok.success(), "kill -s {name} failed");
    }

    /// Waits for the process at most `limit`; its exit status and whole stderr.
    pub(crate) fn finish(mut self, limit: Duration) -> (std::process::ExitStatus, String) {
        let deadline = Instant::now() + limit;
        loop {
            if let Some(status) = self.child.try_wait().unwrap() {
                let err = self.reader.take().unwrap().join().unwrap();
                return (status, err);
            }
            if Instant::now() > deadline {
                let _ = self.child.kill();
                panic!("faac did not exit within {limit:?}");
            }
            std::thread::sleep(Duration::from_millis(5));
        }
    }
}

pub(crate) fn metrics(out: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(out.join("metrics.json")).expect("metrics.json written");
    serde_json::from_str(&text).expect("metrics.json is complete JSON")
}

/// The trace is whole: every record the run says it wrote is one complete line with the
/// header's number of fields.
pub(crate) fn assert_trace_whole(out: &Path, m: &serde_json::Value) {
    let csv = std::fs::read_to_string(out.join("trace.csv")).unwrap();
    assert!(csv.ends_with('\n'), "the trace ends with a whole line");
    let mut lines = csv.lines();
    let fields = lines.next().unwrap().split(',').count();
    let rows: Vec<&str> = lines.collect();
    assert!(rows.iter().all(|l| l.split(',').count() == fields), "a cut line in trace.csv");
    assert_eq!(rows.len() as u64, m["records_written"].as_u64().unwrap());
    assert_eq!(m["records_written"], m["records_sent"], "{m}");
}

/// The README's quickstart, with the virtual robot in lockstep so that it completes on any
/// load: every phase runs and the tool touches the part.
#[test]
fn quickstart_completes_with_contact() {
    let rig = rig("quickstart", &["--lockstep"]);
    let (status, err) = run(&rig, "out", &["--dry-run"]).finish(Duration::from_secs(60));
    assert_eq!(status.code(), Some(0), "{err}");
    assert!(err.contains("timing profile simulator") && err.contains("start pose ok"), "{err}");
    assert!(!rig.dir.join("out").exists(), "the dry run writes nothing");
    let (status, err) = run(&rig, "out", &[]).finish(Duration::from_secs(120));
    assert_eq!(status.code(), Some(0), "{err}");
    let out = rig.dir.join("out");
    let m = metrics(&out);
    assert_eq!(m["outcome"], "completed");
    assert_eq!(m["cycles"], 9000);
    assert_trace_whole(&out, &m);
    let csv = std::fs::read_to_string(out.join("trace.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|c| *c == name).unwrap();
    let (in_contact, phase_name) = (col("in_contact"), col("phase_name"));
    let contact = csv.lines().skip(1).filter(|l| l.split(',').nth(in_contact) == Some("1")).count();
    assert!(contact > 5000, "{contact} cycles in contact");
    let mut names: Vec<&str> = csv.lines().skip(1).filter_map(|l| l.split(',').nth(phase_name)).collect();
    names.dedup();
    assert_eq!(names, ["approach", "polish", "retract"], "the trace names the phases");
    // The end-of-run table: a header and a line per phase, in the phases' order.
    let table: Vec<&str> = err.lines().skip_while(|l| !l.starts_with("phase ")).take(4).collect();
    assert_eq!(table.len(), 4, "{err}");
    for (line, name) in table[1..].iter().zip(["approach", "polish", "retract"]) {
        assert!(line.starts_with(name), "{err}");
    }
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["written_by"], "faac run");
    let files: Vec<&str> =
        manifest["files"].as_array().unwrap().iter().map(|f| f["path"].as_str().unwrap()).collect();
    assert_eq!(
        files,
        ["trace.csv", "trace.mcap", "metrics.json", "profile.svg", "profile.png", "replay.json", "run.toml"]
    );
    assert_eq!(manifest["files"][0]["rows"], 9000);
}

/// `--port`, `--script-port` and `--dashboard-port` override the config's ports, spelled as
/// `faac virtual-robot` spells them: a dry run against a config naming other ports finds the
/// robot through the flags, and fails naming the dashboard without them.
#[test]
fn the_port_flags_override_the_config() {
    let rig = rig("ports", &["--lockstep"]);
    let text = std::fs::read_to_string(&rig.config).unwrap();
    let wrong = text
        .replace(&format!("rtde_port = {}", rig.ports[0]), "rtde_port = 1")
        .replace(&format!("script_port = {}", rig.ports[1]), "script_port = 1")
        .replace(&format!("dashboard_port = {}", rig.ports[2]), "dashboard_port = 1");
    assert_ne!(wrong, text);
    std::fs::write(&rig.config, wrong).unwrap();
    let (status, err) = run(&rig, "out", &["--dry-run"]).finish(Duration::from_secs(60));
    assert_eq!(status.code(), Some(2), "a connection error: {err}");
    assert!(
        err.contains("the dashboard at 127.0.0.1:1 (robot.dashboard_port, --dashboard-port) does not answer"),
        "{err}"
    );
    let [rtde, script, dashboard] = rig.ports.map(|p| p.to_string());
    let flags = ["--dry-run", "--port", &rtde, "--script-port", &script, "--dashboard-port", &dashboard];
    let (status, err) = run(&rig, "out", &flags).finish(Duration::from_secs(60));
    assert_eq!(status.code(), Some(0), "{err}");
    assert!(err.contains(&format!("dashboard 127.0.0.1:{dashboard}: URSoftware 5.15")), "{err}");
    assert!(err.contains("remote control true") && err.contains("start pose ok"), "{err}");
}

/// A force spike stops the run through the safety layer; the process exits with the stop in
/// metrics.json.
#[test]
fn a_fault_ends_in_a_stop_and_the_process_exits() {
    let rig = rig("fault", &["--lockstep", "--fault", "force-spike@3"]);
    let started = Instant::now();
    let (status, err) = run(&rig, "out", &[]).finish(Duration::from_secs(120));
    assert_eq!(status.code(), Some(1), "{err}");
    assert!(err.contains("safety stop") && err.contains("force"), "{err}");
    let m = metrics(&rig.dir.join("out"));
    let outcome = m["outcome"].as_str().unwrap();
    assert!(outcome.starts_with("safety stop"), "{outcome}");
    assert_eq!(m["stop"]["limit"], "Force");
    assert_trace_whole(&rig.dir.join("out"), &m);
    // In lockstep the whole run (connect, 3 s of robot time, stop) is short; loosely bounded.
    assert!(started.elapsed() < Duration::from_secs(60), "{:?}", started.elapsed());
}

/// The stop's bounded steps as the process measured them (metrics.json): the ramp (at most
/// its 250 ms budget plus one cycle's read, which the simulator profile lets wait 200 ms), the
/// stop handshake (at most 250 ms plus the close) and the log writer's wait (at most 250 ms).
fn assert_bounded_stop(m: &serde_json::Value) {
    let ms = |v: &serde_json::Value| v.as_f64().unwrap_or_else(|| panic!("a duration in {m}"));
    let (ramp, handshake, wait) =
        (ms(&m["stop"]["ramp_ms"]), ms(&m["stop"]["handshake_ms"]), ms(&m["log_writer_wait_ms"]));
    assert!(ramp > 0.0 && ramp <= 250.0 + 200.0 + 20.0, "ramp {ramp} ms");
    assert!(handshake <= 250.0 + 50.0, "stop handshake {handshake} ms");
    assert!(wait <= 250.0 + 50.0, "log writer wait {wait} ms");
}

/// The rig's phases made long (10 min of robot time each), so that a signal sent once control
/// has started always meets a running loop, however fast the lockstep robot goes.
fn lengthen(rig: &Rig) {
    let text = std::fs::read_to_string(&rig.config).unwrap().replace("duration = 8.0", "duration = 600.0");
    std::fs::write(&rig.config, text).unwrap();
}

/// A stop signal during a run (the lockstep robot: a loaded machine cannot make it stale), sent
/// once control has started: the controlled stop
/// (ramp, stop report naming the signal, complete metrics.json, the trace whole), status 1.
fn signal_stops_under_control(rig: &Rig, out: &str, signal: &str, name: &str) {
    let p = run(rig, out, &[]);
    p.wait_for(STARTED, Duration::from_secs(60));
    p.signal(signal);
    let ack = p.wait_for("controlled stop", Duration::from_secs(30));
    assert!(ack.contains(name), "{ack}");
    let taken = Instant::now();
    let (status, err) = p.finish(Duration::from_secs(60));
    assert_eq!(status.code(), Some(1), "{err}");
    let requested = format!("external stop requested ({name})");
    assert!(err.contains(&requested), "{err}");
    assert!(err.contains("stop: ramp"), "the summary reports the stop's durations: {err}");
    let dir = rig.dir.join(out);
    let m = metrics(&dir);
    assert!(m["outcome"].as_str().unwrap().contains(&requested), "{m}");
    assert_eq!(m["stop"]["limit"], "ExternalStop");
    assert_bounded_stop(&m);
    assert_trace_whole(&dir, &m);
    // The wall time, loosely: the stop's steps are bounded above, writing the figures is not
    // a matter of the stop.
    assert!(taken.elapsed() < Duration::from_secs(30), "exit took {:?} after the stop", taken.elapsed());
}

/// Ctrl+C during a run: a controlled stop with its report. A second Ctrl+C, sent
/// only once the first was acknowledged (two signals sent back to back can merge into one
/// pending signal), exits at once with status 130.
#[test]
fn ctrl_c_stops_and_a_second_one_exits_at_once() {
    let rig = rig("sigint", &["--lockstep"]);
    lengthen(&rig);
    signal_stops_under_control(&rig, "out1", "INT", "ctrl+c (SIGINT)");

    let p = run(&rig, "out2", &[]);
    p.wait_for(STARTED, Duration::from_secs(60));
    p.signal("INT");
    p.wait_for("ctrl+c (SIGINT): controlled stop", Duration::from_secs(30));
    p.signal("INT");
    let (status, err) = p.finish(Duration::from_secs(30));
    assert_eq!(status.code(), Some(130), "{err}");
    assert!(err.contains("second stop signal (ctrl+c (SIGINT)): exiting at once"), "{err}");
}

/// SIGTERM (a service manager, `kill`) and SIGHUP (the terminal went away) take the same
/// controlled stop as Ctrl+C.
#[test]
fn sigterm_and_sighup_take_the_same_controlled_stop() {
    let rig = rig("sigterm", &["--lockstep"]);
    lengthen(&rig);
    signal_stops_under_control(&rig, "term", "TERM", "SIGTERM");
    signal_stops_under_control(&rig, "hup", "HUP", "SIGHUP");
}

/// A closed pipe ends a command quietly with status 141: stdout closed under `faac emit` and
/// `faac check` (which panicked), and stderr closed under `faac run`, which does not stop the
/// robot for it: the run completes under the safety layer, writes its files, then exits 141.
#[test]
fn a_closed_pipe_ends_a_command_quietly_with_status_141() {
    let rules = concat!(env!("CARGO_MANIFEST_DIR"), "/../../rules/faac.fz");
    for args in [vec!["emit", rules], vec!["check", rules]] {
        // A pipe whose reader is gone before the child starts: the first write meets it closed,
        // however the machine schedules the two processes.
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let mut child = Command::new(FAAC).args(&args).stdout(writer).stderr(Stdio::piped()).spawn().unwrap();
        let mut err = String::new();
        child.stderr.take().unwrap().read_to_string(&mut err).unwrap();
        let status = child.wait().unwrap();
        assert_eq!(status.code(), Some(141), "faac {args:?}: {err}");
        assert!(!err.contains("panicked"), "faac {args:?}: {err}");
    }
    // The pipe closes once control has started (with the status line on, which writes to it).
    let rig = rig("pipe", &["--lockstep"]);
    let mut child = Command::new(FAAC)
        .args(["run", "--robot", "127.0.0.1", "--timing", "simulator", "--config"])
        .arg(&rig.config)
        .arg("--out")
        .arg(rig.dir.join("out"))
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stderr = BufReader::new(child.stderr.take().unwrap());
    let mut line = String::new();
    while !line.contains(STARTED) {
        line.clear();
        assert!(stderr.read_line(&mut line).unwrap() > 0, "faac run exited before control started");
    }
    drop(stderr);
    let deadline = Instant::now() + Duration::from_secs(120);
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        assert!(Instant::now() < deadline, "faac run did not exit");
        std::thread::sleep(Duration::from_millis(20));
    };
    assert_eq!(status.code(), Some(141));
    let m = metrics(&rig.dir.join("out"));
    assert_eq!(m["outcome"], "completed", "{m}");
    assert_trace_whole(&rig.dir.join("out"), &m);
}

/// Without --out every run gets a new folder out/runs/<UTC time>, also two in the same
/// second; an --out that holds results is refused (before anything connects) unless --force;
/// a trace.csv that is a symbolic link is refused even with --force, its target untouched;
/// bad arguments create no folder.
#[test]
fn every_run_gets_a_new_folder_and_no_result_is_overwritten() {
    let rig = rig("folders", &["--lockstep"]);
    let short = std::fs::read_to_string(&rig.config)
        .unwrap()
        .replace("duration = 8.0", "duration = 0.2")
        .replace("duration = 2.0", "duration = 0.2");
    std::fs::write(&rig.config, short).unwrap();
    let cwd = rig.dir.join("cwd");
    std::fs::create_dir_all(&cwd).unwrap();
    let default_run = || {
        let mut cmd = Command::new(FAAC);
        cmd.current_dir(&cwd)
            .args(["run", "--robot", "127.0.0.1", "--timing", "simulator", "--quiet", "--config"])
            .arg(&rig.config);
        spawn(cmd).finish(Duration::from_secs(120))
    };
    for _ in 0..2 {
        let (status, err) = default_run();
        assert_eq!(status.code(), Some(0), "{err}");
    }
    let mut runs: Vec<PathBuf> =
        std::fs::read_dir(cwd.join("out/runs")).unwrap().map(|e| e.unwrap().path()).collect();
    runs.sort();
    assert_eq!(runs.len(), 2, "{runs:?}");
    for r in &runs {
        assert!(r.join("metrics.json").is_file() && r.join("manifest.json").is_file(), "{r:?}");
    }

    // An explicit --out holding a run's results: refused, then replaced with --force.
    let out = rig.dir.join("given");
    let (status, err) = run(&rig, "given", &[]).finish(Duration::from_secs(120));
    assert_eq!(status.code(), Some(0), "{err}");
    let before = std::fs::read(out.join("trace.csv")).unwrap();
    let (status, err) = run(&rig, "given", &[]).finish(Duration::from_secs(60));
    assert_eq!(status.code(), Some(2), "{err}");
    assert!(err.contains("already holds results") && err.contains("--force"), "{err}");
    assert!(!err.contains(STARTED), "refused before anything connects: {err}");
    assert_eq!(std::fs::read(out.join("trace.csv")).unwrap(), before);
    let (status, err) = run(&rig, "given", &["--force"]).finish(Duration::from_secs(120));
    assert_eq!(status.code(), Some(0), "{err}");

    // A symbolic link at trace.csv: refused even with --force; its target untouched.
    let victim = rig.dir.join("victim.txt");
    std::fs::write(&victim, "precious").unwrap();
    std::fs::remove_file(out.join("trace.csv")).unwrap();
    std::os::unix::fs::symlink(&victim, out.join("trace.csv")).unwrap();
    let (status, err) = run(&rig, "given", &["--force"]).finish(Duration::from_secs(60));
    assert_eq!(status.code(), Some(2), "{err}");
    assert!(err.contains("trace.csv is a symbolic link"), "{err}");
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
    // And an --out under a link.
    std::os::unix::fs::symlink(&out, rig.dir.join("link")).unwrap();
    let (status, err) = run(&rig, "link/sub", &[]).finish(Duration::from_secs(60));
    assert_eq!(status.code(), Some(2), "{err}");
    assert!(err.contains("link is a symbolic link"), "{err}");
    assert!(!out.join("sub").exists());

    // A bad argument (a controller the rules lack) leaves no folder.
    let text = std::fs::read_to_string(&rig.config)
        .unwrap()
        .replace("controller = \"faac\"", "controller = \"nope\"");
    std::fs::write(&rig.config, text).unwrap();
    let (status, err) = run(&rig, "never", &[]).finish(Duration::from_secs(60));
    assert_eq!(status.code(), Some(2), "{err}");
    assert!(!rig.dir.join("never").exists(), "{err}");
}

/// `faac run --rules FILE` runs a variant the file declares (here one added by the user) with
/// the reference evaluator, no rebuild; a variant the file lacks and a file that does not
/// compile are refused before anything connects.
#[test]
fn rules_file_runs_a_variant_it_declares() {
    let rig = rig("rules", &["--lockstep"]);
    let shipped = include_str!("../../../../rules/faac.fz");
    let rules = rig.dir.join("mine.fz");
    std::fs::write(&rules, format!("{shipped}\nvariant mine : faac {{\n    tank off\n}}\n")).unwrap();
    let text = std::fs::read_to_string(&rig.config)
        .unwrap()
        .replace("controller = \"faac\"", "controller = \"mine\"");
    std::fs::write(&rig.config, text).unwrap();
    let rules_arg = rules.display().to_string();
    let (status, err) = run(&rig, "out", &["--rules", &rules_arg]).finish(Duration::from_secs(240));
    assert_eq!(status.code(), Some(0), "{err}");
    assert_eq!(metrics(&rig.dir.join("out"))["controller"], "mine");
    // Without --rules, `mine` is no compiled variant.
    let (status, err) = run(&rig, "out2", &["--dry-run"]).finish(Duration::from_secs(60));
    assert_eq!(status.code(), Some(2), "{err}");
    assert!(err.contains("no controller variant `mine`"), "{err}");
    // A rules file that does not compile: its diagnostic, nothing connects.
    std::fs::write(&rules, "this is not fz").unwrap();
    let (status, err) =
        run(&rig, "out2", &["--rules", &rules_arg, "--dry-run"]).finish(Duration::from_secs(60));
    assert_eq!(status.code(), Some(2), "{err}");
    assert!(err.contains("does not compile") && err.contains("mine.fz:1:"), "{err}");
}

/// The dry run refuses a task the model cannot do, before it connects to anything: the
/// example's teaching points (0.62 m from the base) on a UR3e (0.5 m reach), and a 12 kg tool
/// on a UR10e (rated 10 kg). No robot listens: a check that connected would fail otherwise.
#[test]
fn the_dry_run_refuses_a_task_beyond_the_models_reach_or_payload() {
    let dir = std::env::temp_dir().join(format!("faac-run-process-model-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let cases = [
        ("model = \"ur10e\"", "model = \"ur3e\"", "beyond the 0.5 m reach of a ur3e"),
        (
            "payload = 2.0 ",
            "payload = 12.0 ",
            "robot.payload = 12.0 kg must be in [0, 10] kg, the rated payload of a ur10e",
        ),
    ];
    for (i, (from, to, expect)) in cases.into_iter().enumerate() {
        let config = dir.join(format!("run{i}.toml"));
        std::fs::write(&config, EXAMPLE.replace(from, to)).unwrap();
        let mut cmd = Command::new(FAAC);
        cmd.args([
            "run",
            "--robot",
            "127.0.0.1",
            "--port",
            "1",
            "--dashboard-port",
            "1",
            "--dry-run",
            "--config",
        ])
        .arg(&config);
        let (status, err) = spawn(cmd).finish(Duration::from_secs(30));
        assert_eq!(status.code(), Some(2), "a config error: {err}");
        assert!(err.contains(expect) && !err.contains("dashboard"), "{err}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
