//! `coherence study --quick`, sharding and merging, and `coherence evolve`, as a user runs them.

use std::path::Path;

use crate::common::{is_png, run_in, run_ok, scratch, words, QUICK_TWO_LAPS};

fn csv_rows(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let header = r
        .headers()
        .map(|h| h.iter().map(str::to_string).collect())
        .unwrap_or_default();
    let rows = r
        .records()
        .map(|x| {
            x.map(|x| x.iter().map(str::to_string).collect())
                .unwrap_or_default()
        })
        .collect();
    (header, rows)
}

#[test]
fn quick_study_writes_every_output_with_the_expected_shape() {
    let dir = scratch("study-quick");
    run_ok(&dir, &["study", "--quick", "--out", "q"]);
    let q = dir.join("q");

    let (header, rows) = csv_rows(&q.join("sessions.csv"));
    for col in [
        "behavior",
        "subject",
        "expertise",
        "case",
        "lap",
        "interventions",
        "examples",
        "prediction_sensor",
        "prediction_action",
        "performance",
        "solo_finish_share",
        "solo_progress",
        "censored",
    ] {
        assert!(
            header.iter().any(|h| h == col),
            "sessions.csv lacks {col}: {header:?}"
        );
    }
    // 3 subjects × 2 behaviours × 4 cases × (teleoperation + 4 laps).
    assert_eq!(rows.len(), 3 * 2 * 4 * 5);
    let perf_col = header.iter().position(|h| h == "performance").unwrap_or(0);
    let lap_col = header.iter().position(|h| h == "lap").unwrap_or(0);
    for r in rows
        .iter()
        .filter(|r| r[0] == "wall-following" && r[lap_col] != "0")
    {
        let p: f64 = r[perf_col].parse().unwrap_or(f64::NAN);
        assert!(p.is_finite() && p > 0.0, "performance missing in {r:?}");
    }

    let (mh, mrows) = csv_rows(&q.join("mqe.csv"));
    assert_eq!(
        mh,
        [
            "behavior",
            "subject",
            "case",
            "p",
            "lap",
            "mqe_sensor",
            "mqe_action"
        ]
    );
    assert!(mrows.len() > 100);

    let (th, trows) = csv_rows(&q.join("table2.csv"));
    assert_eq!(trows.len(), 4, "one row per case");
    assert!(th.iter().any(|h| h == "paper_examples_saved_pct"));
    let md = std::fs::read_to_string(q.join("table2.md")).unwrap_or_default();
    assert!(md.contains("| 4 |") && md.contains("151"), "{md}");

    let findings: serde_json::Value =
        serde_json::from_slice(&std::fs::read(q.join("findings.json")).unwrap_or_default())
            .expect("findings.json parses");
    // --quick runs no positive control.
    assert_eq!(findings.as_array().map(Vec::len), Some(14));
    for f in findings.as_array().into_iter().flatten() {
        assert!(
            matches!(
                f["verdict"].as_str(),
                Some("holds" | "does not hold" | "untestable")
            ),
            "{f}"
        );
        assert!(f["evidence"].as_str().is_some_and(|e| !e.is_empty()));
        assert!(f["censoring"].is_string());
        assert!(f["reading"].as_str().is_some_and(|e| !e.is_empty()));
    }

    for fig in ["fig4", "fig5", "fig6", "fig7", "fig8", "fig9", "fig10"] {
        assert!(is_png(&q.join(format!("{fig}.png"))), "{fig}.png");
        let svg = std::fs::read_to_string(q.join(format!("{fig}.svg"))).unwrap_or_default();
        assert!(svg.starts_with("<svg"), "{fig}.svg");
    }
    let report = std::fs::read_to_string(q.join("report.md")).unwrap_or_default();
    assert!(report.contains("## Findings of the paper") && report.contains("![fig7](fig7.png)"));
    assert!(report.contains("## Stopping rule against baselines") && report.contains("| oracle |"));
    assert!(report.contains("holds") && report.contains("wall-clock time"));
    let info: serde_json::Value =
        serde_json::from_slice(&std::fs::read(q.join("study.json")).unwrap_or_default())
            .expect("study.json parses");
    assert_eq!(info["subjects"], 3);
}

#[test]
fn bad_study_flags_are_rejected() {
    let dir = scratch("study-flags");
    for args in [
        &["study", "--shard", "2/2"][..],
        &["study", "--subjects", "0"],
        &["study", "--behavior", "dancing"],
        &["study", "--profile", "learning-curve", "--quick"],
        &["study", "--profile", "sideways"],
        &["evolve", "--case", "9"],
    ] {
        let out = run_in(&dir, args);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    std::fs::write(dir.join("ref.json"), "{\"not\": \"a reference\"}").unwrap_or_default();
    let out = run_in(&dir, &["study", "--quick", "--reference", "ref.json"]);
    assert!(!out.status.success());
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("ref.json: not a reference controller file")
    );
}

#[test]
fn evolve_writes_a_reference_that_scores_2_on_itself() {
    let dir = scratch("evolve");
    run_ok(
        &dir,
        &words("evolve --generations 3 --population 8 --out ref.json"),
    );
    let r: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("ref.json")).unwrap_or_default())
            .expect("reference parses");
    let (d, t) = (
        r["d_ref_mm"].as_f64().unwrap_or(0.0),
        r["t_ref_s"].as_f64().unwrap_or(0.0),
    );
    let (a1, a2) = (
        r["alpha1"].as_f64().unwrap_or(0.0),
        r["alpha2"].as_f64().unwrap_or(0.0),
    );
    assert!(d > 0.0 && t > 0.0);
    assert!(
        (a1 * d + a2 * t - 2.0).abs() < 1e-9,
        "the reference scores 2 by definition"
    );
}

#[test]
fn compare_pairs_studies_per_subject_and_refuses_other_subjects() {
    let dir = scratch("study-compare");
    let study = |out: &str, extra: &[&str]| {
        let base = [
            "study",
            "--quick",
            "--behavior",
            "wall-following",
            "--heldout",
        ];
        run_ok(&dir, &[&base[..], extra, &["--out", out]].concat());
    };
    study("a", &[]);
    study("odo", &["--memory", "odometry"]);
    study("seed2", &["--seed", "2"]);
    let out = run_ok(&dir, &["compare", "a", "a", "odo", "--lap", "4"]);
    let text = String::from_utf8_lossy(&out.stdout);
    let rows: Vec<&str> = text.lines().collect();
    assert_eq!(
        rows.len(),
        5,
        "header, rule, the base and two others: {text}"
    );
    assert!(
        rows[2].starts_with("| a | ") && !rows[2].contains("p ="),
        "{text}"
    );
    // A study against itself: every subject's change is zero, which the sign test cannot
    // call either way.
    assert_eq!(rows[3].matches("(+0.00, p = 1.000)").count(), 3, "{text}");
    assert!(rows[4].starts_with("| odo | "), "{text}");
    let refused = run_in(&dir, &["compare", "a", "seed2"]);
    assert!(!refused.status.success());
    let said = String::from_utf8_lossy(&refused.stderr);
    assert!(said.contains("would not pair"), "{said}");
}

#[test]
fn a_heldout_study_scores_each_teacher_alone_and_its_shards_merge_to_the_same() {
    let dir = scratch("study-teacher");
    let base = [&QUICK_TWO_LAPS[..], &["--subjects", "4", "--heldout"]].concat();
    let run = |extra: &[&str]| run_ok(&dir, &[&base[..], extra].concat());
    run(&["--out", "whole"]);
    run(&["--shard", "0/2", "--out", "s0"]);
    run(&["--shard", "1/2", "--out", "s1"]);
    run_ok(&dir, &["merge", "s0", "s1", "--out", "merged"]);
    let (header, rows) = csv_rows(&dir.join("whole/teacher.csv"));
    assert_eq!(
        header,
        [
            "behavior",
            "subject",
            "case",
            "performance",
            "performance_sd",
            "solo_finish_share"
        ]
    );
    assert_eq!(rows.len(), 4 * 4, "one row per subject and case");
    for r in &rows {
        let eq4: f64 = r[3].parse().unwrap_or(f64::NAN);
        // The reference controller scores 2; no teacher drives a lap at half its score or
        // its distance, and eq. 4's cap (twice the limit) bounds it above.
        assert!(eq4 > 1.0 && eq4 < 30.0, "{r:?}");
    }
    assert_eq!(
        std::fs::read(dir.join("whole/teacher.csv")).unwrap_or_default(),
        std::fs::read(dir.join("merged/teacher.csv")).unwrap_or_default(),
        "teacher.csv differs between the whole study and the merge of its shards"
    );
    // The report's section (the report also holds the wall-clock time, which differs).
    let section = |study: &str| {
        let report = std::fs::read_to_string(dir.join(study).join("report.md")).unwrap_or_default();
        report
            .split("## The learner against its teacher")
            .nth(1)
            .and_then(|s| s.split("\n## ").next())
            .unwrap_or_default()
            .to_string()
    };
    let whole = section("whole");
    for case in 1..=4 {
        assert!(whole.contains(&format!("\n| {case} | ")), "{whole}");
    }
    assert_eq!(whole, section("merged"));
    // The same study without --heldout, its last flag.
    let plain = run_in(
        &dir,
        &[&base[..base.len() - 1], &["--out", "plain"]].concat(),
    );
    assert!(plain.status.success());
    assert!(
        !dir.join("plain/teacher.csv").exists(),
        "without --heldout no teacher is scored"
    );
}
