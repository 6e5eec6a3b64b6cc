//! One study against another, subject by subject: the learner's eq. 4 at a lap, the
//! teacher's share of that lap at the stick, and the held-out next-lap error, each summarised
//! per study and paired per subject with the report's own test ([`Paired`]).
//!
//! For comparing learners (`coherence compare BASE OTHER…`): two studies run with the same
//! seed and subjects differ only in what their flags changed, so subject `s` of one is
//! subject `s` of the other, with the same teacher.

use std::path::{Path, PathBuf};

use coherence_learn::NoiseCase;
use coherence_sim::khepera;
use serde::Serialize;

use super::paired::{diffs, per_subject, Paired};
use crate::error::StudyError;
use crate::output;
use crate::protocol::{LapRow, StudyResults};
use crate::stats::{self, Summary};

/// One study's wall-following figures at a lap.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Figures {
    /// Eq. 4 of the learner after the lap, over subjects.
    pub eq4: Option<Summary>,
    /// Median share of the lap's ticks the teacher held the stick.
    pub stick: Option<f64>,
    /// Median over subjects of the held-out next-lap error, averaged over laps before it.
    pub heldout: Option<f64>,
}

/// `other` against `base`: each one's figures, and the paired differences `other − base`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Versus {
    /// The base study's figures.
    pub base: Figures,
    /// The other study's.
    pub other: Figures,
    /// Eq. 4 after the lap, per subject.
    pub eq4: Option<Paired>,
    /// The teacher's stick share of the lap, per subject.
    pub stick: Option<Paired>,
    /// The held-out error, per subject.
    pub heldout: Option<Paired>,
}

type PerSubject = Vec<(usize, f64)>;

fn performance(r: &LapRow) -> Option<f64> {
    r.performance
}

fn stick(r: &LapRow) -> Option<f64> {
    (r.lap_time_s > 0.0).then(|| f64::from(r.examples) * khepera::TICK_S / r.lap_time_s)
}

/// Per subject: eq. 4, stick share and held-out error (laps `1..lap`) in `case` at `lap`.
fn columns(r: &StudyResults, case: NoiseCase, lap: u32) -> [PerSubject; 3] {
    let heldout = r
        .subjects(coherence_teach::Behavior::WallFollowing)
        .into_iter()
        .filter_map(|s| {
            let v: Vec<f64> = r
                .heldout
                .iter()
                .filter(|h| h.subject == s && h.case == case && h.lap < lap)
                .filter(|h| h.behavior == coherence_teach::Behavior::WallFollowing)
                .map(|h| h.learner_error)
                .collect();
            (!v.is_empty()).then(|| (s, v.iter().sum::<f64>() / v.len() as f64))
        })
        .collect();
    [
        per_subject(r, case, lap..=lap, &performance),
        per_subject(r, case, lap..=lap, &stick),
        heldout,
    ]
}

fn median(col: &PerSubject) -> Option<f64> {
    stats::quantile(&col.iter().map(|(_, v)| *v).collect::<Vec<_>>(), 0.5)
}

fn figures([eq4, stick, heldout]: &[PerSubject; 3]) -> Figures {
    Figures {
        eq4: stats::summary(&eq4.iter().map(|(_, v)| *v).collect::<Vec<_>>()),
        stick: median(stick),
        heldout: median(heldout),
    }
}

/// `other` against `base` in wall following, `case`, after lap `lap`.
pub fn versus(base: &StudyResults, other: &StudyResults, case: NoiseCase, lap: u32) -> Versus {
    let (b, o) = (columns(base, case, lap), columns(other, case, lap));
    let paired = |i: usize| Paired::of(&diffs(&o[i], &b[i]));
    Versus {
        base: figures(&b),
        other: figures(&o),
        eq4: paired(0),
        stick: paired(1),
        heldout: paired(2),
    }
}

/// `coherence compare`'s Markdown table: the study in `base`, then each of `others` with its
/// paired change against it. Studies of another seed or number of subjects are refused:
/// their subjects would not pair.
pub fn table(
    base: &Path,
    others: &[PathBuf],
    case: NoiseCase,
    lap: u32,
) -> Result<String, StudyError> {
    let (base_info, base_results) = output::read_dir(base)?;
    let mut lines = vec![
        format!("| study | eq. 4 after lap {lap} | stick | held-out |"),
        "|---|---|---|---|".to_string(),
    ];
    for dir in others {
        let (info, other) = output::read_dir(dir)?;
        if (info.seed, info.subjects) != (base_info.seed, base_info.subjects) {
            return Err(StudyError::Table {
                file: dir.display().to_string(),
                message: format!(
                    "seed {} with {} subjects, the base {} with {}: subjects would not pair",
                    info.seed, info.subjects, base_info.seed, base_info.subjects
                ),
            });
        }
        let v = versus(&base_results, &other, case, lap);
        if lines.len() == 2 {
            lines.push(row(base, &v.base, [None; 3]));
        }
        lines.push(row(dir, &v.other, [v.eq4, v.stick, v.heldout]));
    }
    Ok(lines.join("\n"))
}

/// One study's row: its figures, each with its paired change where it has one.
fn row(dir: &Path, f: &Figures, paired: [Option<Paired>; 3]) -> String {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::protocol::HeldoutRow;
    use coherence_teach::Behavior;

    fn row(subject: usize, lap: u32, performance: f64, examples: u32) -> LapRow {
        LapRow {
            behavior: Behavior::WallFollowing,
            subject,
            expertise: 0.5,
            practising: false,
            case: NoiseCase::Case1,
            lap,
            interventions: 0,
            examples,
            prediction_sensor: 0.0,
            prediction_action: 0.0,
            lap_time_s: 20.0,
            mean_wall_distance_mm: 20.0,
            collisions: 0,
            finished: true,
            performance: Some(performance),
            performance_sd: None,
            solo_finished: None,
            solo_finish_share: None,
            solo_progress: None,
            solo_capped: None,
            censored: None,
            next_lap_action_error: None,
        }
    }

    fn study(shift: f64) -> StudyResults {
        let mut r = StudyResults::default();
        for s in 0..12 {
            r.laps.push(row(s, 2, 3.0 + s as f64 + shift, 100));
            r.laps.push(row(s, 1, 9.0, 200));
            r.heldout.push(HeldoutRow {
                behavior: Behavior::WallFollowing,
                subject: s,
                case: NoiseCase::Case1,
                lap: 1,
                examples: 10,
                learner_error: 4.0 + shift,
                mean_action_error: 6.0,
            });
        }
        r
    }

    #[test]
    fn every_subject_better_by_one_is_a_paired_change_of_minus_one() {
        let v = versus(&study(0.0), &study(-1.0), NoiseCase::Case1, 2);
        let eq4 = v.eq4.expect("pairs");
        assert_eq!((eq4.n, eq4.median), (12, -1.0));
        assert!(eq4.p < 0.001, "12 of 12 better: {}", eq4.p);
        assert_eq!(v.base.eq4.map(|s| s.median), Some(8.5));
        // 100 examples in 20 s of 0.1 s ticks: half the lap.
        assert_eq!(v.other.stick, Some(0.5));
        assert_eq!(v.stick.map(|p| p.median), Some(0.0));
        assert_eq!(v.heldout.map(|p| p.median), Some(-1.0));
        assert_eq!(v.base.heldout, Some(4.0));
    }
}
