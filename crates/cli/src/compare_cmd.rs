//! `coherence compare`: studies of other learners against a base study, subject by subject.

use std::path::PathBuf;

use anyhow::{bail, Result};
use clap::Args;
use coherence_learn::NoiseCase;
use coherence_study::analysis::{versus, Figures, Paired};
use coherence_study::output;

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

/// Prints a Markdown table: one row per study, each other study with its paired change
/// against the base.
pub fn run(args: CompareArgs) -> Result<()> {
    let (base_info, base) = output::read_dir(&args.base)?;
    println!(
        "| study | eq. 4 after lap {} | stick | held-out |\n|---|---|---|---|",
        args.lap
    );
    let mut first = true;
    for dir in &args.others {
        let (info, other) = output::read_dir(dir)?;
        if (info.seed, info.subjects) != (base_info.seed, base_info.subjects) {
            bail!(
                "{}: seed {} with {} subjects, the base {} with {}: subjects would not pair",
                dir.display(),
                info.seed,
                info.subjects,
                base_info.seed,
                base_info.subjects
            );
        }
        let v = versus(&base, &other, args.case, args.lap);
        if first {
            println!("{}", row(&args.base, &v.base, [None; 3]));
            first = false;
        }
        println!("{}", row(dir, &v.other, [v.eq4, v.stick, v.heldout]));
    }
    Ok(())
}

fn row(dir: &std::path::Path, f: &Figures, paired: [Option<Paired>; 3]) -> String {
    let change = |p: Option<Paired>, scale: f64| {
        p.map_or(String::new(), |p| {
            format!(" ({:+.2}, p = {:.3})", p.median * scale, p.p)
        })
    };
    let eq4 = f.eq4.map_or("—".into(), |s| {
        format!("{:.2} [{:.2}, {:.2}]", s.median, s.q1, s.q3)
    });
    let stick = f
        .stick
        .map_or("—".into(), |s| format!("{:.0} %", s * 100.0));
    let heldout = f.heldout.map_or("—".into(), |h| format!("{h:.2}"));
    format!(
        "| {} | {eq4}{} | {stick}{} | {heldout}{} |",
        dir.display(),
        change(paired[0], 1.0),
        change(paired[1], 100.0),
        change(paired[2], 1.0)
    )
}
