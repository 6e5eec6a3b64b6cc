//! The `coherence` command: thin wiring from flags to the library crates.

mod analyze_cmd;
mod arena_cmd;
mod bench_cmd;
mod bench_report;
mod bench_serve;
mod compare_cmd;
mod flags;
mod io;
mod serve_cmd;
mod study_cmd;
mod sysinfo;
mod teach_cmd;

use std::process::ExitCode;

use anyhow::Result;
use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};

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
    /// Studies of other learners against a base study, paired per subject: a Markdown table.
    Compare(compare_cmd::CompareArgs),
    /// One teaching session with a synthetic teacher: examples.csv, mqe.csv, laps.csv, path.png.
    Teach(teach_cmd::TeachArgs),
    /// Score the coherence of a demonstration data set (CSV, Parquet, or a session folder).
    Analyze(analyze_cmd::AnalyzeArgs),
    /// Write a recorded session as a LeRobot-style Parquet data set.
    Export(analyze_cmd::ExportArgs),
    /// The browser teaching UI: a person teaches the robot and sees its coherence live.
    Serve(serve_cmd::ServeArgs),
    /// Re-run a recorded session's examples (session.mcap) through the learner: lap table.
    Replay(serve_cmd::ReplayArgs),
    /// Rebuild a recording cut off by a crash into a complete session folder.
    Recover(serve_cmd::RecoverArgs),
    /// Benchmarks that print JSON.
    #[command(subcommand)]
    Bench(bench_cmd::BenchCommand),
}

/// Errors end the program with their causes on one line, with status 2 for a flag value the
/// libraries refuse (as for clap's own usage errors) and 1 for everything else: a plain input
/// error is not a crash, so it never prints a stack trace, whatever `RUST_BACKTRACE` says.
fn main() -> ExitCode {
    let result = run(parse_flags());
    io::wait_if_interrupted();
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // A failed output folder's staging name means nothing to the user: say the name
            // they asked for.
            eprintln!("error: {}", coherence_files::real_names(&one_line(&e)));
            if flags::is_usage(&e) {
                ExitCode::from(2)
            } else {
                ExitCode::FAILURE
            }
        }
    }
}

/// The error and its causes joined by ": ", skipping a cause whose text the message already
/// holds (library errors often quote their source as well as exposing it).
fn one_line(e: &anyhow::Error) -> String {
    let mut line = e.to_string();
    for cause in e.chain().skip(1) {
        let text = cause.to_string();
        if !line.contains(&text) {
            line.push_str(": ");
            line.push_str(&text);
        }
    }
    line
}

/// Parses the flags, letting every value start with '-' so that `--expertise -1` is refused by
/// its range check ("expected a number in [0, 1]") instead of as an unknown flag.
fn parse_flags() -> Cli {
    fn allow_negative(cmd: clap::Command) -> clap::Command {
        cmd.allow_negative_numbers(true)
            .mut_subcommands(allow_negative)
    }
    let matches = allow_negative(Cli::command()).get_matches();
    Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit())
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Some(Command::Arena(c)) => arena_cmd::run(c),
        Some(Command::Bench(c)) => bench_cmd::run(c),
        Some(Command::Teach(a)) => teach_cmd::run(a),
        Some(Command::Study(a)) => study_cmd::run(a),
        Some(Command::Analyze(a)) => analyze_cmd::run(a),
        Some(Command::Export(a)) => analyze_cmd::export(a),
        Some(Command::Serve(a)) => serve_cmd::run(a),
        Some(Command::Replay(a)) => serve_cmd::replay_cmd(a),
        Some(Command::Recover(a)) => serve_cmd::recover_cmd(a),
        Some(Command::Merge(a)) => study_cmd::merge(a),
        Some(Command::Evolve(a)) => study_cmd::evolve(a),
        Some(Command::Compare(a)) => compare_cmd::run(a),
        None => study_cmd::run(study_cmd::StudyArgs::defaults()?),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_line_keeps_each_cause_once() {
        let inner = std::io::Error::new(std::io::ErrorKind::NotFound, "no such file");
        let e = anyhow::Error::new(inner).context("data.csv: cannot open");
        assert_eq!(one_line(&e), "data.csv: cannot open: no such file");
        let quoted = anyhow::anyhow!("no such file").context("data.csv: no such file");
        assert_eq!(one_line(&quoted), "data.csv: no such file");
    }
}
