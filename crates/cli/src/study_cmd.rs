//! `coherence study`, `coherence merge` and `coherence evolve`.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context, Result};
use clap::Args;
use coherence_sim::{Arena, SimParams};
use coherence_study::{
    analysis, figures, performance::EvalSettings, report, tables, EvolveConfig, Reference,
    StudyConfig, StudyResults,
};
use coherence_teach::Behavior;
use indicatif::{ProgressBar, ProgressStyle};

use crate::io::{write_atomic, OutputDir};

/// Flags of `coherence study`.
#[derive(Args, Default)]
pub struct StudyArgs {
    /// Behaviours: wall-following, wandering or both.
    #[arg(long, default_value = "both", value_parser = ["wall-following", "wandering", "both"])]
    pub behavior: String,
    /// Synthetic subjects (default 30; 3 with --quick).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=10_000))]
    pub subjects: Option<u32>,
    /// Seed of the whole study.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Interactive laps per session (default 10; 4 with --quick).
    #[arg(long, value_parser = clap::value_parser!(u32).range(2..=100))]
    pub laps: Option<u32>,
    /// Output folder.
    #[arg(long, default_value = "study-out")]
    pub out: PathBuf,
    /// A small study that finishes in seconds.
    #[arg(long)]
    pub quick: bool,
    /// Run only shard K of N (subjects i with i % N == K), e.g. 0/4; join with `coherence merge`.
    #[arg(long, value_parser = parse_shard)]
    pub shard: Option<(usize, usize)>,
    /// Reference controller file from `coherence evolve` (default: the project's).
    #[arg(long)]
    pub reference: Option<PathBuf>,
    /// The learner's association X̂→Ŷ: recent-mean (the mean action of the node's last 25
    /// examples), recent-vote (votes halve every 200 examples) or vote (the plurality of all).
    #[arg(long, default_value = "recent-mean", value_parser = ["recent-mean", "recent-vote", "vote"])]
    pub association: String,
    /// Also run wall following over a grid of settings (teachers, tolerance, association, map
    /// sizes, schedules) and add a robustness table to report.md.
    #[arg(long)]
    pub sweep: bool,
}

fn parse_shard(text: &str) -> std::result::Result<(usize, usize), String> {
    let bad = || format!("'{text}' is not a shard: expected K/N with 0 ≤ K < N, e.g. 0/4");
    let (k, n) = text.split_once('/').ok_or_else(bad)?;
    let (k, n): (usize, usize) = (
        k.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if n == 0 || k >= n {
        return Err(bad());
    }
    Ok((k, n))
}

fn load_reference(path: Option<&Path>) -> Result<Reference> {
    match path {
        None => Reference::builtin().context("the built-in reference controller is invalid"),
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("{}: cannot read reference file", p.display()))?;
            Reference::from_json(&text)
                .with_context(|| format!("{}: not a reference controller file", p.display()))
        }
    }
}

pub fn run(args: StudyArgs) -> Result<()> {
    let reference = load_reference(args.reference.as_deref())?;
    let mut config = if args.quick {
        StudyConfig::quick(reference, args.seed)
    } else {
        StudyConfig::full(reference, args.seed)
    };
    config.behaviors = match args.behavior.as_str() {
        "wall-following" => vec![Behavior::WallFollowing],
        "wandering" => vec![Behavior::Wandering],
        _ => vec![Behavior::WallFollowing, Behavior::Wandering],
    };
    if let Some(s) = args.subjects {
        config.subjects = s as usize;
    }
    if let Some(l) = args.laps {
        config.laps = l;
    }
    config.shard = args.shard;
    config.learner.association = match args.association.as_str() {
        "recent-vote" => coherence_learn::Association::RecentVote { half_life: 200.0 },
        "vote" => coherence_learn::Association::Vote,
        _ => coherence_learn::Association::default(),
    };
    let jobs = (0..config.subjects)
        .filter(|i| config.shard.is_none_or(|(k, n)| i % n == k))
        .count()
        * config.behaviors.len()
        * 4;
    let bar = ProgressBar::new(jobs as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "study [{bar:30}] {pos}/{len} sessions, {elapsed} elapsed, ~{eta} left",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    let out = OutputDir::create(&args.out)?;
    let t = Instant::now();
    let results = coherence_study::run(&config, &|| bar.inc(1))?;
    bar.finish_and_clear();
    let robustness = if args.sweep && config.shard.is_none() {
        Some(sweep(&config)?)
    } else {
        None
    };
    let info = tables::StudyInfo::of(&config, t.elapsed().as_secs_f64());
    write_outputs(
        out.path(),
        &info,
        &results,
        &config.arena,
        config.shard.is_none(),
        robustness.as_deref(),
    )?;
    out.commit("study")?;
    println!("wrote {} in {:.1} s", args.out.display(), info.seconds);
    Ok(())
}

/// Runs the robustness grid around `config` with a progress bar; its markdown table.
fn sweep(config: &StudyConfig) -> Result<String> {
    let grid = coherence_study::sweep::default_grid(config);
    let bar = ProgressBar::new(coherence_study::sweep::sessions(&grid) as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "sweep [{bar:30}] {pos}/{len} sessions, {elapsed} elapsed, ~{eta} left {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    let rows = coherence_study::sweep::run_grid(&grid, &|| bar.inc(1), &|name| {
        bar.set_message(format!("(done: {name})"))
    })?;
    bar.finish_and_clear();
    Ok(coherence_study::sweep::markdown(&rows))
}

/// Writes the raw tables, and (for a whole study) Table II, figures and the report, with the
/// robustness table if a sweep ran.
fn write_outputs(
    dir: &Path,
    info: &tables::StudyInfo,
    results: &StudyResults,
    arena: &Arena,
    complete: bool,
    robustness: Option<&str>,
) -> Result<()> {
    write_atomic(&dir.join("study.json"), |w| {
        serde_json::to_writer_pretty(w, info)
    })?;
    write_atomic(&dir.join("sessions.csv"), |w| {
        tables::write_sessions(results, w)
    })?;
    write_atomic(&dir.join("mqe.csv"), |w| tables::write_mqe(results, w))?;
    write_atomic(&dir.join("paths.csv"), |w| tables::write_paths(results, w))?;
    if !complete {
        return Ok(());
    }
    let outcomes = analysis::stop_outcomes(results);
    let table = analysis::table2(&outcomes);
    let findings = analysis::findings(results);
    let strategies = coherence_study::stopping::compare(results, info.seed);
    write_atomic(&dir.join("table2.csv"), |w| write_table2_csv(&table, w))?;
    write_atomic(&dir.join("table2.md"), |w| {
        w.write_all(report::table2_markdown(&table).as_bytes())
    })?;
    write_atomic(&dir.join("findings.json"), |w| {
        serde_json::to_writer_pretty(w, &findings)
    })?;
    let figs = figures::all(results, arena);
    for (name, fig) in &figs {
        for ext in ["png", "svg"] {
            coherence_plot::save(fig, &dir.join(format!("{name}.{ext}")))?;
        }
    }
    let names: Vec<String> = figs.iter().map(|(n, _)| n.clone()).collect();
    write_atomic(&dir.join("report.md"), |w| {
        w.write_all(
            report::report(info, &table, &findings, &strategies, robustness, &names).as_bytes(),
        )
    })?;
    Ok(())
}

fn write_table2_csv(table: &[analysis::Table2Row], w: &mut dyn std::io::Write) -> csv::Result<()> {
    let mut out = csv::Writer::from_writer(w);
    out.write_record([
        "case",
        "stop_lap_median",
        "stop_lap_q1",
        "stop_lap_q3",
        "performance_median",
        "performance_q1",
        "performance_q3",
        "performance_lost_pct_median",
        "performance_lost_pct_q1",
        "performance_lost_pct_q3",
        "examples_saved_pct_median",
        "examples_saved_pct_q1",
        "examples_saved_pct_q3",
        "subjects",
        "paper_laps",
        "paper_performance",
        "paper_performance_lost_pct",
        "paper_examples_saved_pct",
    ])?;
    for t in table {
        let p = analysis::PAPER_TABLE2
            .iter()
            .find(|p| p.0 == t.case)
            .copied()
            .unwrap_or((t.case, f64::NAN, f64::NAN, f64::NAN, f64::NAN));
        let mut row = vec![t.case.to_string()];
        for s in [
            &t.stop_lap,
            &t.performance,
            &t.performance_lost_pct,
            &t.examples_saved_pct,
        ] {
            row.extend([s.median, s.q1, s.q3].map(|v| v.to_string()));
        }
        row.push(t.stop_lap.n.to_string());
        row.extend([p.1, p.2, p.3, p.4].map(|v| v.to_string()));
        out.write_record(&row)?;
    }
    out.flush()?;
    Ok(())
}

/// Flags of `coherence merge`.
#[derive(Args)]
pub struct MergeArgs {
    /// Shard folders written by `coherence study --shard K/N`.
    #[arg(required = true)]
    pub shards: Vec<PathBuf>,
    /// Output folder.
    #[arg(long, default_value = "study-out")]
    pub out: PathBuf,
}

pub fn merge(args: MergeArgs) -> Result<()> {
    let mut parts = Vec::new();
    for dir in &args.shards {
        let open = |f: &str| {
            std::fs::File::open(dir.join(f))
                .with_context(|| format!("{}: cannot open", dir.join(f).display()))
        };
        let info: tables::StudyInfo =
            serde_json::from_reader(open("study.json")?).with_context(|| {
                format!(
                    "{}: not a study description",
                    dir.join("study.json").display()
                )
            })?;
        let name = |f: &str| dir.join(f).display().to_string();
        let results = tables::read_results(
            open("sessions.csv")?,
            open("mqe.csv")?,
            open("paths.csv")?,
            &name,
        )?;
        parts.push((info, results));
    }
    let (info, results) = tables::merge(parts)?;
    let arena = Arena::by_name_or_path(&info.arena)?;
    let out = OutputDir::create(&args.out)?;
    write_outputs(out.path(), &info, &results, &arena, true, None)?;
    out.commit("merge")?;
    println!(
        "merged {} shards into {}",
        args.shards.len(),
        args.out.display()
    );
    Ok(())
}

/// Flags of `coherence evolve`.
#[derive(Args)]
pub struct EvolveArgs {
    /// Behaviour (only wall-following has a performance metric).
    #[arg(long, default_value = "wall-following", value_parser = ["wall-following"])]
    pub behavior: String,
    /// Seed of the search.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Generations.
    #[arg(long, default_value_t = 40, value_parser = clap::value_parser!(u32).range(1..=10_000))]
    pub generations: u32,
    /// Population size.
    #[arg(long, default_value_t = 48, value_parser = clap::value_parser!(u32).range(4..=10_000))]
    pub population: u32,
    /// Arena.
    #[arg(long, default_value = "paper")]
    pub arena: String,
    /// Output reference file (JSON).
    #[arg(long, default_value = "reference.json")]
    pub out: PathBuf,
}

pub fn evolve(args: EvolveArgs) -> Result<()> {
    if args.behavior != "wall-following" {
        bail!("only wall-following has a reference controller");
    }
    let config = EvolveConfig {
        arena: Arena::by_name_or_path(&args.arena)?,
        sim: SimParams::default(),
        population: args.population as usize,
        generations: args.generations,
        seed: args.seed,
        eval: EvalSettings {
            seed: args.seed,
            ..EvalSettings::default()
        },
    };
    let bar = ProgressBar::new(u64::from(args.generations));
    bar.set_style(
        ProgressStyle::with_template("evolve [{bar:30}] generation {pos}/{len} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    let reference = coherence_study::evolve(&config, &|g, best| {
        bar.set_position(u64::from(g));
        bar.set_message(format!("best cost {best:.3}"));
    });
    bar.finish_and_clear();
    write_atomic(&args.out, |w| serde_json::to_writer_pretty(w, &reference))?;
    println!(
        "wrote {}: d_ref = {:.2} mm, t_ref = {:.2} s, {}/{} laps finished",
        args.out.display(),
        reference.d_ref_mm,
        reference.t_ref_s,
        reference.laps_finished,
        reference.laps_started
    );
    Ok(())
}
