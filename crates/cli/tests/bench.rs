//! `coherence bench sim` prints parseable JSON with positive rates.

use crate::common::{run_in, run_ok, scratch};

#[test]
fn bench_sim_prints_json() {
    let dir = scratch("bench-sim");
    let out = run_ok(&dir, &["bench", "sim", "--steps", "20000"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON on stdout");
    assert_eq!(v["bench"], "sim");
    assert!(
        v["result"]["single_core_steps_per_s"]
            .as_f64()
            .unwrap_or(0.0)
            > 0.0
    );
    assert!(v["result"]["all_cores_steps_per_s"].as_f64().unwrap_or(0.0) > 0.0);
    assert!(v["machine"]["logical_cores"].as_u64().unwrap_or(0) >= 1);
}

#[test]
fn bench_mqe_reports_exact_agreement_and_a_ratio() {
    let dir = scratch("bench-mqe");
    let out = run_ok(&dir, &["bench", "mqe", "--n", "300,600", "--map", "5x5"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON on stdout");
    let rows = v["rows"].as_array().expect("rows");
    assert_eq!(rows.len(), 2);
    for r in rows {
        assert!(r["max_relative_difference"].as_f64().unwrap_or(1.0) <= 1e-9);
        assert!(r["speedup"].as_f64().unwrap_or(0.0) > 0.0);
        assert!(r["bytes_per_example"].as_f64().unwrap_or(1e9) <= 64.0 * 4.0);
    }
    let bad = run_in(&dir, &["bench", "mqe", "--map", "10by10"]);
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("expected WIDTHxHEIGHT"));
}

#[test]
fn bench_serve_drives_clients_and_reports_ticks() {
    let dir = scratch("bench-serve");
    let out = run_ok(
        &dir,
        &["bench", "serve", "--clients", "4", "--seconds", "2"],
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON on stdout");
    assert_eq!(v["bench"], "serve");
    assert_eq!(v["clients"], 4);
    assert_eq!(v["dropped_or_failed_sessions"], 0, "{v}");
    // Four clients for about two seconds at 10 Hz each.
    assert!(
        v["tick_interval_ms"]["count"].as_u64().unwrap_or(0) >= 4 * 10,
        "{v}"
    );
    assert!(
        v["tick_interval_ms"]["p50"].as_f64().unwrap_or(0.0) > 50.0,
        "{v}"
    );
    let bad = run_in(&dir, &["bench", "serve", "--clients", "0"]);
    assert!(!bad.status.success());
}
