//! Running the binary and making scratch folders.

use std::path::PathBuf;
use std::process::{Command, Output};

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

/// A fresh, empty scratch folder unique to `name`.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("coherence-e2e-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

/// Whether `path` is a PNG file of plausible size.
pub fn is_png(path: &std::path::Path) -> bool {
    std::fs::read(path)
        .map(|b| b.len() > 1000 && b.starts_with(b"\x89PNG"))
        .unwrap_or(false)
}
