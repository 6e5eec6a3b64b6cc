//! `coherence analyze` and `coherence export` as a user runs them.

use crate::common::{is_png, run_in, run_ok, scratch, words};

/// The number in `text` right after `label` (e.g. "3417 examples" → 3417 for "examples").
fn count_before(text: &str, label: &str) -> Option<u64> {
    let words: Vec<&str> = text.split_whitespace().collect();
    words
        .windows(2)
        .find(|w| w[1].trim_end_matches([',', ';']) == label)
        .and_then(|w| w[0].parse().ok())
}

#[test]
fn teach_export_and_analyze_count_the_same_examples_and_the_export_scores_as_the_session() {
    let dir = scratch("analyze-session");
    let taught = run_ok(
        &dir,
        &words("teach --case 2 --expertise novice --laps 2 --out sess"),
    );
    let examples = count_before(&String::from_utf8_lossy(&taught.stdout), "examples");
    assert!(examples.is_some_and(|n| n > 0), "teach prints its examples");
    let out = run_ok(&dir, &["analyze", "sess", "--out", "a", "--json"]);
    let summary: serde_json::Value =
        serde_json::from_slice(&out.stdout).expect("--json prints summary.json");
    // The learner was not fed the teleoperation lap, so neither is the analysis.
    assert_eq!(summary["episodes"], 2);
    assert_eq!(summary["rows"].as_u64(), examples);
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
        episodes.starts_with(
            "episode,examples,prediction_sensor,prediction_action,incoherence,support,evidence,rank\n"
        ),
        "{episodes}"
    );
    // Two episodes: each is judged by the other alone, so none is named least coherent.
    assert_eq!(summary["least_coherent_episodes"], serde_json::json!([]));
    assert!(summary["ranking_note"].is_string(), "{summary}");

    let exported = run_ok(
        &dir,
        &["export", "sess", "--format", "lerobot", "--out", "lr"],
    );
    let said = String::from_utf8_lossy(&exported.stdout).to_string();
    assert_eq!(count_before(&said, "examples"), examples, "{said}");
    assert!(dir.join("lr/meta/info.json").exists());
    assert!(dir.join("lr/data/chunk-000/file-000.parquet").exists());
    let out = run_ok(&dir, &["analyze", "lr", "--out", "b", "--json"]);
    let from_export: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap_or_default();
    assert_eq!(from_export["rows"].as_u64(), examples);
    assert_eq!(from_export["fps"], 10.0);
    let column = |f: &str, c: usize| -> Vec<String> {
        std::fs::read_to_string(dir.join(f))
            .unwrap_or_default()
            .lines()
            .skip(1)
            .map(|l| l.split(',').nth(c).unwrap_or("").to_string())
            .collect()
    };
    // The export stores float32, as LeRobot does: the same ranks, scores equal to 1e-6.
    assert_eq!(column("a/episodes.csv", 7), column("b/episodes.csv", 7));
    let scores = |f: &str| -> Vec<f64> {
        column(f, 4)
            .iter()
            .map(|v| v.parse().unwrap_or(f64::NAN))
            .collect()
    };
    for (a, b) in scores("a/episodes.csv")
        .iter()
        .zip(scores("b/episodes.csv"))
    {
        assert!(
            (a - b).abs() < 1e-6,
            "the export scores as the session: {a} vs {b}"
        );
    }

    // Streamed: the same scores and ranks, bit for bit, with no MQE series or eq. 3.
    let out = run_ok(&dir, &["analyze", "lr", "--stream", "--out", "s", "--json"]);
    let streamed: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap_or_default();
    assert_eq!(streamed["rows"], from_export["rows"]);
    assert_eq!(
        streamed["ranking_stability"],
        from_export["ranking_stability"]
    );
    for c in [0, 1, 4, 5, 6, 7] {
        assert_eq!(
            column("s/episodes.csv", c),
            column("b/episodes.csv", c),
            "column {c}"
        );
    }
    assert!(column("s/episodes.csv", 2).iter().all(String::is_empty));
    let mqe_rows = std::fs::read_to_string(dir.join("s/mqe.csv")).unwrap_or_default();
    assert_eq!(mqe_rows.lines().count(), 2, "{mqe_rows}");
    assert!(is_png(&dir.join("s/episodes.png")) && !dir.join("s/mqe.png").exists());

    // Exporting again replaces the earlier export whole.
    run_ok(&dir, &["export", "sess", "--out", "lr"]);
    assert!(dir.join("lr/meta/info.json").exists());

    // With the teleoperation lap, all three agree again.
    let out = run_ok(&dir, &words("analyze sess --include-teleop --out c --json"));
    let with_teleop: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap_or_default();
    assert_eq!(with_teleop["episodes"], 3);
    let exported = run_ok(
        &dir,
        &["export", "sess", "--include-teleop", "--out", "lr2"],
    );
    assert_eq!(
        count_before(&String::from_utf8_lossy(&exported.stdout), "examples"),
        with_teleop["rows"].as_u64()
    );
}

#[test]
fn several_csv_files_or_their_folder_are_one_data_set() {
    let dir = scratch("analyze-multi");
    std::fs::create_dir_all(dir.join("parts")).unwrap_or_default();
    let mut all = String::from("x1,x2,y,ep\n");
    let mut parts = [String::from("x1,x2,y,ep\n"), String::from("x1,x2,y,ep\n")];
    for k in 0..400 {
        let x = (k % 20) as f64 / 20.0;
        let ep = k / 80;
        let y = if ep == 4 {
            (k * 7 % 20) as f64 / 20.0
        } else {
            x
        };
        let line = format!("{x},{},{y},{ep}\n", 1.0 - x);
        all.push_str(&line);
        parts[usize::from(k >= 200)].push_str(&line);
    }
    std::fs::write(dir.join("all.csv"), all).unwrap_or_default();
    for (i, p) in parts.iter().enumerate() {
        std::fs::write(dir.join(format!("parts/p{i}.csv")), p).unwrap_or_default();
    }
    let flags = [
        "--sensor-cols",
        "x1,x2",
        "--action-cols",
        "y",
        "--episode-col",
        "ep",
        "--map",
        "5x5",
    ];
    let run = |inputs: &[&str], out: &str| {
        let mut args = vec!["analyze"];
        args.extend_from_slice(inputs);
        args.extend_from_slice(&flags);
        args.extend_from_slice(&["--out", out]);
        run_ok(&dir, &args);
        std::fs::read_to_string(dir.join(out).join("episodes.csv")).unwrap_or_default()
    };
    let merged = run(&["all.csv"], "m");
    assert_eq!(run(&["parts"], "f"), merged);
    assert_eq!(run(&["parts/p0.csv", "parts/p1.csv"], "l"), merged);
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
    let columns = [
        "analyze",
        "d.csv",
        "--sensor-cols",
        "x1,x2",
        "--action-cols",
        "y",
    ];
    let with = |more: &[&'static str]| -> Vec<&'static str> { [&columns[..], more].concat() };
    run_ok(
        &dir,
        &with(&words(
            "--episode-col ep --operator-col who --order-col t --map 5x5 --out o",
        )),
    );
    let ops = std::fs::read_to_string(dir.join("o/operators.csv")).unwrap_or_default();
    assert!(ops.starts_with("operator,examples,"), "{ops}");
    // Sorting needs the whole data set, which streaming does not hold: refused, with nothing
    // written.
    let sorted_stream = run_in(
        &dir,
        &with(&["--order-col", "t", "--stream", "--out", "streamed"]),
    );
    let said = String::from_utf8_lossy(&sorted_stream.stderr);
    assert_eq!(
        sorted_stream.status.code(),
        Some(2),
        "a usage error: {said}"
    );
    assert!(
        said.contains("--order-col") && said.contains("--stream"),
        "{said}"
    );
    assert!(!dir.join("streamed").exists());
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
            "data row 2 (line 3), column 's': 'x' is not a number",
        ),
        ("nan.csv", "s,y\n1,NaN\n", "data row 1 (line 2), column 'y'"),
        ("empty.csv", "s,y\n", "no data rows"),
        (
            "ragged.csv",
            "s,y\n1,2\n3\n",
            "data row 2 (line 3) has 1 fields",
        ),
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

#[test]
fn bench_analyze_runs_the_whole_command_on_a_lerobot_dataset() {
    let dir = scratch("bench-analyze");
    let out = run_ok(
        &dir,
        &["bench", "analyze", "--rows", "3000", "--mqe-every", "100"],
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap_or_default();
    assert_eq!(json["rows"], 3000);
    assert_eq!(json["episodes"], 6);
    assert_eq!(
        json["operators"], 6,
        "6 episodes, operators take turns: 0..5"
    );
    assert_eq!(json["data_files"], 1);
    assert!(json["seconds"].as_f64().is_some_and(|s| s > 0.0), "{json}");
    assert!(
        json["ranking_stability"]["spearman_min"].is_number(),
        "{json}"
    );
}
