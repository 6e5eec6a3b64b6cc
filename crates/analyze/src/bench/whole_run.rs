//! `coherence bench analyze`: the `analyze` command line it runs as its own process on a
//! synthetic LeRobot data set ([`crate::export::synthetic`]), and the JSON it reports from
//! that run's own summary.

use std::ffi::OsString;
use std::path::Path;

/// How `bench analyze` runs the analyzer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WholeRun {
    /// Frames in the data set.
    pub rows: usize,
    /// Exact MQE every N rows (held in memory only).
    pub mqe_every: usize,
    /// Sensor-map seeds for the ranking's stability.
    pub stability_seeds: usize,
    /// `analyze --stream`.
    pub stream: bool,
}

impl WholeRun {
    /// The `analyze` command line (without the program name) that scores `data` into `out`
    /// with the operator named in each episode's task, printing its summary as JSON.
    pub fn command_line(&self, data: &Path, out: &Path) -> Vec<OsString> {
        let mut command: Vec<OsString> = vec![
            "analyze".into(),
            data.into(),
            "--operator-col".into(),
            "task".into(),
            "--json".into(),
            "--mqe-every".into(),
            self.mqe_every.to_string().into(),
            "--stability-seeds".into(),
            self.stability_seeds.to_string().into(),
            "--out".into(),
            out.into(),
        ];
        if self.stream {
            command.push("--stream".into());
        }
        command
    }

    /// The benchmark's JSON: `seconds` of the whole process, `summary` as it printed it (its
    /// phases and its own peak memory), `write_seconds` spent writing the data set first.
    pub fn report(
        &self,
        machine: serde_json::Value,
        write_seconds: f64,
        seconds: f64,
        summary: &serde_json::Value,
    ) -> serde_json::Value {
        let core = summary["seconds"]["analyze"].as_f64().unwrap_or(f64::NAN);
        serde_json::json!({
            "bench": "analyze",
            "machine": machine,
            "command": "coherence analyze DATASET --operator-col task",
            "rows": self.rows,
            "mqe_every": (!self.stream).then_some(self.mqe_every),
            "stream": self.stream,
            "stability_seeds": self.stability_seeds,
            "episodes": summary["episodes"],
            "operators": summary["operators"],
            "data_files": summary["files"].as_array().map_or(0, Vec::len),
            "write_dataset_seconds": write_seconds,
            "seconds": seconds,
            "seconds_by_phase": summary["seconds"],
            "whole_over_core": seconds / core,
            "rows_per_s": self.rows as f64 / seconds,
            "peak_rss_mib": summary["peak_rss_mib"],
            "peak_rss_of": "the analyze command's own process",
            "ranking_stability": summary["ranking_stability"],
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streamed_runs_ask_for_the_stream_and_report_no_mqe_step() {
        let run = WholeRun {
            rows: 10,
            mqe_every: 3,
            stability_seeds: 2,
            stream: true,
        };
        let line = run.command_line(Path::new("d"), Path::new("o"));
        assert_eq!(line.last(), Some(&OsString::from("--stream")));
        let summary = serde_json::json!({"seconds": {"analyze": 2.0}, "files": ["a", "b"]});
        let json = run.report(serde_json::Value::Null, 0.5, 4.0, &summary);
        assert_eq!(json["mqe_every"], serde_json::Value::Null);
        assert_eq!(json["whole_over_core"], 2.0);
        assert_eq!(json["data_files"], 2);
        assert_eq!(json["rows_per_s"], 2.5);
    }
}
