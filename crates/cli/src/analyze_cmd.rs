//! `coherence analyze` and `coherence export`.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;
use coherence_analyze::command::{self, Progress};
use coherence_analyze::{export, output, AnalyzeConfig, AnalyzeError, Normalize, Request};
use indicatif::ProgressBar;

use crate::flags::{named, parse_map_size, UsageError};
use crate::io::{bar_style, OutputDir};

/// Flags of `coherence analyze`.
#[derive(Args)]
pub struct AnalyzeArgs {
    /// What to score: a LeRobot data set folder (v3.0 or v2.1), a session folder written by
    /// `coherence teach`, a `session.mcap` recorded by `coherence serve`, or CSV / Parquet
    /// files and folders of them, read in the order given as one data set.
    #[arg(required = true)]
    pub inputs: Vec<PathBuf>,
    /// Sensor columns, comma-separated (a Parquet list column stands for all its elements).
    #[arg(long, value_delimiter = ',')]
    pub sensor_cols: Vec<String>,
    /// Action columns, comma-separated.
    #[arg(long, value_delimiter = ',')]
    pub action_cols: Vec<String>,
    /// Column identifying the episode of each row.
    #[arg(long)]
    pub episode_col: Option<String>,
    /// Column identifying the operator of each row (`task` in a LeRobot data set: the
    /// operator is named in each episode's task).
    #[arg(long)]
    pub operator_col: Option<String>,
    /// Column giving the order of the rows (default: file order).
    #[arg(long)]
    pub order_col: Option<String>,
    /// Per-column scaling: minmax (to [0, 1] by each column's range), zscore (to mean 0.5
    /// and standard deviation 0.25) or none (as is).
    #[arg(long, default_value = "minmax",
          value_parser = named(&Normalize::ALL.map(Normalize::name), Normalize::from_name))]
    pub normalize: Normalize,
    /// Sensor map size WIDTHxHEIGHT.
    #[arg(long, default_value = "10x10")]
    pub map: String,
    /// Exact MQE every N rows (1 = after every row; larger is faster on big data). Each
    /// episode's first and last rows always get one, so eq. 3 covers the whole episode.
    #[arg(long, default_value_t = 1)]
    pub mqe_every: usize,
    /// Session folders: score the teleoperation lap too (default: as the session's learner
    /// did, `feed_teleop` in session.json).
    #[arg(long)]
    pub include_teleop: bool,
    /// Sensor-map seeds whose episode rankings are compared for summary.json's
    /// `ranking_stability` (below 2: not measured).
    #[arg(long, default_value_t = 5)]
    pub stability_seeds: usize,
    /// Stream the data set instead of holding it: four reads of the files, memory bounded
    /// whatever their size, the same scores and rankings, but no MQE series (mqe.csv holds
    /// the final MQE only) and no eq. 3 predictions. For data sets larger than memory, or
    /// when only the scores are wanted; `--order-col` cannot be streamed.
    #[arg(long, conflicts_with = "order_col")]
    pub stream: bool,
    /// Output folder.
    #[arg(long, default_value = "analyze-out")]
    pub out: PathBuf,
    /// Print summary.json to stdout.
    #[arg(long)]
    pub json: bool,
}

impl From<&AnalyzeArgs> for Request {
    fn from(args: &AnalyzeArgs) -> Self {
        Request {
            sensors: args.sensor_cols.clone(),
            actions: args.action_cols.clone(),
            episode: args.episode_col.clone(),
            operator: args.operator_col.clone(),
            order: args.order_col.clone(),
            include_teleop: args.include_teleop.then_some(true),
        }
    }
}

impl TryFrom<&AnalyzeArgs> for AnalyzeConfig {
    type Error = anyhow::Error;

    fn try_from(args: &AnalyzeArgs) -> Result<Self> {
        let (width, height) = parse_map_size("--map", &args.map)?;
        let mut config = AnalyzeConfig::default();
        config.sensor_map.width = width;
        config.sensor_map.height = height;
        config.normalize = args.normalize;
        config.mqe_every = args.mqe_every;
        config.stability_seeds = args.stability_seeds;
        config.validate().map_err(|e| {
            let AnalyzeError::Config { field, message } = &e else {
                return anyhow::Error::new(e);
            };
            let (flag, value) = match *field {
                "sensor_map" => ("--map", args.map.clone()),
                "mqe_every" => ("--mqe-every", args.mqe_every.to_string()),
                "stability_seeds" => ("--stability-seeds", args.stability_seeds.to_string()),
                _ => return anyhow::Error::new(e),
            };
            UsageError::new(flag, value, message).into()
        })?;
        Ok(config)
    }
}

/// Checks the flags of an `analyze` command line (`command[0]` is `analyze`) as the command
/// will, without running it.
pub fn check_command_line(command: &[std::ffi::OsString]) -> Result<()> {
    use clap::{Args as _, FromArgMatches as _};
    let cli = AnalyzeArgs::augment_args(clap::Command::new("analyze"));
    let args = AnalyzeArgs::from_arg_matches(&cli.try_get_matches_from(command)?)?;
    AnalyzeConfig::try_from(&args).map(|_| ())
}

pub fn run(args: AnalyzeArgs) -> Result<()> {
    let summary = execute(&args, true)?;
    for note in &summary.input_notes {
        eprintln!("note: {note}");
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        println!("wrote {}: {}", args.out.display(), summary.headline());
    }
    Ok(())
}

/// The whole command (see [`command::execute`]); with `progress`, shows a progress bar and
/// notes on stderr.
pub fn execute(args: &AnalyzeArgs, progress: bool) -> Result<output::Summary> {
    let run = command::Run {
        inputs: &args.inputs,
        request: Request::from(args),
        config: AnalyzeConfig::try_from(args)?,
        stream: args.stream,
        out: &args.out,
        peak_rss_mib: || crate::sysinfo::peak_rss_mib("self"),
    };
    let bar = if progress {
        ProgressBar::new_spinner()
    } else {
        ProgressBar::hidden()
    };
    let mut shown = String::new();
    let summary = command::execute(&run, &mut |p| {
        let (done, of) = p.position();
        let stage = p.stage();
        if stage != shown {
            shown = stage;
            if let (Progress::Held { of, .. }, true) = (p, progress) {
                if let Some(note) = command::long_run_note(of, &run.config) {
                    bar.suspend(|| eprintln!("note: {note}"));
                }
            }
            let template = match of {
                Some(n) => {
                    bar.set_length(n as u64);
                    format!("{shown} [{{bar:30}}] {{pos}}/{{len}} rows, {{per_sec}}, ~{{eta}} left")
                }
                None => format!("{shown}: {{pos}} rows, {{per_sec}}"),
            };
            bar.set_style(bar_style(&template));
            bar.reset();
        }
        bar.set_position(done as u64);
    })?;
    bar.finish_and_clear();
    Ok(summary)
}

/// Flags of `coherence export`.
#[derive(Args)]
pub struct ExportArgs {
    /// A session folder written by `coherence teach`.
    pub session: PathBuf,
    /// Output format.
    #[arg(long, default_value = "lerobot", value_parser = ["lerobot"])]
    pub format: String,
    /// Export the teleoperation lap too (default: as the session's learner did,
    /// `feed_teleop` in session.json).
    #[arg(long)]
    pub include_teleop: bool,
    /// Output folder (an earlier output there is replaced).
    #[arg(long, default_value = "export-out")]
    pub out: PathBuf,
}

impl From<&ExportArgs> for Request {
    fn from(args: &ExportArgs) -> Self {
        Request {
            include_teleop: args.include_teleop.then_some(true),
            ..Request::default()
        }
    }
}

pub fn export(args: ExportArgs) -> Result<()> {
    let request = Request::from(&args);
    let frames = export::session_frames(&args.session, &request)
        .with_context(|| format!("exporting {}", args.session.display()))?;
    let out = OutputDir::create(&args.out)?;
    export::lerobot::write(&frames, out.path(), export::lerobot::FRAMES_PER_FILE)?;
    out.commit("export")?;
    println!(
        "wrote {}: {}",
        args.out.display(),
        export::lerobot::describe(&frames)
    );
    Ok(())
}
