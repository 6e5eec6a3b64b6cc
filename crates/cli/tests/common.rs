//! Running the binary and making scratch folders.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A quick wall-following study of two laps: what the sharding tests vary.
pub const QUICK_TWO_LAPS: [&str; 6] = [
    "study",
    "--quick",
    "--behavior",
    "wall-following",
    "--laps",
    "2",
];

/// Runs `coherence` with `args` in `dir`.
pub fn run_in(dir: &std::path::Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_coherence"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the coherence binary runs")
}

/// Runs `coherence` with `args` in `dir` and fails the test, showing stderr, unless it
/// succeeds.
pub fn run_ok(dir: &std::path::Path, args: &[&str]) -> Output {
    let out = run_in(dir, args);
    assert!(
        out.status.success(),
        "coherence {}: {}",
        args.join(" "),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// The words of a command line (no word holds a space), e.g. `words("teach --laps 2")`.
pub fn words(line: &'static str) -> Vec<&'static str> {
    line.split_whitespace().collect()
}

/// The other side's software that `.ci/run` installs, named by the environment variable
/// `var` (a Python with the readers, or a `node_modules` folder). Unset, it is `None` and the
/// test says that `check` is left to `.ci/run`; but a CI run must not pass without the other
/// side's verdict, so under `CI` an unset `var` fails the test.
pub fn other_side(var: &str, check: &str) -> Option<std::ffi::OsString> {
    let found = std::env::var_os(var);
    if found.is_none() {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI is set but {var} is not: {check} would be skipped (.ci/run sets it)"
        );
        println!("{var} not set: {check} is left to .ci/run");
    }
    found
}

/// Runs `command` on `scripts/SCRIPT FILE` and fails the test, showing what it printed,
/// unless it succeeds; what it printed on stdout.
pub fn run_script(
    mut command: Command,
    script: &str,
    file: &std::path::Path,
    what: &str,
) -> String {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scripts")
        .join(script);
    let out = command
        .arg(&path)
        .arg(file)
        .output()
        .expect("the checker runs");
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "{what}: {text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    text
}

/// A fresh, empty scratch folder unique to `name`, removed when it goes out of scope (so that
/// test runs do not pile studies and recordings up in the temporary folder), but kept, and
/// its path printed, when the test is failing: what a failed run wrote is worth a look.
pub struct Scratch(PathBuf);

impl std::ops::Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<Path> for Scratch {
    fn as_ref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<std::ffi::OsStr> for Scratch {
    fn as_ref(&self) -> &std::ffi::OsStr {
        self.0.as_os_str()
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        if std::thread::panicking() {
            eprintln!(
                "the failing test's scratch folder is kept: {}",
                self.0.display()
            );
        } else {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

/// A [`Scratch`] folder for `name`.
pub fn scratch(name: &str) -> Scratch {
    let dir = std::env::temp_dir().join(format!("coherence-e2e-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    Scratch(dir)
}

/// Whether `path` is a PNG file of plausible size.
pub fn is_png(path: &std::path::Path) -> bool {
    std::fs::read(path)
        .map(|b| b.len() > 1000 && b.starts_with(b"\x89PNG"))
        .unwrap_or(false)
}

/// Writes `path`: a `session.mcap` as `coherence serve` records it, of a synthetic expert
/// teaching wall following for `laps` interactive laps.
pub fn write_recording(path: &std::path::Path, laps: u32) {
    use coherence_teach::mcap_record::{session_info, McapRecorder};
    use coherence_teach::{preset, Behavior, SessionConfig, SessionRun, SyntheticTeacher, Teacher};
    let mut config = SessionConfig::new(
        Behavior::WallFollowing,
        coherence_learn::NoiseCase::Case3,
        5,
    );
    config.laps = laps;
    let mut teacher = SyntheticTeacher::new(Behavior::WallFollowing, preset::EXPERT);
    let mut run = SessionRun::new(&config).expect("a valid session");
    let info = session_info(&config, "synthetic");
    let mut rec = McapRecorder::new(std::io::Cursor::new(Vec::new()), &info, 0).expect("recorder");
    while !run.done() {
        let stick = run.decide(&mut teacher);
        let step = run.step_marked(stick, teacher.correcting()).expect("tick");
        rec.tick(&step, stick).expect("recorded tick");
    }
    let bytes = rec.finish().expect("finished recording").into_inner();
    std::fs::write(path, bytes).expect("session.mcap");
}

/// A single-threaded tokio runtime for a test that talks to the server or a browser.
pub fn runtime() -> tokio::runtime::Runtime {
    tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .expect("runtime")
}
