//! `coherence study`, `coherence merge` and `coherence evolve`.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context, Result};
use clap::Args;
use coherence_sim::{Arena, SimParams};
use coherence_study::{
    analysis, figures, performance::EvalSettings, report, tables, EvolveConfig, Reference,
    StudyConfig, StudyError, StudyResults,
};
use coherence_teach::Behavior;
use indicatif::{ProgressBar, ProgressStyle};

use crate::flags::UsageError;
use crate::io::{write_atomic, OutputDir};

/// Flags of `coherence study`.
#[derive(Args)]
pub struct StudyArgs {
    /// Behaviours: wall-following, wandering or both.
    #[arg(long, default_value = "both", value_parser = parse_behaviors)]
    pub behavior: Behaviors,
    /// Synthetic subjects (default 30; 3 with --quick).
    #[arg(long)]
    pub subjects: Option<usize>,
    /// Seed of the whole study.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Interactive laps per session (default 10; 4 with --quick).
    #[arg(long)]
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
    #[arg(long, value_enum, default_value = "recent-mean")]
    pub association: AssociationArg,
    /// Also run wall following over a grid of settings (teachers, tolerance, association, map
    /// sizes, schedules) and add a robustness table to report.md.
    #[arg(long)]
    pub sweep: bool,
}

impl StudyArgs {
    /// What `coherence` with no command runs: the study with every flag at its default (as
    /// clap fills them in, so the two never drift apart).
    pub fn defaults() -> Result<Self> {
        use clap::{Args as _, FromArgMatches as _};
        let cmd = Self::augment_args(clap::Command::new("study"));
        Ok(Self::from_arg_matches(
            &cmd.try_get_matches_from(["study"])?,
        )?)
    }
}

/// The behaviours a study runs.
#[derive(Debug, Clone, PartialEq)]
pub struct Behaviors(pub Vec<Behavior>);

fn parse_behaviors(text: &str) -> std::result::Result<Behaviors, String> {
    if text == "both" {
        return Ok(Behaviors(Behavior::ALL.to_vec()));
    }
    Behavior::from_name(text)
        .map(|b| Behaviors(vec![b]))
        .ok_or_else(|| format!("'{text}': expected {} or both", Behavior::expected()))
}

/// Association names on the command line.
#[derive(Clone, Copy, Debug, PartialEq, clap::ValueEnum)]
pub enum AssociationArg {
    /// The mean action of the node's last 25 examples.
    RecentMean,
    /// Votes that halve every 200 examples.
    RecentVote,
    /// The plurality of all votes.
    Vote,
}

impl From<AssociationArg> for coherence_learn::Association {
    fn from(a: AssociationArg) -> Self {
        match a {
            AssociationArg::RecentMean => coherence_learn::Association::default(),
            AssociationArg::RecentVote => {
                coherence_learn::Association::RecentVote { half_life: 200.0 }
            }
            AssociationArg::Vote => coherence_learn::Association::Vote,
        }
    }
}

/// Parses `K/N`; whether K < N is the study's to check.
fn parse_shard(text: &str) -> std::result::Result<(usize, usize), String> {
    let bad = || format!("'{text}' is not a shard: expected K/N, e.g. 0/4");
    let (k, n) = text.split_once('/').ok_or_else(bad)?;
    Ok((
        k.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    ))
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

impl TryFrom<&StudyArgs> for StudyConfig {
    type Error = anyhow::Error;

    fn try_from(args: &StudyArgs) -> Result<Self> {
        let reference = load_reference(args.reference.as_deref())?;
        let mut config = if args.quick {
            StudyConfig::quick(reference, args.seed)
        } else {
            StudyConfig::full(reference, args.seed)
        };
        config.behaviors = args.behavior.0.clone();
        if let Some(s) = args.subjects {
            config.subjects = s;
        }
        if let Some(l) = args.laps {
            config.laps = l;
        }
        config.shard = args.shard;
        config.learner.association = args.association.into();
        config.validate().map_err(|e| {
            refused(
                e,
                &[
                    ("subjects", "--subjects"),
                    ("laps", "--laps"),
                    ("shard", "--shard"),
                    ("behaviors", "--behavior"),
                ],
            )
        })?;
        Ok(config)
    }
}

/// A configuration error as the user sees it: a [`UsageError`] naming the flag when one of
/// `flags` (setting, flag) set the setting refused, else the study's own error.
fn refused(e: StudyError, flags: &[(&str, &'static str)]) -> anyhow::Error {
    if let StudyError::Config {
        field,
        value,
        expected,
    } = &e
    {
        if let Some((_, flag)) = flags.iter().find(|(f, _)| f == field) {
            return UsageError::new(flag, value, format!("expected {expected}")).into();
        }
    }
    e.into()
}

pub fn run(args: StudyArgs) -> Result<()> {
    let config = StudyConfig::try_from(&args)?;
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
    #[arg(long, default_value_t = 40)]
    pub generations: u32,
    /// Population size.
    #[arg(long, default_value_t = 48)]
    pub population: usize,
    /// Arena.
    #[arg(long, default_value = "paper")]
    pub arena: String,
    /// Output reference file (JSON).
    #[arg(long, default_value = "reference.json")]
    pub out: PathBuf,
}

impl TryFrom<&EvolveArgs> for EvolveConfig {
    type Error = anyhow::Error;

    fn try_from(args: &EvolveArgs) -> Result<Self> {
        if args.behavior != Behavior::WallFollowing.name() {
            bail!("only wall-following has a reference controller");
        }
        let config = EvolveConfig {
            arena: Arena::by_name_or_path(&args.arena)?,
            sim: SimParams::default(),
            population: args.population,
            generations: args.generations,
            seed: args.seed,
            eval: EvalSettings {
                seed: args.seed,
                ..EvalSettings::default()
            },
        };
        config.validate().map_err(|e| {
            refused(
                e,
                &[
                    ("population", "--population"),
                    ("generations", "--generations"),
                ],
            )
        })?;
        Ok(config)
    }
}

pub fn evolve(args: EvolveArgs) -> Result<()> {
    let config = EvolveConfig::try_from(&args)?;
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
