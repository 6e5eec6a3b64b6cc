//! `coherence teach`: one teaching session with a synthetic teacher, written to a folder.

use std::path::{Path, PathBuf};

use anyhow::Result;
use clap::Args;
use coherence_learn::NoiseCase;
use coherence_record::SessionDir;
use coherence_sim::Arena;
use coherence_study::scenes;
use coherence_teach::{
    mcap_record::run_recorded_to_file, preset, record, Behavior, Session, SessionConfig,
    SyntheticTeacher, TeachError, TeacherKind, TeacherParams,
};

use crate::flags::refused_flag;
use crate::io::{ensure_dir, OutputDir};

/// Flags of `coherence teach`.
#[derive(Args)]
pub struct TeachArgs {
    /// Behaviour to teach.
    #[arg(long, default_value = "wall-following", value_parser = crate::flags::named(&Behavior::ALL.map(Behavior::name), Behavior::from_name))]
    pub behavior: Behavior,
    /// Noise case of Table I (1 none, 2 sensors, 3 actuators, 4 both).
    #[arg(long, default_value = "1", value_parser = parse_case)]
    pub case: NoiseCase,
    /// Teacher expertise in [0, 1], or novice / intermediate / expert.
    #[arg(long, default_value = "expert", value_parser = parse_expertise)]
    pub expertise: f64,
    /// Kind of synthetic teacher: band (keeps the wall inside the sensor range) or by-sight
    /// (drives a line seen on the map, as people at the teaching page do).
    #[arg(long, default_value = "band", value_parser = crate::flags::teacher_parser())]
    pub teacher: TeacherKind,
    /// Interactive laps after the teleoperation lap.
    #[arg(long, default_value_t = 10)]
    pub laps: u32,
    /// Seed of every random draw.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Arena: built-in name or TOML file.
    #[arg(long, default_value = "paper")]
    pub arena: String,
    /// Also learn from the teleoperation lap.
    #[arg(long)]
    pub feed_teleop: bool,
    #[command(flatten)]
    pub learner: crate::flags::LearnerFlags,
    /// Output folder.
    #[arg(long, default_value = "teach-out")]
    pub out: PathBuf,
}

/// Parses a noise case number of Table I ([`NoiseCase::from_number`]).
pub(crate) fn parse_case(text: &str) -> std::result::Result<NoiseCase, String> {
    text.parse::<u8>()
        .ok()
        .and_then(NoiseCase::from_number)
        .ok_or_else(|| format!("'{text}' is not a noise case: expected 1, 2, 3 or 4"))
}

/// Parses an expertise: a number in [0, 1] or a preset name.
pub fn parse_expertise(text: &str) -> std::result::Result<f64, String> {
    if let Some(e) = preset::by_name(text) {
        return Ok(e);
    }
    match text.parse::<f64>() {
        Ok(v) if (0.0..=1.0).contains(&v) => Ok(v),
        _ => {
            let names: Vec<&str> = preset::NAMED.iter().map(|(n, _)| *n).collect();
            Err(format!(
                "'{text}' is not an expertise: give a number in [0, 1] or {}",
                names.join(", ")
            ))
        }
    }
}

impl TryFrom<&TeachArgs> for SessionConfig {
    type Error = anyhow::Error;

    fn try_from(args: &TeachArgs) -> Result<Self> {
        let mut config = SessionConfig::new(args.behavior, args.case, args.seed);
        config.laps = args.laps;
        config.feed_teleop = args.feed_teleop;
        args.learner.apply(&mut config.learner);
        config.arena = Arena::by_name_or_path(&args.arena)?;
        let flags = [("laps", "--laps"), ("learner.relevance", "--relevance")];
        config.validate().map_err(|e| match &e {
            TeachError::Config {
                field,
                value,
                expected,
            } => refused_flag(&flags, field, value, expected).map_or(e.into(), Into::into),
            _ => anyhow::Error::new(e),
        })?;
        Ok(config)
    }
}

pub fn run(args: TeachArgs) -> Result<()> {
    let config = SessionConfig::try_from(&args)?;
    let (behavior, case) = (config.behavior, config.case);
    let out = OutputDir::create(&args.out)?;
    let mut teacher = SyntheticTeacher::of_kind(
        args.teacher,
        behavior,
        args.expertise,
        TeacherParams::default(),
    );
    let bar = crate::io::bar(
        args.laps as usize + 1,
        "{prefix} [{bar:30}] lap {pos}/{len} {msg}",
    );
    bar.set_prefix(format!(
        "teaching {} case {}",
        behavior.name(),
        case.number()
    ));
    let by = format!("synthetic {} {:.2}", args.teacher.name(), args.expertise);
    let session = run_recorded_to_file(
        &SessionDir::new(out.path()).mcap(),
        &config,
        &mut teacher,
        &by,
        &mut |lap, tick| {
            if tick % 50 == 0 {
                bar.set_position(u64::from(lap));
                bar.set_message(format!("tick {tick}"));
            }
        },
    )?;
    bar.finish_and_clear();
    write_session(&session, out.path())?;
    record::write_session_json(
        out.path(),
        &session.config,
        record::TaughtBy::Synthetic {
            expertise: args.expertise,
        },
    )?;
    out.commit("teach")?;
    let summary = record::summary(&session);
    println!("wrote {}: {summary}", args.out.display());
    print!("{}", record::lap_table(&session.laps));
    Ok(())
}

/// Writes a session's CSV records and its path figure into `dir`.
pub fn write_session(session: &Session, dir: &Path) -> Result<()> {
    ensure_dir(dir)?;
    record::write_csv_files(session, dir)?;
    coherence_plot::save(
        &scenes::session_figure(session),
        &SessionDir::new(dir).path_figure(),
    )?;
    Ok(())
}
