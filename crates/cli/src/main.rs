//! The `coherence` command: thin wiring from flags to the library crates.

mod analyze_cmd;
mod arena_cmd;
mod bench_cmd;
mod io;
mod study_cmd;
mod teach_cmd;

use anyhow::Result;
use clap::{Parser, Subcommand};

/// Teach a simulated Khepera robot by teleoperation and measure how coherent the teaching is.
#[derive(Parser)]
#[command(name = "coherence", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Arenas: draw a built-in arena or an arena file.
    #[command(subcommand)]
    Arena(arena_cmd::ArenaCommand),
    /// The paper's study with synthetic subjects (the default job): tables, figures, report.
    Study(study_cmd::StudyArgs),
    /// Join the folders of a sharded study into one.
    Merge(study_cmd::MergeArgs),
    /// Evolve the reference wall-following controller that sets the weights of eq. 4.
    Evolve(study_cmd::EvolveArgs),
    /// One teaching session with a synthetic teacher: examples.csv, mqe.csv, laps.csv, path.png.
    Teach(teach_cmd::TeachArgs),
    /// Score the coherence of a demonstration data set (CSV, Parquet, or a session folder).
    Analyze(analyze_cmd::AnalyzeArgs),
    /// Write a recorded session as a LeRobot-style Parquet data set.
    Export(analyze_cmd::ExportArgs),
    /// Benchmarks that print JSON.
    #[command(subcommand)]
    Bench(bench_cmd::BenchCommand),
}

fn main() -> Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Some(Command::Arena(c)) => arena_cmd::run(c),
        Some(Command::Bench(c)) => bench_cmd::run(c),
        Some(Command::Teach(a)) => teach_cmd::run(a),
        Some(Command::Study(a)) => study_cmd::run(a),
        Some(Command::Analyze(a)) => analyze_cmd::run(a),
        Some(Command::Export(a)) => analyze_cmd::export(a),
        Some(Command::Merge(a)) => study_cmd::merge(a),
        Some(Command::Evolve(a)) => study_cmd::evolve(a),
        None => study_cmd::run(study_cmd::StudyArgs {
            behavior: "both".into(),
            out: "study-out".into(),
            seed: 1,
            ..Default::default()
        }),
    }
}

/// Parses a map size `WIDTHxHEIGHT` such as `10x10`.
fn parse_map_size(text: &str) -> Result<(usize, usize)> {
    let parse = |t: &str| t.trim().parse::<usize>().ok().filter(|v| *v > 0);
    match text.split_once(['x', 'X']) {
        Some((w, h)) => match (parse(w), parse(h)) {
            (Some(w), Some(h)) => Ok((w, h)),
            _ => anyhow::bail!(
                "map size '{text}': expected WIDTHxHEIGHT with positive numbers, e.g. 10x10"
            ),
        },
        None => anyhow::bail!("map size '{text}': expected WIDTHxHEIGHT, e.g. 10x10"),
    }
}
