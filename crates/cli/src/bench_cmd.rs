//! `coherence bench …`: speed measurements printed as JSON.

use anyhow::Result;
use clap::Subcommand;
use coherence_sim::{Arena, SimParams};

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
