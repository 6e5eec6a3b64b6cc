//! `coherence analyze` and `coherence export` as a user runs them.

use crate::common::{is_png, run_in, run_ok, scratch};

#[test]
fn a_session_folder_is_analysed_with_no_flags_and_exports_to_parquet_that_reads_back() {
    let dir = scratch("analyze-session");
    run_ok(
        &dir,
        &[
            "teach",
            "--case",
            "2",
            "--expertise",
            "novice",
            "--laps",
            "2",
            "--out",
            "sess",
        ],
    );
    let out = run_ok(&dir, &["analyze", "sess", "--out", "a", "--json"]);
    let summary: serde_json::Value =
        serde_json::from_slice(&out.stdout).expect("--json prints summary.json");
    assert_eq!(summary["episodes"], 3);
    for f in [
        "mqe.csv",
        "episodes.csv",
        "regions.csv",
        "summary.json",
        "sensor_map.json",
        "action_map.json",
        "mqe.svg",
        "episodes.svg",
    ] {
        assert!(dir.join("a").join(f).exists(), "{f} missing");
    }
    assert!(is_png(&dir.join("a/mqe.png")) && is_png(&dir.join("a/episodes.png")));
    let episodes = std::fs::read_to_string(dir.join("a/episodes.csv")).unwrap_or_default();
    assert!(
        episodes
            .starts_with("episode,examples,prediction_sensor,prediction_action,incoherence,rank\n"),
        "{episodes}"
    );

    run_ok(
        &dir,
        &["export", "sess", "--format", "lerobot", "--out", "lr"],
    );
    assert!(dir.join("lr/meta/info.json").exists());
    run_ok(&dir, &["analyze", "lr/data.parquet", "--out", "b"]);
    let ranks = |f: &str| -> Vec<String> {
        std::fs::read_to_string(dir.join(f))
            .unwrap_or_default()
            .lines()
            .skip(1)
            .map(|l| l.rsplit(',').next().unwrap_or("").to_string())
            .collect()
    };
    assert_eq!(
        ranks("a/episodes.csv"),
        ranks("b/episodes.csv"),
        "the exported data set scores as the session does"
    );
}

#[test]
fn csv_with_operators_writes_operators_csv() {
    let dir = scratch("analyze-csv");
    let mut text = String::from("t,x1,x2,y,ep,who\n");
    for k in 0..600 {
        let x = (k % 30) as f64 / 30.0;
        let (ep, who) = (k / 100, if k / 100 % 2 == 0 { "ann" } else { "bob" });
        text.push_str(&format!(
            "{k},{x},{},{},{ep},{who}\n",
            1.0 - x,
            if who == "ann" { x } else { 0.5 }
        ));
    }
    std::fs::write(dir.join("d.csv"), text).unwrap_or_default();
    run_ok(
        &dir,
        &[
            "analyze",
            "d.csv",
            "--sensor-cols",
            "x1,x2",
            "--action-cols",
            "y",
            "--episode-col",
            "ep",
            "--operator-col",
            "who",
            "--order-col",
            "t",
            "--map",
            "5x5",
            "--out",
            "o",
        ],
    );
    let ops = std::fs::read_to_string(dir.join("o/operators.csv")).unwrap_or_default();
    assert!(ops.starts_with("operator,examples,"), "{ops}");
    let episodes = std::fs::read_to_string(dir.join("o/episodes.csv")).unwrap_or_default();
    assert!(
        episodes.starts_with("episode,operator,examples,"),
        "{episodes}"
    );
}

#[test]
fn bad_input_names_the_place_and_leaves_nothing_behind() {
    let dir = scratch("analyze-bad");
    let cases: [(&str, &str, &str); 5] = [
        ("missing.csv", "a,b\n1,2\n", "no column 's'"),
        (
            "text.csv",
            "s,y\n1,2\nx,3\n",
            "row 2, column 's': 'x' is not a number",
        ),
        ("nan.csv", "s,y\n1,NaN\n", "row 1, column 'y'"),
        ("empty.csv", "s,y\n", "no data rows"),
        ("ragged.csv", "s,y\n1,2\n3\n", "line 3 has 1 fields"),
    ];
    for (name, text, needle) in cases {
        std::fs::write(dir.join(name), text).unwrap_or_default();
        let out_dir = format!("out-{name}");
        let out = run_in(
            &dir,
            &[
                "analyze",
                name,
                "--sensor-cols",
                "s",
                "--action-cols",
                "y",
                "--out",
                &out_dir,
            ],
        );
        assert!(!out.status.success(), "{name} accepted");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains(name) && err.contains(needle) && !err.contains("panicked"),
            "{name}: {err}"
        );
        assert!(
            !dir.join(&out_dir).exists(),
            "{name}: output folder created"
        );
    }
    let out = run_in(&dir, &["analyze", "missing.csv", "--sensor-cols", "s"]);
    assert!(!out.status.success());
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("give both --sensor-cols and --action-cols")
    );
}
