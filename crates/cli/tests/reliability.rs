//! What a user is promised whatever goes wrong: clear errors instead of panics or stack
//! traces, output folders that appear complete or not at all (also when interrupted), and
//! byte-identical outputs for the same seed, whatever the thread count.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use crate::common::{run_in, run_ok, scratch, write_recording};

fn stderr_of(dir: &Path, args: &[&str]) -> (i32, String) {
    let out = run_in(dir, args);
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// `coherence analyze` on the demo data's file `d.csv`, then `extra`.
fn analyze_demo<'a>(extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec![
        "analyze",
        "d.csv",
        "--sensor-cols",
        "s1,s2,s3,s4,s5,s6,s7,s8",
        "--action-cols",
        "left,right",
        "--episode-col",
        "episode",
    ];
    args.extend_from_slice(extra);
    args
}

/// A small 8 + 2 column data set whose actions follow the sensors.
fn write_demo_csv(path: &Path, rows: usize) {
    let mut text = String::from("episode,s1,s2,s3,s4,s5,s6,s7,s8,left,right\n");
    for i in 0..rows {
        let x = (i % 97) as f64 / 97.0;
        let y = (i % 89) as f64 / 89.0;
        text.push_str(&format!(
            "{},{x},{y},{},{},0,0,0,0,{},{}\n",
            i / 500,
            x * y,
            1.0 - x,
            10.0 * x,
            10.0 * y
        ));
    }
    std::fs::write(path, text).expect("demo data");
}

#[test]
fn plain_input_errors_print_one_line_and_no_stack_trace() {
    let dir = scratch("rel-errors");
    let out = Command::new(env!("CARGO_BIN_EXE_coherence"))
        .args(["analyze", "missing.csv"])
        .current_dir(&dir)
        .env("RUST_BACKTRACE", "1")
        .output()
        .expect("the coherence binary runs");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.starts_with("error: missing.csv"), "{err}");
    assert!(
        !err.contains("backtrace") && err.lines().count() == 1,
        "{err}"
    );
}

#[test]
fn a_negative_number_is_refused_by_its_range_not_as_an_unknown_flag() {
    let dir = scratch("rel-negative");
    let (code, err) = stderr_of(&dir, &["teach", "--expertise", "-1"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("give a number in [0, 1]"), "{err}");
    assert!(!err.contains("unexpected argument"), "{err}");
}

#[test]
fn map_sizes_whose_product_overflows_are_refused_without_a_panic() {
    let dir = scratch("rel-map");
    write_demo_csv(&dir.join("d.csv"), 50);
    let (code, err) = stderr_of(&dir, &analyze_demo(&["--map", "4294967296x4294967296"]));
    assert_eq!(code, 2, "a usage error: {err}");
    assert!(
        err.starts_with("error: --map 4294967296x4294967296: "),
        "{err}"
    );
    assert!(err.contains("at most 65536 nodes"), "{err}");
    assert!(
        !err.contains("panicked") && err.lines().count() == 1,
        "{err}"
    );
}

#[test]
fn a_folder_that_coherence_did_not_write_is_never_replaced() {
    let dir = scratch("rel-foreign");
    std::fs::create_dir_all(dir.join("mine")).expect("folder");
    std::fs::write(dir.join("mine/notes.txt"), "keep me").expect("file");
    let (code, err) = stderr_of(&dir, &["teach", "--laps", "1", "--out", "mine"]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("not an output of coherence"), "{err}");
    assert_eq!(
        std::fs::read_to_string(dir.join("mine/notes.txt")).ok(),
        Some("keep me".into())
    );
    // An earlier output is replaced whole.
    run_ok(&dir, &["teach", "--laps", "1", "--out", "sess"]);
    std::fs::write(dir.join("sess/stale.txt"), "old").expect("file");
    run_ok(&dir, &["teach", "--laps", "1", "--out", "sess"]);
    assert!(dir.join("sess/examples.csv").is_file());
    assert!(!dir.join("sess/stale.txt").exists());
    assert_eq!(hidden_leftovers(&dir), Vec::<String>::new());
}

/// Hidden staging or old folders a run left beside its output.
fn hidden_leftovers(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .map(|it| {
            it.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| n.contains(".partial") || n.contains(".old-"))
                .collect()
        })
        .unwrap_or_default()
}

/// Starts `args` in `dir` (with the environment `env`), waits until `ready(dir)` sees the
/// event that shows the run is under way (at most 60 s, else the test fails), then sends
/// `signal`; returns the exit code and what it printed on stderr.
fn interrupt_when(
    dir: &Path,
    args: &[&str],
    env: &[(&str, &Path)],
    signal: &str,
    ready: &dyn Fn(&Path) -> bool,
) -> (Option<i32>, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_coherence"))
        .args(args)
        .envs(env.iter().copied())
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the coherence binary starts");
    let deadline = Instant::now() + Duration::from_secs(60);
    while !ready(dir) {
        if let Ok(Some(_)) = child.try_wait() {
            panic!(
                "coherence {} ended before it could be interrupted",
                args.join(" ")
            );
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            panic!("coherence {}: no sign of progress in 60 s", args.join(" "));
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    let sent = Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(sent.success(), "kill {signal} failed");
    let out = child.wait_with_output().expect("coherence ends");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// [`interrupt_when`] the run's staging folder has appeared: it is past its checks and
/// working on its output.
fn interrupt(dir: &Path, args: &[&str], signal: &str) -> (Option<i32>, String) {
    interrupt_when(dir, args, &[], signal, &|d| !hidden_leftovers(d).is_empty())
}

fn check_interrupted_run_leaves_nothing(name: &str, args: &[&str], prepare: impl Fn(&Path)) {
    for signal in ["-INT", "-TERM"] {
        let dir = scratch(&format!("{name}{signal}"));
        prepare(&dir);
        let (code, err) = interrupt(&dir, args, signal);
        assert_eq!(code, Some(130), "{name} {signal}: {err}");
        assert!(
            !dir.join("out").exists(),
            "{name} {signal}: left an output folder"
        );
        assert_eq!(
            hidden_leftovers(&dir),
            Vec::<String>::new(),
            "{name} {signal}"
        );
    }
}

#[test]
fn an_interrupted_study_leaves_no_folder_and_a_rerun_succeeds() {
    let args = [
        "study",
        "--behavior",
        "wall-following",
        "--subjects",
        "12",
        "--out",
        "out",
    ];
    check_interrupted_run_leaves_nothing("rel-int-study", &args, |_| {});
    let dir = scratch("rel-int-study-rerun");
    interrupt(&dir, &args, "-INT");
    run_ok(&dir, &["study", "--quick", "--out", "out"]);
    assert!(dir.join("out/report.md").is_file());
}

#[test]
fn an_interrupted_analysis_leaves_no_folder_and_a_rerun_succeeds() {
    let args = analyze_demo(&["--out", "out"]);
    let prepare = |d: &Path| write_demo_csv(&d.join("d.csv"), 120_000);
    check_interrupted_run_leaves_nothing("rel-int-analyze", &args, prepare);
    let dir = scratch("rel-int-analyze-rerun");
    write_demo_csv(&dir.join("d.csv"), 2_000);
    run_ok(&dir, &args);
    assert!(dir.join("out/summary.json").is_file());
}

/// The entries of folder `dir` (none if it does not exist).
fn entries(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map(|it| {
            it.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    names
}

#[test]
fn an_analysis_of_a_recording_leaves_nothing_behind_and_names_it() {
    // A recording is read where it lies: no session folder is made of it in the temporary
    // folder (an earlier version did, and left it there after Ctrl-C).
    let dir = scratch("rel-mcap-whole");
    let tmp = dir.join("tmp");
    std::fs::create_dir_all(&tmp).expect("tmp");
    write_recording(&dir.join("session.mcap"), 1);
    run_ok_with(
        &dir,
        ("TMPDIR", tmp.as_os_str()),
        &["analyze", "session.mcap", "--out", "out"],
    );
    assert_eq!(entries(&tmp), Vec::<String>::new());
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("out/summary.json")).expect("summary"))
            .expect("summary JSON");
    assert_eq!(summary["files"], serde_json::json!(["session.mcap"]));
}

/// The id of a process that has ended.
fn dead_pid() -> u32 {
    let mut child = Command::new("true").spawn().expect("true runs");
    let pid = child.id();
    child.wait().expect("true ends");
    pid
}

#[test]
fn leftovers_of_a_killed_run_are_removed_by_the_next_run_and_live_ones_kept() {
    let dir = scratch("rel-leftovers");
    run_ok(&dir, &["teach", "--laps", "1", "--out", "sess"]);
    let dead = dead_pid();
    // A run killed outright while writing, and one killed while removing the output it
    // replaced (its marker already gone); a run of a process that is alive (this test).
    let alive = std::process::id();
    for name in [
        format!(".sess.partial-{dead}"),
        format!(".sess.old-{dead}"),
        format!(".sess.partial-{alive}"),
    ] {
        std::fs::create_dir_all(dir.join(&name).join("figs")).expect("leftover");
        std::fs::write(dir.join(&name).join("figs/mqe.csv"), "p\n1\n").expect("file");
    }
    run_ok(&dir, &["teach", "--laps", "1", "--out", "sess"]);
    assert_eq!(
        hidden_leftovers(&dir),
        vec![format!(".sess.partial-{alive}")],
        "the dead runs' folders go, the live run's stays"
    );
    assert!(dir.join("sess/.coherence-output").is_file());
    assert!(dir.join("sess/examples.csv").is_file());
}

#[test]
fn an_interrupt_while_the_replaced_output_is_removed_leaves_the_new_output_whole() {
    // Regression: `.NAME.old-PID` stayed behind when the run was interrupted while it removed
    // the output it had just replaced.
    let dir = scratch("rel-int-replace");
    run_ok(&dir, &["teach", "--laps", "1", "--out", "sess"]);
    let before = std::fs::read(dir.join("sess/examples.csv")).expect("examples.csv");
    // Enough files that removing them takes a while.
    let bulk = dir.join("sess/bulk");
    std::fs::create_dir_all(&bulk).expect("bulk");
    for i in 0..40_000 {
        std::fs::write(bulk.join(i.to_string()), "").expect("bulk file");
    }
    let args = ["teach", "--laps", "1", "--seed", "2", "--out", "sess"];
    let (code, err) = interrupt_when(&dir, &args, &[], "-INT", &|d| {
        hidden_leftovers(d).iter().any(|n| n.contains(".old-"))
    });
    assert_eq!(code, Some(130), "{err}");
    assert_eq!(hidden_leftovers(&dir), Vec::<String>::new());
    // The new output is in place, whole: marker, files and none of the old ones.
    assert!(dir.join("sess/.coherence-output").is_file());
    assert!(!dir.join("sess/bulk").exists());
    let after = std::fs::read(dir.join("sess/examples.csv")).expect("examples.csv");
    assert_ne!(before, after, "seed 2's session, not seed 1's");
    run_ok(&dir, &["teach", "--laps", "1", "--out", "sess"]);
    assert_eq!(hidden_leftovers(&dir), Vec::<String>::new());
}

/// Every file under `root`, by relative path, with the wall-clock times and peak memory taken
/// out: those are the only values that may differ between two runs with the same seed.
fn contents(root: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    fn walk(root: &Path, dir: &Path, out: &mut BTreeMap<PathBuf, Vec<u8>>) {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        for e in entries.filter_map(|e| e.ok()) {
            let path = e.path();
            if path.is_dir() {
                walk(root, &path, out);
                continue;
            }
            let bytes = std::fs::read(&path).unwrap_or_default();
            let rel = path.strip_prefix(root).unwrap_or(&path).to_path_buf();
            out.insert(rel, without_times(&path, bytes));
        }
    }
    let mut out = BTreeMap::new();
    walk(root, root, &mut out);
    out
}

fn without_times(path: &Path, bytes: Vec<u8>) -> Vec<u8> {
    match path.extension().and_then(|e| e.to_str()) {
        Some("json") => match serde_json::from_slice::<serde_json::Value>(&bytes) {
            Ok(mut v) => {
                if let Some(m) = v.as_object_mut() {
                    // How long and how much memory a run took are measurements, not results.
                    m.remove("seconds");
                    m.remove("peak_rss_mib");
                }
                v.to_string().into_bytes()
            }
            Err(_) => bytes,
        },
        Some("md") => String::from_utf8_lossy(&bytes)
            .lines()
            .filter(|l| !l.contains("wall-clock"))
            .collect::<Vec<_>>()
            .join("\n")
            .into_bytes(),
        _ => bytes,
    }
}

fn assert_same_outputs(a: &Path, b: &Path) {
    let (ca, cb) = (contents(a), contents(b));
    assert!(ca.len() > 3, "{}: too few files", a.display());
    assert_eq!(
        ca.keys().collect::<Vec<_>>(),
        cb.keys().collect::<Vec<_>>(),
        "file lists differ"
    );
    for (path, bytes) in &ca {
        assert!(
            cb[path] == *bytes,
            "{} differs between runs",
            path.display()
        );
    }
}

/// Runs `args` in `dir` with the environment variable `var` set, and fails unless it succeeds.
fn run_ok_with(dir: &Path, var: (&str, &std::ffi::OsStr), args: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_coherence"))
        .args(args)
        .current_dir(dir)
        .env(var.0, var.1)
        .output()
        .expect("the coherence binary runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn the_same_seed_gives_identical_outputs_whatever_the_thread_count() {
    let dir = scratch("rel-determinism");
    for (threads, out) in [("1", "one"), ("2", "two"), ("2", "again")] {
        run_ok_with(
            &dir,
            ("RAYON_NUM_THREADS", threads.as_ref()),
            &["study", "--quick", "--out", &format!("study-{out}")],
        );
        run_ok_with(
            &dir,
            ("RAYON_NUM_THREADS", threads.as_ref()),
            &[
                "teach",
                "--laps",
                "2",
                "--seed",
                "7",
                "--out",
                &format!("teach-{out}"),
            ],
        );
        run_ok_with(
            &dir,
            ("RAYON_NUM_THREADS", threads.as_ref()),
            &["analyze", "teach-one", "--out", &format!("analyze-{out}")],
        );
    }
    for what in ["study", "teach", "analyze"] {
        assert_same_outputs(
            &dir.join(format!("{what}-one")),
            &dir.join(format!("{what}-two")),
        );
        assert_same_outputs(
            &dir.join(format!("{what}-one")),
            &dir.join(format!("{what}-again")),
        );
    }
}
