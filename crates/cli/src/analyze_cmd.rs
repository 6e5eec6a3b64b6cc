//! `coherence analyze` and `coherence export`.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context, Result};
use clap::Args;
use coherence_analyze::{
    analyze, export, input, output, Analysis, AnalyzeConfig, ColumnSpec, Normalize, Table,
};
use coherence_plot::{Bar, Chart, Figure, Panel, Series};
use indicatif::{ProgressBar, ProgressStyle};

use crate::io::{ensure_dir, write_atomic, OutputDir};

/// Flags of `coherence analyze`.
#[derive(Args)]
pub struct AnalyzeArgs {
    /// A CSV or Parquet file, or a session folder written by `coherence teach`.
    pub input: PathBuf,
    /// Sensor columns, comma-separated (a Parquet list column stands for all its elements).
    #[arg(long, value_delimiter = ',')]
    pub sensor_cols: Vec<String>,
    /// Action columns, comma-separated.
    #[arg(long, value_delimiter = ',')]
    pub action_cols: Vec<String>,
    /// Column identifying the episode of each row.
    #[arg(long)]
    pub episode_col: Option<String>,
    /// Column identifying the operator of each row.
    #[arg(long)]
    pub operator_col: Option<String>,
    /// Column giving the order of the rows (default: file order).
    #[arg(long)]
    pub order_col: Option<String>,
    /// Per-column scaling.
    #[arg(long, value_enum, default_value = "minmax")]
    pub normalize: NormalizeArg,
    /// Sensor map size WIDTHxHEIGHT.
    #[arg(long, default_value = "10x10")]
    pub map: String,
    /// Exact MQE every N rows (1 = after every row; larger is faster on big data). Each
    /// episode's first and last rows always get one, so eq. 3 covers the whole episode.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
    pub mqe_every: u64,
    /// Output folder.
    #[arg(long, default_value = "analyze-out")]
    pub out: PathBuf,
    /// Print summary.json to stdout.
    #[arg(long)]
    pub json: bool,
}

/// Scaling names on the command line.
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum NormalizeArg {
    /// To [0, 1] by each column's range.
    Minmax,
    /// By each column's mean and standard deviation.
    Zscore,
    /// As is.
    None,
}

fn spec_for(args: &AnalyzeArgs) -> Result<(PathBuf, ColumnSpec)> {
    if args.input.is_dir() {
        let file = args.input.join("examples.csv");
        if !file.exists() {
            bail!(
                "{}: a folder must be a session folder with examples.csv",
                args.input.display()
            );
        }
        return Ok((file, input::session_spec()));
    }
    let lerobot = args.sensor_cols.is_empty() && args.action_cols.is_empty();
    let spec = if lerobot {
        // A LeRobot-style file (for example from `coherence export`) needs no flags.
        ColumnSpec {
            sensors: vec!["observation.state".into()],
            actions: vec!["action".into()],
            episode: Some(
                args.episode_col
                    .clone()
                    .unwrap_or_else(|| "episode_index".into()),
            ),
            operator: args.operator_col.clone(),
            order: args.order_col.clone(),
            filter: None,
        }
    } else {
        if args.sensor_cols.is_empty() || args.action_cols.is_empty() {
            bail!(
                "give both --sensor-cols and --action-cols (or neither, for a LeRobot-style file)"
            );
        }
        ColumnSpec {
            sensors: args.sensor_cols.clone(),
            actions: args.action_cols.clone(),
            episode: args.episode_col.clone(),
            operator: args.operator_col.clone(),
            order: args.order_col.clone(),
            filter: None,
        }
    };
    Ok((args.input.clone(), spec))
}

/// Above this many rows, a run with the exact MQE after every row gets a note on its cost.
const LONG_EXACT_RUN: usize = 200_000;

pub fn run(args: AnalyzeArgs) -> Result<()> {
    let t = Instant::now();
    let (file, spec) = spec_for(&args)?;
    let (w, h) = crate::parse_map_size(&args.map)?;
    let out = OutputDir::create(&args.out)?;
    let table = input::read(&file, &spec)?;
    let mut config = AnalyzeConfig::default();
    config.sensor_map.width = w;
    config.sensor_map.height = h;
    config.normalize = match args.normalize {
        NormalizeArg::Minmax => Normalize::Minmax,
        NormalizeArg::Zscore => Normalize::Zscore,
        NormalizeArg::None => Normalize::None,
    };
    config.mqe_every = args.mqe_every as usize;
    if config.mqe_every == 1 && table.len() > LONG_EXACT_RUN {
        // Each exact step re-measures the moved nodes' members, so cost per row grows with
        // the rows already seen; say so before a run of many minutes, not after.
        eprintln!(
            "note: {} rows with the exact MQE after every row will take a while: the time \
             grows faster than the row count (on 2 cores, 100k rows take about 8 s, 200k about \
             23 s); --mqe-every 1000 keeps it exact at checkpoints, about a minute for 1M rows",
            table.len()
        );
    }
    let bar = ProgressBar::new(table.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("analyze [{bar:30}] {pos}/{len} rows, {per_sec}, ~{eta} left")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    let analysis = analyze(&table, &config, &mut |done| bar.set_position(done as u64))?;
    bar.finish_and_clear();
    let summary = output::summary(
        &analysis,
        &table,
        &file.display().to_string(),
        t.elapsed().as_secs_f64(),
    );
    write_all(out.path(), &analysis, &table, &summary)?;
    out.commit("analyze")?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        println!(
            "wrote {}: {} rows, {} episodes, overall incoherence {:.3}; least coherent: {}",
            args.out.display(),
            summary.rows,
            summary.episodes,
            summary.overall_incoherence,
            summary.least_coherent_episodes.join(", ")
        );
    }
    Ok(())
}

fn write_all(dir: &Path, a: &Analysis, table: &Table, summary: &output::Summary) -> Result<()> {
    write_atomic(&dir.join("mqe.csv"), |w| output::write_mqe(a, w))?;
    write_atomic(&dir.join("episodes.csv"), |w| output::write_episodes(a, w))?;
    if !a.operators.is_empty() {
        write_atomic(&dir.join("operators.csv"), |w| {
            output::write_operators(a, w)
        })?;
    }
    write_atomic(&dir.join("regions.csv"), |w| {
        output::write_regions(a, table, w)
    })?;
    write_atomic(&dir.join("sensor_map.json"), |w| {
        w.write_all(a.sensor_map.som().to_json().as_bytes())
    })?;
    write_atomic(&dir.join("action_map.json"), |w| {
        w.write_all(a.action_map.som().to_json().as_bytes())
    })?;
    for (name, fig) in figures(a) {
        for ext in ["png", "svg"] {
            coherence_plot::save(&fig, &dir.join(format!("{name}.{ext}")))?;
        }
    }
    write_atomic(&dir.join("summary.json"), |w| {
        serde_json::to_writer_pretty(w, summary)
    })
}

fn figures(a: &Analysis) -> Vec<(&'static str, Figure)> {
    let boundaries: Vec<f64> = a
        .mqe
        .windows(2)
        .filter(|w| w[0].episode != w[1].episode)
        .map(|w| w[0].p as f64)
        .collect();
    let mqe = |title: &str, pick: fn(&coherence_analyze::score::MqeRow) -> f64, color| {
        Panel::Chart(Chart {
            title: title.into(),
            x_label: "rows learned".into(),
            y_label: "MQE (eq. 2, normalized units)".into(),
            series: vec![Series::line(
                "MQE",
                a.mqe.iter().map(|r| (r.p as f64, pick(r))).collect(),
            )
            .colored(color)],
            boundaries: if boundaries.len() <= 200 {
                boundaries.clone()
            } else {
                Vec::new()
            },
            boundary_label: if boundaries.len() <= 200 {
                "episode boundary".into()
            } else {
                String::new()
            },
            ..Chart::default()
        })
    };
    let mut f1 = Figure::grid(
        "MQE over the stream",
        vec![
            mqe("sensor map", |r| r.mqe_sensor, 0),
            mqe("action map", |r| r.mqe_action, 1),
        ],
        1,
    );
    f1.panel_size = (900, 360);
    let scores = if a.episodes.len() <= 60 {
        Chart {
            title: "incoherence per episode (higher = less coherent)".into(),
            x_label: "episode".into(),
            y_label: "incoherence".into(),
            bars: a
                .episodes
                .iter()
                .map(|s| Bar {
                    group: s.name.clone(),
                    value: s.incoherence,
                    range: None,
                })
                .collect(),
            ..Chart::default()
        }
    } else {
        Chart {
            title: "incoherence per episode (higher = less coherent)".into(),
            x_label: "episode (order of appearance)".into(),
            y_label: "incoherence".into(),
            series: vec![Series::line(
                "episodes",
                a.episodes
                    .iter()
                    .enumerate()
                    .map(|(i, s)| (i as f64, s.incoherence))
                    .collect(),
            )
            .styled(coherence_plot::SeriesStyle::Points)],
            ..Chart::default()
        }
    };
    let mut f2 = Figure::single(Panel::Chart(scores));
    f2.panel_size = (900, 420);
    vec![("mqe", f1), ("episodes", f2)]
}

/// Flags of `coherence export`.
#[derive(Args)]
pub struct ExportArgs {
    /// A session folder written by `coherence teach`.
    pub session: PathBuf,
    /// Output format.
    #[arg(long, default_value = "lerobot", value_parser = ["lerobot"])]
    pub format: String,
    /// Output folder.
    #[arg(long, default_value = "export-out")]
    pub out: PathBuf,
}

pub fn export(args: ExportArgs) -> Result<()> {
    let (bytes, rows) = export::lerobot_parquet(&args.session)
        .with_context(|| format!("exporting {}", args.session.display()))?;
    let out = OutputDir::create(&args.out)?;
    ensure_dir(&out.path().join("meta"))?;
    write_atomic(&out.path().join("data.parquet"), |w| w.write_all(&bytes))?;
    let info = serde_json::json!({
        "format": "LeRobot-style single-file data set",
        "source": args.session.display().to_string(),
        "fps": 10,
        "rows": rows,
        "features": {
            "observation.state": {"dtype": "float32", "shape": [8], "names": ["s1", "s2", "s3", "s4", "s5", "s6", "s7", "s8"]},
            "action": {"dtype": "float32", "shape": [2], "names": ["left", "right"]},
            "timestamp": {"dtype": "float32"}, "frame_index": {"dtype": "int64"}, "episode_index": {"dtype": "int64"},
            "index": {"dtype": "int64"}, "task_index": {"dtype": "int64"}, "teacher": {"dtype": "string"}, "case": {"dtype": "int64"}
        }
    });
    write_atomic(&out.path().join("meta/info.json"), |w| {
        serde_json::to_writer_pretty(w, &info)
    })?;
    out.commit("export")?;
    println!(
        "wrote {} rows to {}",
        rows,
        args.out.join("data.parquet").display()
    );
    Ok(())
}
