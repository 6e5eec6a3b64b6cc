//! `coherence bench …`: speed measurements printed as JSON.

use std::ffi::OsString;

use anyhow::{Context, Result};
use clap::Subcommand;
use coherence_sim::{Arena, SimConfig};
use coherence_som::SomParams;
use serde_json::json;

use crate::bench_report;
use crate::flags::{parse_map_size, UsageError};
use crate::io::ScratchDir;
use crate::sysinfo;

#[derive(Subcommand)]
pub enum BenchCommand {
    /// Robot-steps per second (8 noisy sensors + one tick) on one core and on all cores.
    Sim {
        /// Robot-steps to time on one core.
        #[arg(long, default_value_t = 2_000_000, value_parser = clap::value_parser!(u64).range(1..))]
        steps: u64,
        /// Arena (built-in name or file).
        #[arg(long, default_value = "paper")]
        arena: String,
        /// Timed repeats after one warm-up.
        #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u64).range(1..))]
        repeats: u64,
        /// Print a Markdown table (with the command, date and machine) instead of JSON.
        #[arg(long)]
        markdown: bool,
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
        /// Timed repeats at each N after one warm-up.
        #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u64).range(1..))]
        repeats: u64,
        /// Print a Markdown table (with the command, date and machine) instead of JSON.
        #[arg(long)]
        markdown: bool,
    },
    /// Load test of `coherence serve`: WebSocket clients teaching at once; tick latency,
    /// messages per second, failed sessions, server CPU and peak memory.
    Serve {
        /// Clients, each one tab at a time.
        #[arg(long, default_value_t = 100)]
        clients: usize,
        /// How long they teach, s.
        #[arg(long, default_value_t = 30.0)]
        seconds: f64,
        /// Length of each client's sessions, s: then it closes the tab and opens a new one
        /// (default 300, a person's ten laps; the first sessions are shorter, so that tabs
        /// come and go at different times).
        #[arg(long, default_value_t = 300.0)]
        session_seconds: f64,
    },
    /// The whole `coherence analyze` command (reading Parquet, both maps, scores, stability,
    /// every output file) on a synthetic LeRobot v3.0 data set it writes first (8 state + 2
    /// action elements, episodes of 500 frames, 7 operators named in the tasks): seconds and
    /// peak memory of the command alone.
    Analyze {
        /// Frames.
        #[arg(long, default_value_t = 100_000)]
        rows: usize,
        /// Exact MQE every N rows.
        #[arg(long, default_value_t = 1)]
        mqe_every: usize,
        /// Sensor-map seeds for the ranking's stability.
        #[arg(long, default_value_t = 5)]
        stability_seeds: usize,
        /// `analyze --stream`: four reads of the files, nothing held.
        #[arg(long)]
        stream: bool,
    },
    /// The analyzer's incoherence against three baselines (two k-NN, DemInf-style KSG mutual
    /// information) and the sensor ceiling on generated data sets of known incoherence, per
    /// seed: JSON, or the Markdown table with `--markdown`.
    Score {
        /// Data sets, seeded FIRST_SEED, FIRST_SEED + 1, ….
        #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u64).range(1..))]
        seeds: u64,
        /// First seed (the score was tuned on 101–105).
        #[arg(long, default_value_t = 1)]
        first_seed: u64,
        /// Episodes per operator (7 operators, half of them of each task).
        #[arg(long, default_value_t = 6, value_parser = clap::value_parser!(u64).range(2..))]
        episodes: u64,
        /// Print the Markdown table instead of JSON.
        #[arg(long)]
        markdown: bool,
    },
}

pub fn run(c: BenchCommand) -> Result<()> {
    match c {
        BenchCommand::Serve {
            clients,
            seconds,
            session_seconds,
        } => {
            let json = crate::bench_serve::run(coherence_server::loadtest::LoadParams {
                clients,
                seconds,
                session_seconds,
            })?;
            println!("{}", serde_json::to_string_pretty(&json)?);
            Ok(())
        }
        BenchCommand::Sim {
            steps,
            arena,
            repeats,
            markdown,
        } => {
            let arena = Arena::by_name_or_path(&arena)?;
            let report = coherence_sim::bench::run(
                &arena,
                &SimConfig::default(),
                steps,
                64,
                repeats as usize,
            );
            let table = markdown.then(|| bench_report::provenance() + &report.markdown());
            bench_report::print(
                "sim",
                table,
                [("result", serde_json::to_value(report.summary())?)],
            )
        }
        BenchCommand::Analyze {
            rows,
            mqe_every,
            stability_seeds,
            stream,
        } => {
            if rows == 0 {
                return Err(UsageError::new("--rows", rows, "expected at least 1 frame").into());
            }
            let run = coherence_analyze::bench::whole_run::WholeRun {
                rows,
                mqe_every,
                stability_seeds,
                stream,
            };
            let scratch = ScratchDir::new("coherence-bench")?;
            let data = scratch.path().join("dataset");
            let command = run.command_line(&data, &scratch.path().join("out"));
            // Checked as the command will check them, before the data set is written.
            crate::analyze_cmd::check_command_line(&command)?;
            let t = std::time::Instant::now();
            coherence_analyze::export::lerobot::write(
                &coherence_analyze::export::synthetic::frames(rows),
                &data,
                coherence_analyze::export::lerobot::FRAMES_PER_FILE,
            )?;
            let write_seconds = t.elapsed().as_secs_f64();
            let result = time_analyze(&command);
            drop(scratch);
            let (seconds, summary) = result?;
            let json = run.report(sysinfo::machine(), write_seconds, seconds, &summary);
            println!("{}", serde_json::to_string_pretty(&json)?);
            Ok(())
        }
        BenchCommand::Score {
            seeds,
            first_seed,
            episodes,
            markdown,
        } => {
            use coherence_analyze::bench;
            let config = bench::BenchConfig {
                seeds: (first_seed..first_seed.saturating_add(seeds)).collect(),
                size: bench::generate::Size {
                    episodes_per_operator: episodes as usize,
                    ..Default::default()
                },
                analyze: bench::analyzer_config(),
            };
            let bar = crate::io::bar(seeds as usize, "seeds {bar:30} {pos}/{len}");
            let report = bench::run(&config, &mut |done| bar.set_position(done as u64))?;
            bar.finish_and_clear();
            let table = markdown.then(|| report.markdown());
            bench_report::print("score", table, [("result", serde_json::to_value(&report)?)])
        }
        BenchCommand::Mqe {
            mut n,
            map,
            seed,
            repeats,
            markdown,
        } => {
            let (width, height) = parse_map_size("--map", &map)?;
            let config = SomParams::with_grid(width, height)
                .validate()
                .map_err(|e| UsageError::new("--map", &map, e))?;
            n.sort_unstable();
            n.dedup();
            if n.first().is_none_or(|&v| v == 0) {
                let list: Vec<String> = n.iter().map(usize::to_string).collect();
                return Err(UsageError::new(
                    "--n",
                    list.join(","),
                    "expected positive checkpoints",
                )
                .into());
            }
            let rows = coherence_som::bench::run(config, 8, &n, seed, repeats as usize)?;
            let table = markdown
                .then(|| bench_report::provenance() + &coherence_som::bench::markdown(&rows));
            let fields = [
                ("map", json!(map)),
                ("dim", json!(8)),
                (
                    "data",
                    json!("sensor-like 2-D manifold in 8-D, i.i.d. order"),
                ),
                ("rows", coherence_som::bench::json(&rows)),
            ];
            bench_report::print("mqe", table, fields)
        }
    }
}

/// Runs `coherence` with `command` (an `analyze` command line) as its own process, as a
/// user would: wall seconds and the summary it prints (which holds its own peak memory).
fn time_analyze(command: &[OsString]) -> Result<(f64, serde_json::Value)> {
    let exe = std::env::current_exe().context("locating the coherence binary")?;
    let mut cmd = std::process::Command::new(exe);
    cmd.args(command);
    let t = std::time::Instant::now();
    let done = cmd
        .stderr(std::process::Stdio::inherit())
        .output()
        .context("running coherence analyze")?;
    let seconds = t.elapsed().as_secs_f64();
    anyhow::ensure!(
        done.status.success(),
        "coherence analyze failed: {}",
        done.status
    );
    let summary = serde_json::from_slice(&done.stdout)
        .context("reading the summary coherence analyze printed")?;
    Ok((seconds, summary))
}
