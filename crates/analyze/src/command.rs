//! The whole `coherence analyze` run as one call: the inputs read (or streamed), analysed,
//! and every output file written into a folder that appears only once it is complete.
//! The command line only turns flags into a [`Run`] and progress into bars.

use std::path::{Path, PathBuf};
use std::time::Instant;

use coherence_files::OutputDir;

use crate::output::{self, Summary, Timings};
use crate::score::{analyze, analyze_stream, AnalyzeConfig, StreamProgress, STREAM_PASSES};
use crate::{input, AnalyzeError, Request};

/// What to analyse, how, and where to write it.
pub struct Run<'a> {
    /// The inputs, read in this order as one data set.
    pub inputs: &'a [PathBuf],
    /// Which columns mean what.
    pub request: Request,
    /// The maps and the score.
    pub config: AnalyzeConfig,
    /// Stream the rows (four reads, nothing held) instead of holding the table.
    pub stream: bool,
    /// The output folder; an earlier output there is replaced only when this one is whole.
    pub out: &'a Path,
    /// The process's peak resident memory so far, MiB, for `summary.json`. The caller knows
    /// how its platform tells; the library reads no process facts.
    pub peak_rss_mib: fn() -> Option<f64>,
}

/// How far a run has got.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Progress {
    /// Held in memory: rows through the maps, of all the table's rows.
    Held {
        /// Rows done.
        done: usize,
        /// Rows in the table.
        of: usize,
    },
    /// Streamed: the pass and the rows read in it.
    Streamed(StreamProgress),
}

impl Progress {
    /// What the run is doing, for a progress bar: `analyze`, or `pass 2/4 training`.
    pub fn stage(&self) -> String {
        match self {
            Progress::Held { .. } => "analyze".into(),
            Progress::Streamed(p) => {
                let names = ["counting", "training", "scoring", "scoring"];
                let step = names.get(p.pass.wrapping_sub(1)).copied().unwrap_or("");
                format!("pass {}/{STREAM_PASSES} {step}", p.pass)
            }
        }
    }

    /// Rows done in this stage, and of how many (unknown while the first pass counts).
    pub fn position(&self) -> (usize, Option<usize>) {
        match *self {
            Progress::Held { done, of } => (done, Some(of)),
            Progress::Streamed(p) => (p.rows, p.of),
        }
    }
}

/// Above this many rows, a held run with the exact MQE after every row gets a note.
const LONG_EXACT_RUN: usize = 200_000;

/// A note for a person before a run of many minutes (not after): `rows` held with the exact
/// MQE after every row cost more per row the more rows came before, since each exact step
/// re-measures the moved nodes' members.
pub fn long_run_note(rows: usize, config: &AnalyzeConfig) -> Option<String> {
    (config.mqe_every == 1 && rows > LONG_EXACT_RUN).then(|| {
        format!(
            "{rows} rows with the exact MQE after every row will take a while: the time grows \
             faster than the row count (on 2 cores, 100k rows take about 8 s, 200k about 23 \
             s); --mqe-every 1000 keeps it exact at checkpoints, and --stream gives the \
             scores alone in seconds"
        )
    })
}

/// Runs `run` to its end: reads, analyses, writes `mqe.csv`, `episodes.csv`, … and
/// `summary.json`, and returns the summary.
pub fn execute(run: &Run, progress: &mut dyn FnMut(Progress)) -> Result<Summary, AnalyzeError> {
    let t = Instant::now();
    // The inputs are read before the output folder is claimed, so that a missing input is
    // the first error after a bad flag.
    let held = if run.stream {
        input::check_inputs(run.inputs)?;
        None
    } else {
        Some(input::open(run.inputs, &run.request)?)
    };
    let out = OutputDir::create(run.out)?;
    let mut seconds = Timings {
        read: t.elapsed().as_secs_f64(),
        ..Default::default()
    };
    let t_analyze = Instant::now();
    let (analysis, table) = match held {
        Some(table) => {
            let of = table.len();
            let analysis = analyze(&table, &run.config, &mut |done| {
                progress(Progress::Held { done, of })
            })?;
            (analysis, table)
        }
        None => analyze_stream(
            &mut |sink| input::stream(run.inputs, &run.request, sink),
            &run.config,
            &mut |p| progress(Progress::Streamed(p)),
        )?,
    };
    seconds.analyze = t_analyze.elapsed().as_secs_f64();
    let input = run
        .inputs
        .iter()
        .map(|p| p.display().to_string())
        .collect::<Vec<_>>()
        .join(", ");
    let t_write = Instant::now();
    output::write_dir(out.path(), &analysis, &table)?;
    seconds.write = t_write.elapsed().as_secs_f64();
    seconds.total = t.elapsed().as_secs_f64();
    let mut summary = output::summary(&analysis, &table, &input, seconds);
    summary.peak_rss_mib = (run.peak_rss_mib)();
    output::write_summary(out.path(), &summary)?;
    out.commit("analyze")?;
    Ok(summary)
}
