//! The output rule, one test per clause (docs/hardening.md).

use super::*;

/// A fresh folder under the temp dir, removed on drop.
struct Tmp(PathBuf);

impl Tmp {
    fn new(name: &str) -> Tmp {
        let p = std::env::temp_dir().join(format!("faac-out-dir-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&p);
        std::fs::create_dir_all(&p).unwrap();
        Tmp(p)
    }
}

impl Drop for Tmp {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn run_folders_are_new_per_run_even_within_one_second() {
    let t = Tmp::new("runs");
    let a = OutDir::new_run(&t.0).unwrap();
    let b = OutDir::new_run(&t.0).unwrap();
    assert_ne!(a.root(), b.root());
    let (na, nb) = (a.root().file_name().unwrap(), b.root().file_name().unwrap());
    let na = na.to_string_lossy();
    assert_eq!(na.len(), "20250102T030405Z".len(), "{na}");
    assert!(na.ends_with('Z') && na.as_bytes()[8] == b'T', "{na}");
    // The second in the same second gets a suffix (or the next second's name).
    assert!(nb.to_string_lossy() > na, "{nb:?} after {na}");
    assert_eq!(runs(&t.0).unwrap().len(), 2);
}

#[test]
fn the_utc_stamp_is_iso_basic() {
    let t = std::time::UNIX_EPOCH + std::time::Duration::from_secs(1_700_000_000);
    assert_eq!(utc_stamp(t), "20231114T221320Z");
    assert_eq!(utc_stamp(std::time::UNIX_EPOCH), "19700101T000000Z");
    // A leap day.
    let t = std::time::UNIX_EPOCH + std::time::Duration::from_secs(951_782_400);
    assert_eq!(utc_stamp(t), "20000229T000000Z");
}

#[test]
fn a_run_folder_with_results_is_refused_unless_forced() {
    let t = Tmp::new("results");
    assert!(OutDir::check(&t.0, Writer::Run, false).is_ok(), "an empty folder is fine");
    std::fs::write(t.0.join("notes.txt"), "mine").unwrap();
    assert!(OutDir::check(&t.0, Writer::Run, false).is_ok(), "files of others are no results");
    std::fs::write(t.0.join("trace.csv"), "t\n1\n").unwrap();
    let err = OutDir::check(&t.0, Writer::Run, false).unwrap_err().to_string();
    assert!(err.contains("already holds results (trace.csv)") && err.contains("--force"), "{err}");
    let mut dir = OutDir::check(&t.0, Writer::Run, true).unwrap().create().unwrap();
    dir.write_bytes("trace.csv", b"t\n2\n").unwrap();
    dir.finish(None).unwrap();
    assert_eq!(std::fs::read_to_string(t.0.join("trace.csv")).unwrap(), "t\n2\n");
    assert_eq!(std::fs::read_to_string(t.0.join("notes.txt")).unwrap(), "mine");
}

#[test]
fn the_study_replaces_its_own_output_and_nothing_else() {
    let t = Tmp::new("study");
    let out = t.0.join("out");
    // Absent: fine, and checking creates nothing.
    let plan = OutDir::check(&out, Writer::Study, false).unwrap();
    assert!(!out.exists(), "a check creates nothing");
    let mut dir = plan.create().unwrap();
    dir.write_bytes("report.md", b"one").unwrap();
    dir.write_bytes("plots/old.png", b"png").unwrap();
    dir.finish(None).unwrap();
    let m = read_manifest(&out).unwrap();
    assert_eq!(m.written_by, "faac study");
    assert_eq!(m.files.len(), 2);
    // Its own output: replaced; a file the new run does not write again is removed.
    let mut dir = OutDir::check(&out, Writer::Study, false).unwrap().create().unwrap();
    dir.write_bytes("report.md", b"two").unwrap();
    dir.finish(None).unwrap();
    assert_eq!(std::fs::read_to_string(out.join("report.md")).unwrap(), "two");
    assert!(!out.join("plots/old.png").exists(), "stale file of the old output removed");
    // faac run's folder inside out/ is not the study's concern.
    std::fs::create_dir_all(out.join("runs/20250101T000000Z")).unwrap();
    assert!(OutDir::check(&out, Writer::Study, false).is_ok());
    // A folder of something else.
    let other = t.0.join("other");
    std::fs::create_dir_all(&other).unwrap();
    std::fs::write(other.join("thesis.tex"), "years of work").unwrap();
    let err = OutDir::check(&other, Writer::Study, false).unwrap_err().to_string();
    assert!(
        err.contains("is not empty and holds no output of faac study (thesis.tex; no manifest.json)"),
        "{err}"
    );
    assert!(OutDir::check(&other, Writer::Study, true).is_ok());
    // A run folder is not the study's either.
    let run = t.0.join("run");
    let mut dir = OutDir::check(&run, Writer::Run, false).unwrap().create().unwrap();
    dir.write_bytes("metrics.json", b"{}").unwrap();
    dir.finish(None).unwrap();
    let err = OutDir::check(&run, Writer::Study, false).unwrap_err().to_string();
    assert!(err.contains("its manifest says faac run wrote it"), "{err}");
}

#[cfg(unix)]
#[test]
fn no_symlink_is_followed_in_the_folder_or_the_file_name() {
    let t = Tmp::new("links");
    let real = t.0.join("real");
    std::fs::create_dir_all(&real).unwrap();
    let link = t.0.join("link");
    std::os::unix::fs::symlink(&real, &link).unwrap();
    for p in [link.clone(), link.join("below")] {
        let err = OutDir::check(&p, Writer::Run, true).unwrap_err().to_string();
        assert!(err.contains("link is a symbolic link: refusing to write through it"), "{err}");
    }
    assert!(OutDir::new_run(&link).is_err());
    // A link in the file's name: refused, and the target untouched.
    let victim = t.0.join("victim.txt");
    std::fs::write(&victim, "precious").unwrap();
    std::os::unix::fs::symlink(&victim, real.join("trace.csv")).unwrap();
    let err = OutDir::check(&real, Writer::Run, true).unwrap_err().to_string();
    assert!(err.contains("trace.csv is a symbolic link"), "{err}");
    let mut dir = OutDir::check(&t.0.join("fresh"), Writer::Run, false).unwrap().create().unwrap();
    std::os::unix::fs::symlink(&victim, t.0.join("fresh/metrics.json")).unwrap();
    assert!(matches!(dir.write_bytes("metrics.json", b"x"), Err(OutError::Symlink { .. })));
    assert!(matches!(dir.write_bytes("../escape.txt", b"x"), Err(OutError::BadName { .. })));
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
    // A link as a subfolder of the output.
    std::os::unix::fs::symlink(&real, t.0.join("fresh/plots")).unwrap();
    assert!(matches!(dir.write_bytes("plots/a.png", b"x"), Err(OutError::Symlink { .. })));
    // And import -o through a link.
    let err = write_file(&t.0.join("fresh/metrics.json"), b"x", true, &[]).unwrap_err();
    assert!(matches!(err, OutError::Symlink { .. }), "{err}");
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
}

#[test]
fn an_interrupted_write_leaves_the_old_file_whole() {
    let t = Tmp::new("atomic");
    let mut dir = OutDir::check(&t.0, Writer::Run, true).unwrap().create().unwrap();
    dir.write_bytes("metrics.json", b"old").unwrap();
    let failed: Result<PathBuf, OutError> = dir.write("metrics.json", |p| {
        std::fs::write(p, "half").unwrap();
        Err(OutError::BadName { path: p.to_path_buf() })
    });
    assert!(failed.is_err());
    assert_eq!(std::fs::read_to_string(t.0.join("metrics.json")).unwrap(), "old");
    assert_eq!(names(&t.0), ["metrics.json"], "the temporary file is gone");
    // A streamed file is invisible under its name until committed.
    let s = dir.stream("trace.csv").unwrap();
    s.file().unwrap().write_all(b"t\n1\n2\n").unwrap();
    assert!(!t.0.join("trace.csv").exists());
    s.commit(&mut dir).unwrap();
    let files = dir.finish(None).unwrap();
    let trace = files.iter().find(|f| f.path == "trace.csv").unwrap();
    assert_eq!((trace.bytes, trace.rows), (6, Some(2)));
    assert_eq!(trace.sha256, sha256_hex(b"t\n1\n2\n"));
}

#[test]
fn a_failed_command_leaves_no_folder() {
    let t = Tmp::new("nofolder");
    let out = t.0.join("a/b/c");
    let dir = OutDir::check(&out, Writer::Study, false).unwrap().create().unwrap();
    assert!(out.is_dir());
    drop(dir);
    assert!(!t.0.join("a").exists(), "created and left empty: removed");
    let run = OutDir::new_run(&t.0.join("o")).unwrap();
    drop(run);
    assert!(!t.0.join("o").exists());
}

#[test]
fn import_output_is_never_the_input_and_replaces_only_with_force() {
    let t = Tmp::new("import");
    let input = t.0.join("x.fll");
    std::fs::write(&input, "Engine: x").unwrap();
    let err = write_file(&input, b"fz", true, &[&input]).unwrap_err().to_string();
    assert!(err.contains("is the input"), "{err}");
    // The same file under another name is still the input.
    let again = t.0.join(".").join("x.fll");
    assert!(matches!(write_file(&again, b"fz", true, &[&input]), Err(OutError::IsInput { .. })));
    let out = t.0.join("x.fz");
    write_file(&out, b"one", false, &[&input]).unwrap();
    let err = write_file(&out, b"two", false, &[&input]).unwrap_err().to_string();
    assert!(err.ends_with("x.fz exists: give --force to replace it"), "{err}");
    write_file(&out, b"two", true, &[&input]).unwrap();
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "two");
    assert_eq!(std::fs::read_to_string(&input).unwrap(), "Engine: x");
}

#[test]
fn an_output_inside_an_input_is_refused() {
    let t = Tmp::new("inside");
    let shard = t.0.join("shard1");
    std::fs::create_dir_all(&shard).unwrap();
    let inputs = [shard.clone()];
    assert!(matches!(check_not_input(&shard, &inputs), Err(OutError::IsInput { .. })));
    assert!(matches!(check_not_input(&shard.join("merged"), &inputs), Err(OutError::InsideInput { .. })));
    assert!(matches!(
        check_not_input(&t.0.join("./shard1/x/../y"), &inputs),
        Err(OutError::InsideInput { .. })
    ));
    assert!(check_not_input(&t.0.join("merged"), &inputs).is_ok());
}

#[test]
fn a_bom_and_the_rows_of_a_csv_file() {
    assert_eq!(strip_bom(b"\xef\xbb\xbfa,b\n"), b"a,b\n");
    assert_eq!(strip_bom(b"a,b\n"), b"a,b\n");
    assert_eq!(FileRecord::of("x.csv", b"a,b\n1,2\n3,4\n").rows, Some(2));
    assert_eq!(FileRecord::of("x.json", b"{}").rows, None);
}
