//! `deploy/slurm/study.sbatch` and `deploy/k8s/study-job.yaml`: every array index (Slurm) and
//! completion index (Kubernetes) run locally as the files run them, and the merge of their
//! shards equals an unsharded run; a shard alone writes raw tables only, and a merge with a
//! shard missing says which.

use std::path::{Path, PathBuf};

use crate::common::{run_in, run_ok, scratch, QUICK_TWO_LAPS};

fn repo_file(rel: &str) -> String {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    std::fs::read_to_string(root.join(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

/// The value after `key` on the line that holds it, up to the end of the line.
fn after<'a>(text: &'a str, key: &str) -> &'a str {
    text.lines()
        .find_map(|l| l.trim().strip_prefix(key))
        .unwrap_or_else(|| panic!("no line starting {key:?}"))
        .trim()
}

/// Shard counts the two files declare, checked to agree with their own index ranges.
fn shard_counts() -> (usize, usize) {
    let sbatch = repo_file("deploy/slurm/study.sbatch");
    let array = after(&sbatch, "#SBATCH --array=");
    let (lo, hi) = array.split_once('-').unwrap_or(("?", "?"));
    let shards: usize = after(&sbatch, "SHARDS=").parse().unwrap_or(0);
    assert_eq!(
        (lo, hi.parse::<usize>().ok()),
        ("0", shards.checked_sub(1)),
        "--array={array} vs SHARDS={shards}"
    );
    assert!(
        sbatch.contains("--shard \"$INDEX/$SHARDS\""),
        "the Slurm task runs its shard"
    );
    let job = repo_file("deploy/k8s/study-job.yaml");
    assert_eq!(after(&job, "completionMode:"), "Indexed");
    let completions: usize = after(&job, "completions:").parse().unwrap_or(0);
    let env_shards = job
        .split("name: SHARDS")
        .nth(1)
        .map(|rest| after(rest, "value:").trim_matches('"').to_string())
        .unwrap_or_default();
    assert_eq!(
        env_shards,
        completions.to_string(),
        "SHARDS must equal completions"
    );
    assert!(job.contains("--shard \"$JOB_COMPLETION_INDEX/$SHARDS\""));
    (shards, completions)
}

#[test]
fn every_array_index_runs_and_the_merge_equals_an_unsharded_run() {
    let dir = scratch("deploy");
    let (slurm, k8s) = shard_counts();
    let base = [&QUICK_TWO_LAPS[..], &["--subjects", "5", "--seed", "3"]].concat();
    let run = |extra: &[&str]| {
        let mut a: Vec<&str> = base.to_vec();
        a.extend_from_slice(extra);
        run_ok(&dir, &a);
    };
    run(&["--out", "whole"]);
    for (name, n) in [("slurm", slurm), ("k8s", k8s)] {
        let shards: Vec<PathBuf> = (0..n)
            .map(|k| dir.join(format!("{name}-shard-{k}")))
            .collect();
        for (k, out) in shards.iter().enumerate() {
            let shard = format!("{k}/{n}");
            let out = out.to_string_lossy().to_string();
            run(&["--shard", &shard, "--out", &out]);
        }
        let mut merge: Vec<String> = vec!["merge".into()];
        merge.extend(shards.iter().map(|p| p.to_string_lossy().to_string()));
        merge.extend(["--out".into(), format!("{name}-merged")]);
        let merge: Vec<&str> = merge.iter().map(String::as_str).collect();
        run_ok(&dir, &merge);
        for f in [
            "sessions.csv",
            "mqe.csv",
            "paths.csv",
            "table2.csv",
            "findings.json",
        ] {
            assert_eq!(
                std::fs::read(dir.join("whole").join(f)).unwrap_or_default(),
                std::fs::read(dir.join(format!("{name}-merged")).join(f)).unwrap_or_default(),
                "{name}: {f} differs between the unsharded run and the merge of {n} shards"
            );
        }
    }
    assert!(
        !dir.join("slurm-shard-0/report.md").exists(),
        "a shard writes raw tables only"
    );
    let missing = run_in(&dir, &["merge", "slurm-shard-0", "--out", "bad"]);
    assert!(!missing.status.success());
    let err = String::from_utf8_lossy(&missing.stderr);
    assert!(
        err.contains(&format!("shard 1/{slurm} is missing")),
        "{err}"
    );
}
