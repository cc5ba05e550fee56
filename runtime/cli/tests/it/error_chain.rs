//! Error chains print each cause once. `main` prints an error as `error: {err:#}` (anyhow: the
//! error, then each `source()`, joined by `: `); an error type whose `Display` also embedded its
//! source printed the cause two or three times ("cannot connect to …: Connection refused:
//! cannot connect to …: Connection refused: Connection refused").

use anyhow::Context as _;
use faac_cli::run_config::RunConfig;
use faac_ur::robot::rtde_robot::RtdeRobot;

/// The segments of `text` (split at `: `) that occur more than once.
fn repeated_segments(text: &str) -> Vec<&str> {
    let segments: Vec<&str> = text.split(": ").collect();
    let mut repeated: Vec<&str> = Vec::new();
    for (i, s) in segments.iter().enumerate() {
        if segments[..i].contains(s) && !repeated.contains(s) {
            repeated.push(s);
        }
    }
    repeated
}

#[test]
fn a_refused_connection_names_its_cause_once() {
    // A port with nothing listening: bind one, then close it.
    let addr = std::net::TcpListener::bind("127.0.0.1:0").and_then(|l| l.local_addr()).expect("a free port");
    let config =
        RunConfig::parse(include_str!("../../../examples/polishing.toml")).expect("the example parses");
    let mut robot = config.robot_config("127.0.0.1", true).expect("a robot config");
    robot.rtde = addr;
    // As `faac run` connects (cli/run.rs) and `main` prints.
    let err = RtdeRobot::connect(robot).context("cannot connect to the robot").expect_err("nothing listens");
    let printed = format!("{err:#}");
    assert!(
        printed.starts_with(&format!("cannot connect to the robot: rtde: cannot connect to {addr}: ")),
        "{printed}"
    );
    assert_eq!(repeated_segments(&printed), Vec::<&str>::new(), "{printed}");
    // The library's own chain printer agrees with anyhow's.
    let inner = err.downcast_ref::<faac_ur::robot::RobotError>().expect("a robot error");
    assert_eq!(format!("cannot connect to the robot: {}", faac_ur::error_chain(inner)), printed);
}

#[test]
fn the_check_finds_repeats() {
    assert_eq!(repeated_segments("a: b: a: c: b"), ["a", "b"]);
    assert!(repeated_segments("a: b: c").is_empty());
}

/// A cached compiled engine that is no library (here: what a fake rustc left) names the file
/// once and its cause once (the loader's message repeats the path; it is shown once).
#[cfg(unix)]
#[test]
fn a_broken_compiled_engine_names_its_path_and_cause_once() {
    use std::io::Write as _;
    use std::os::unix::fs::PermissionsExt as _;
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("error_chain_engine");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let rustc = dir.join("fake-rustc");
    std::fs::write(
        &rustc,
        "#!/bin/sh\nwhile [ \"$1\" != \"-o\" ]; do shift; done\nprintf 'not a program' > \"$2\"\nchmod +x \"$2\"\n",
    )
    .unwrap();
    std::fs::set_permissions(&rustc, std::fs::Permissions::from_mode(0o755)).unwrap();
    let rules = concat!(env!("CARGO_MANIFEST_DIR"), "/../../rules/faac.fz");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_faac"))
        .args(["eval", rules, "--map", "mafm", "--engine", "compiled"])
        .env("RUSTC", &rustc)
        .env("FAAC_CACHE_DIR", dir.join("cache"))
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    child.stdin.take().unwrap().write_all(b"fe dfe\n0 0\n").unwrap();
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    let line = err.lines().find(|l| l.starts_with("error: ")).unwrap_or_else(|| panic!("{err}"));
    assert!(line.contains("compiled engine: cannot load ") && line.contains("/libengine.so: "), "{line}");
    assert_eq!(line.matches("libengine.so").count(), 1, "the path once: {line}");
    assert_eq!(repeated_segments(line), Vec::<&str>::new(), "{line}");
    let _ = std::fs::remove_dir_all(&dir);
}
