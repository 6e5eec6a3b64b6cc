//! `coherence bench sim` prints parseable JSON with positive rates.

use crate::common::{run_in, scratch};

#[test]
fn bench_sim_prints_json() {
    let dir = scratch("bench-sim");
    let out = run_in(&dir, &["bench", "sim", "--steps", "20000"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON on stdout");
    assert_eq!(v["bench"], "sim");
    assert!(v["result"]["single_core_steps_per_s"].as_f64().unwrap_or(0.0) > 0.0);
    assert!(v["result"]["all_cores_steps_per_s"].as_f64().unwrap_or(0.0) > 0.0);
    assert!(v["machine"]["logical_cores"].as_u64().unwrap_or(0) >= 1);
}
