//! `coherence bench …`: speed measurements printed as JSON.

use anyhow::Result;
use clap::Subcommand;
use coherence_sim::{Arena, SimParams};
use coherence_som::SomParams;

#[derive(Subcommand)]
pub enum BenchCommand {
    /// Robot-steps per second (8 noisy sensors + one tick) on one core and on all cores.
    Sim {
        /// Robot-steps to time on one core.
        #[arg(long, default_value_t = 2_000_000)]
        steps: u64,
        /// Arena (built-in name or file).
        #[arg(long, default_value = "paper")]
        arena: String,
    },
    /// Exact incremental MQE vs naive recomputation, µs per example at growing N (8-D data).
    Mqe {
        /// Checkpoints N, comma-separated.
        #[arg(long, value_delimiter = ',', default_value = "1000,10000,100000")]
        n: Vec<usize>,
        /// Map size as WIDTHxHEIGHT.
        #[arg(long, default_value = "10x10")]
        map: String,
        /// Seed of the data stream.
        #[arg(long, default_value_t = 1)]
        seed: u64,
    },
    /// `coherence analyze` on a synthetic data set (8 sensor + 2 action columns, episodes of
    /// 500 rows): seconds and peak memory.
    Analyze {
        /// Rows.
        #[arg(long, default_value_t = 100_000)]
        rows: usize,
        /// Exact MQE every N rows.
        #[arg(long, default_value_t = 1)]
        mqe_every: usize,
    },
}

pub fn run(c: BenchCommand) -> Result<()> {
    match c {
        BenchCommand::Sim { steps, arena } => {
            let arena = Arena::by_name_or_path(&arena)?;
            let report = coherence_sim::bench::run(&arena, &SimParams::default(), steps, 64);
            let json =
                serde_json::json!({ "bench": "sim", "machine": machine(), "result": report });
            println!("{}", serde_json::to_string_pretty(&json)?);
            Ok(())
        }
        BenchCommand::Analyze { rows, mqe_every } => {
            anyhow::ensure!(
                rows > 0 && mqe_every > 0,
                "--rows and --mqe-every must be positive"
            );
            let table = synthetic_table(rows);
            let config = coherence_analyze::AnalyzeConfig {
                mqe_every,
                ..Default::default()
            };
            let t = std::time::Instant::now();
            let a = coherence_analyze::analyze(&table, &config, &mut |_| {})?;
            let seconds = t.elapsed().as_secs_f64();
            let json = serde_json::json!({
                "bench": "analyze",
                "machine": machine(),
                "rows": rows,
                "mqe_every": mqe_every,
                "episodes": a.episodes.len(),
                "seconds": seconds,
                "rows_per_s": rows as f64 / seconds,
                "peak_rss_mib": peak_rss_mib(),
                "mqe_points": a.mqe.len(),
            });
            println!("{}", serde_json::to_string_pretty(&json)?);
            Ok(())
        }
        BenchCommand::Mqe { mut n, map, seed } => {
            let (width, height) = crate::parse_map_size(&map)?;
            n.sort_unstable();
            n.dedup();
            anyhow::ensure!(
                n.first().is_some_and(|&v| v > 0),
                "--n needs positive checkpoints"
            );
            let config = SomParams::with_grid(width, height).validate()?;
            let rows = coherence_som::bench::run(config, 8, &n, seed)?;
            let json = serde_json::json!({
                "bench": "mqe",
                "machine": machine(),
                "map": map,
                "dim": 8,
                "data": "sensor-like 2-D manifold in 8-D, i.i.d. order",
                "rows": rows,
            });
            println!("{}", serde_json::to_string_pretty(&json)?);
            Ok(())
        }
    }
}

/// What the numbers were measured on.
pub fn machine() -> serde_json::Value {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("model name"))
                .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
        })
        .unwrap_or_else(|| "unknown".to_string());
    serde_json::json!({
        "cpu": cpu,
        "logical_cores": std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1),
        "os": std::env::consts::OS,
        "arch": std::env::consts::ARCH,
    })
}

/// Sensor-like rows with actions that follow them, in episodes of 500 rows.
fn synthetic_table(rows: usize) -> coherence_analyze::Table {
    let sensors = coherence_som::bench::sensor_like_stream(8, rows, 3);
    let actions = sensors
        .chunks_exact(8)
        .flat_map(|s| [0.5 + 0.4 * (s[0] - s[5]), 0.5 + 0.4 * (s[2] - s[3])])
        .collect();
    let episodes = rows.div_ceil(500);
    coherence_analyze::Table {
        sensor_names: (1..=8).map(|i| format!("s{i}")).collect(),
        action_names: vec!["a1".into(), "a2".into()],
        sensors,
        actions,
        episode: (0..rows).map(|r| (r / 500) as u32).collect(),
        episode_names: (0..episodes).map(|e| e.to_string()).collect(),
        operator: None,
        operator_names: Vec::new(),
        source_row: (1..=rows).collect(),
    }
}

/// Peak resident memory of this process so far (Linux), MiB.
fn peak_rss_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let kb: f64 = status
        .lines()
        .find(|l| l.starts_with("VmHWM:"))?
        .split_whitespace()
        .nth(1)?
        .parse()
        .ok()?;
    Some(kb / 1024.0)
}
