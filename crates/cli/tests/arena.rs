//! `coherence arena show` and the default job.

use crate::common::{is_png, run_in, run_ok, scratch};

#[test]
fn arena_show_draws_a_builtin_as_png_and_svg() {
    let dir = scratch("arena-show");
    run_ok(&dir, &["arena", "show", "paper", "--out", "paper.png"]);
    assert!(is_png(&dir.join("paper.png")));
    let out = run_in(&dir, &["arena", "show", "maze", "--out", "maze.svg"]);
    assert!(out.status.success());
    let svg = std::fs::read_to_string(dir.join("maze.svg")).unwrap_or_default();
    assert!(svg.contains("<svg") && svg.contains("20 walls"));
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().contains("partial"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left behind");
}

#[test]
fn arena_show_reads_a_file_and_reports_a_bad_one() {
    let dir = scratch("arena-file");
    std::fs::write(
        dir.join("ok.toml"),
        "outer = [[0,0],[400,0],[400,400],[0,400],[0,0]]\n[[start]]\nx = 200.0\ny = 200.0\nheading_deg = 0.0\n",
    )
    .unwrap();
    run_ok(&dir, &["arena", "show", "ok.toml", "--out", "ok.png"]);
    assert!(is_png(&dir.join("ok.png")));

    std::fs::write(dir.join("bad.toml"), "outer = [[0,0],[400,0],[400,400],[0,400]]\n[[start]]\nx = 200.0\ny = 200.0\nheading_deg = 0.0\n").unwrap();
    let out = run_in(&dir, &["arena", "show", "bad.toml", "--out", "bad.png"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("bad.toml:1: outer is open"), "{err}");
    assert!(!err.contains("panicked"));
    assert!(!dir.join("bad.png").exists());
}

#[test]
fn unknown_arena_lists_the_builtins() {
    let dir = scratch("arena-unknown");
    let out = run_in(&dir, &["arena", "show", "moon"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("paper, square, maze"));
}
