//! `coherence compare`: studies of other learners against a base study, subject by subject.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use coherence_learn::NoiseCase;
use coherence_study::analysis::versus;

use crate::teach_cmd::parse_case;

/// Flags of `coherence compare`.
#[derive(Args)]
pub struct CompareArgs {
    /// The base study's folder (`coherence study … --heldout` for the held-out column).
    pub base: PathBuf,
    /// Folders of studies with the same seed and subjects and another learner.
    #[arg(required = true)]
    pub others: Vec<PathBuf>,
    /// Noise case.
    #[arg(long, default_value = "1", value_parser = parse_case)]
    pub case: NoiseCase,
    /// The lap after which eq. 4 and the stick share are taken (held-out: the laps before).
    #[arg(long, default_value_t = 10)]
    pub lap: u32,
}

/// Prints the table ([`versus::table`]).
pub fn run(args: CompareArgs) -> Result<()> {
    println!(
        "{}",
        versus::table(&args.base, &args.others, args.case, args.lap)?
    );
    Ok(())
}
