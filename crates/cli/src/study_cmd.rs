//! `coherence study`, `coherence merge` and `coherence evolve`.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Result;
use clap::Args;
use coherence_eval::{EvalSettings, Reference};
use coherence_learn::{Noise, NoiseCase, NoiseParams};
use coherence_sim::{Arena, SimConfig};
use coherence_study::{output, tables, EvolveConfig, StudyConfig, StudyError};
use coherence_teach::{Behavior, TeacherKind};

use crate::flags::{refused_flag, UsageError};
use crate::io::{bar, OutputDir};

/// Flags of `coherence study`.
#[derive(Args)]
pub struct StudyArgs {
    /// Behaviours: wall-following, wandering or both (default both; wall-following with
    /// --profile learning-curve).
    #[arg(long, value_parser = parse_behaviors)]
    pub behavior: Option<Behaviors>,
    /// The setting: paper (the paper's protocol, with the positive control) or
    /// learning-curve (wall following evaluated every 20 examples, 12 periods: a setting
    /// where learning takes many periods).
    #[arg(long, value_enum, default_value = "paper")]
    pub profile: ProfileArg,
    /// A controller from `coherence evolve --case N` (N = 2: the best eq. 4 a linear controller
    /// reaches from the case-2 learner's view): report.md sets the learner against it.
    #[arg(long, value_name = "FILE")]
    pub bound: Option<PathBuf>,
    /// The noise case the --bound controller was evolved on.
    #[arg(long, default_value_t = 2)]
    pub bound_case: u8,
    /// Teachers who change: every odd-numbered subject gets better lap after lap by the
    /// power law of practice (reaction time and tremor, α = 0.4).
    #[arg(long)]
    pub practice: bool,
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
    #[command(flatten)]
    pub learner: crate::flags::LearnerFlags,
    /// Also write heldout.csv: the learner's next-lap action error beside predicting the
    /// mean action taught so far; and teacher.csv: each wall-following teacher driving the
    /// evaluation laps alone, eq. 4 beside its learner's; both tested in report.md.
    #[arg(long)]
    pub heldout: bool,
    /// Kind of synthetic teacher: band (keeps the wall inside the sensor range) or by-sight
    /// (drives a line seen on the map, as people at the teaching page do).
    #[arg(long, default_value = "band", value_parser = crate::flags::teacher_parser())]
    pub teacher: TeacherKind,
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

/// Study settings on the command line.
#[derive(Clone, Copy, Debug, PartialEq, clap::ValueEnum)]
pub enum ProfileArg {
    /// The paper's protocol.
    Paper,
    /// Periods of 20 examples instead of laps ([`StudyConfig::learning_curve`]).
    LearningCurve,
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

impl TryFrom<&StudyArgs> for StudyConfig {
    type Error = anyhow::Error;

    fn try_from(args: &StudyArgs) -> Result<Self> {
        let reference = match &args.reference {
            None => Reference::builtin()?,
            Some(p) => Reference::from_file(p)?,
        };
        let mut config = match (args.profile, args.quick) {
            (ProfileArg::LearningCurve, true) => return Err(UsageError::new(
                "--quick",
                "with --profile learning-curve",
                "one of them: the learning curve has its own size (use --subjects to shrink it)",
            )
            .into()),
            (ProfileArg::LearningCurve, false) => StudyConfig::learning_curve(reference, args.seed),
            (ProfileArg::Paper, true) => StudyConfig::quick(reference, args.seed),
            (ProfileArg::Paper, false) => StudyConfig::full(reference, args.seed),
        };
        if args.practice {
            config.practice = Some(coherence_teach::PracticeLaw::default());
        }
        if let Some(b) = &args.behavior {
            config.behaviors = b.0.clone();
        }
        if let Some(s) = args.subjects {
            config.subjects = s;
        }
        if let Some(l) = args.laps {
            config.laps = l;
        }
        config.shard = args.shard;
        args.learner.apply(&mut config.learner);
        config.heldout = args.heldout;
        config.teacher_kind = args.teacher;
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
    match &e {
        StudyError::Config {
            field,
            value,
            expected,
        } => refused_flag(flags, field, value, expected).map_or(e.into(), Into::into),
        _ => e.into(),
    }
}

pub fn run(args: StudyArgs) -> Result<()> {
    let config = StudyConfig::try_from(&args)?;
    let bar = bar(
        config.sessions(),
        "study [{bar:30}] {pos}/{len} sessions, {elapsed} elapsed, ~{eta} left",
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
    let mut info = tables::StudyInfo::of(&config, t.elapsed().as_secs_f64());
    if let Some(path) = &args.bound {
        let evolved = Reference::from_file(path)?;
        info.bound = Some(tables::Bound::of(args.bound_case, &evolved, &config));
    }
    output::write_dir(
        out.path(),
        &info,
        &results,
        &config.arena,
        robustness.as_deref(),
    )?;
    out.commit("study")?;
    println!("wrote {} in {:.1} s", args.out.display(), info.seconds);
    Ok(())
}

/// Runs the robustness grid around `config` with a progress bar; its markdown table.
fn sweep(config: &StudyConfig) -> Result<String> {
    let grid = coherence_study::sweep::default_grid(config);
    let bar = bar(
        coherence_study::sweep::sessions(&grid),
        "sweep [{bar:30}] {pos}/{len} sessions, {elapsed} elapsed, ~{eta} left {msg}",
    );
    let rows = coherence_study::sweep::run_grid(&grid, &|| bar.inc(1), &|name| {
        bar.set_message(format!("(done: {name})"))
    })?;
    bar.finish_and_clear();
    Ok(coherence_study::sweep::markdown(&rows))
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
    let parts = args
        .shards
        .iter()
        .map(|dir| output::read_dir(dir))
        .collect::<Result<Vec<_>, _>>()?;
    let (info, results) = tables::merge(parts)?;
    let arena = Arena::by_name_or_path(&info.arena)?;
    let out = OutputDir::create(&args.out)?;
    output::write_dir(out.path(), &info, &results, &arena, None)?;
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
    /// Behaviour (only wall-following has a performance metric, so clap accepts nothing else;
    /// the flag names what is evolved on the command line).
    #[arg(long, default_value = "wall-following", value_parser = [Behavior::WallFollowing.name()])]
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
    /// Noise case (1–4) of the sensors and wheels the candidates drive through: 2 bounds what
    /// any linear reactive controller reaches from the case-2 learner's view (default 1).
    #[arg(long, default_value_t = 1)]
    pub case: u8,
}

impl TryFrom<&EvolveArgs> for EvolveConfig {
    type Error = anyhow::Error;

    fn try_from(args: &EvolveArgs) -> Result<Self> {
        let config = EvolveConfig {
            arena: Arena::by_name_or_path(&args.arena)?,
            sim: SimConfig::default(),
            population: args.population,
            generations: args.generations,
            seed: args.seed,
            eval: EvalSettings {
                seed: args.seed,
                ..EvalSettings::default()
            },
            noise: Noise::new(
                NoiseCase::from_number(args.case).ok_or_else(|| {
                    UsageError::new("--case", args.case, "expected a case from 1 to 4")
                })?,
                NoiseParams::default(),
            )?,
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
    let bar = bar(
        args.generations as usize,
        "evolve [{bar:30}] generation {pos}/{len} {msg}",
    );
    let reference = coherence_study::evolve(&config, &|g, best| {
        bar.set_position(u64::from(g));
        bar.set_message(format!("best cost {best:.3}"));
    });
    bar.finish_and_clear();
    coherence_files::write_atomic(&args.out, |w| serde_json::to_writer_pretty(w, &reference))?;
    println!(
        "wrote {}: d_ref = {:.2} mm, t_ref = {:.2} s, {}/{} laps finished",
        args.out.display(),
        reference.d_ref_mm,
        reference.t_ref_s,
        reference.laps_finished,
        reference.laps_started
    );
    if args.case != 1 {
        // The bound in the study's units: eq. 4 under the project's reference weights.
        let w = Reference::builtin()?.weights;
        println!(
            "eq. 4 under the built-in reference's weights, driving through case {}: {:.2}",
            args.case,
            w.score(reference.d_ref_mm, reference.t_ref_s)
        );
    }
    Ok(())
}
