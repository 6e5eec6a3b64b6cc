//! What cases 2 and 4 allow, in `report.md`: the learner against the bound of what their
//! view allows, and (with `study --heldout`) the learner's held-out prediction of its teacher
//! against predicting the mean action, and its eq. 4 against its teacher's own driving.
//!
//! The bound is a linear reactive controller evolved through case 2's sensors
//! ([`crate::tables::Bound`]). It bounds case 4 too: an evaluation lap runs the learned
//! behaviour alone through the case's sensors, and actuator noise corrupts only the
//! teacher's commands while teaching (`coherence_teach::Solo` applies sensor noise only to a learner),
//! so case 4's evaluation sees exactly case 2's view. What case 4 adds is noise in the
//! examples: it lowers what a learner can take from its teacher, not what the view allows.
//! A learner copies teachers who keep 10–40 mm from the wall, while the bound scrapes along it,
//! so the case-1 learner (the same teachers, a clean view) is shown beside it as what copying
//! them reaches.

use std::fmt::Write;

use coherence_learn::NoiseCase;
use coherence_teach::Behavior;

use crate::analysis::Paired;
use crate::protocol::StudyResults;
use crate::stats;
use crate::tables::{Bound, StudyInfo};

/// The section's markdown (empty without a bound or a held-out table).
pub(crate) fn markdown(info: &StudyInfo, results: &StudyResults) -> String {
    let mut out = String::new();
    if let Some(b) = Bound::for_study(info) {
        bound_section(&mut out, &b, results);
    }
    if info.heldout {
        heldout_section(&mut out, results);
        teacher_section(&mut out, results);
    }
    out
}

fn bound_section(out: &mut String, b: &Bound, results: &StudyResults) {
    let wf = Behavior::WallFollowing;
    let last = results.last_lap(wf);
    let _ = writeln!(out, "\n## What cases 2 and 4 allow\n");
    let _ = writeln!(
        out,
        "A linear reactive controller evolved on case {}'s readings (`coherence evolve --case {}`) scores {:.2} on eq. 4 with this study's weights ({:.1} mm from the wall, {:.1} s a lap, {}/{} evaluation laps finished): the bound of what that view allows. It bounds case 4 as well, since evaluation laps drive through the case's sensors and actuator noise only corrupts the teacher's commands. The learner after its last three laps (laps {}–{}), median over the subjects' laps, beside the case-1 learner taught by the same teachers with a clean view:\n",
        b.case,
        b.case,
        b.performance,
        b.distance_mm,
        b.time_s,
        b.finished.0,
        b.finished.1,
        last.saturating_sub(2).max(1),
        last
    );
    let _ = writeln!(
        out,
        "| case | learner's eq. 4 | learner ÷ bound | sessions uncensored after lap {last} |\n|---|---|---|---|"
    );
    for case in NoiseCase::ALL {
        let rows = || {
            results
                .laps
                .iter()
                .filter(move |r| r.behavior == wf && r.case == case)
        };
        let eq4: Vec<f64> = rows()
            .filter(|r| r.lap > 0 && r.lap + 2 >= last)
            .filter_map(|r| r.performance)
            .collect();
        let Some(m) = stats::quantile(&eq4, 0.5) else {
            continue;
        };
        let at_last: Vec<bool> = rows()
            .filter(|r| r.lap == last && r.censored.is_some())
            .map(|r| r.is_censored())
            .collect();
        let _ = writeln!(
            out,
            "| {} | {m:.2} | {:.1} | {} of {} |",
            case.number(),
            m / b.performance,
            at_last.iter().filter(|c| !**c).count(),
            at_last.len()
        );
    }
}

fn heldout_section(out: &mut String, results: &StudyResults) {
    let wf = Behavior::WallFollowing;
    let _ = writeln!(out, "\n## Held-out prediction of the teacher\n");
    let _ = writeln!(
        out,
        "The learner after lap k against the teacher's own actions in lap k + 1 (mean absolute difference per wheel, Khepera units), beside predicting the mean action of every example of laps 1..k (a learner that ignores the sensors); per subject the mean over laps, then the median over subjects (`heldout.csv`). The learner learns something from the sensors where the difference is negative by the sign test.\n"
    );
    let _ = writeln!(
        out,
        "| case | learner | mean action | learner − mean action |\n|---|---|---|---|"
    );
    for case in NoiseCase::ALL {
        let per_subject: Vec<(f64, f64)> = results
            .subjects(wf)
            .into_iter()
            .filter_map(|s| {
                let rows: Vec<(f64, f64)> = results
                    .heldout
                    .iter()
                    .filter(|h| h.behavior == wf && h.subject == s && h.case == case)
                    .map(|h| (h.learner_error, h.mean_action_error))
                    .collect();
                let n = rows.len() as f64;
                (!rows.is_empty()).then(|| {
                    let (l, m) = rows.iter().fold((0.0, 0.0), |(a, b), r| (a + r.0, b + r.1));
                    (l / n, m / n)
                })
            })
            .collect();
        let learner: Vec<f64> = per_subject.iter().map(|p| p.0).collect();
        let mean: Vec<f64> = per_subject.iter().map(|p| p.1).collect();
        let diffs: Vec<f64> = per_subject.iter().map(|p| p.0 - p.1).collect();
        let (Some(l), Some(m), Some(d)) = (
            stats::quantile(&learner, 0.5),
            stats::quantile(&mean, 0.5),
            Paired::of(&diffs),
        ) else {
            continue;
        };
        let _ = writeln!(
            out,
            "| {} | {l:.2} | {m:.2} | {} |",
            case.number(),
            d.text(2)
        );
    }
}

/// The learner after the last lap against its teacher driving the same evaluation laps alone:
/// what imitation can be expected to reach. A learner can beat its teacher (it drives without
/// the teacher's reaction delay and tremor) or fall short of it (it cannot see what the
/// teacher sees), so the difference is reported, not assumed.
fn teacher_section(out: &mut String, results: &StudyResults) {
    let wf = Behavior::WallFollowing;
    if results.teacher.is_empty() {
        // A study of wandering alone: no lap to drive, no eq. 4 to score.
        return;
    }
    let last = results.last_lap(wf);
    let _ = writeln!(out, "\n## The learner against its teacher\n");
    let _ = writeln!(
        out,
        "Each subject's teacher drove the evaluation laps itself, with no learner: the same starts, as it drove its teleoperation lap (a practising teacher as it was then), its commands through the case's action noise (`teacher.csv`). It sees the arena, not the sensors, so it drives cases 2 and 4 as 1 and 3; and in cases 3 and 4 its commands are noisy while the learner's evaluation laps are not. Beside it, the learner after lap {last}; eq. 4 per subject, median over subjects, how many drove every lap to its end, and the paired difference (learner − teacher, sign test).\n"
    );
    let _ = writeln!(
        out,
        "| case | teacher alone | teachers who finished every lap | learner after lap {last} | learners who finished every lap | learner − teacher |\n|---|---|---|---|---|---|"
    );
    for case in NoiseCase::ALL {
        // Per subject: the teacher alone, then its learner.
        let pairs: Vec<[Drive; 2]> = results
            .teacher
            .iter()
            .filter(|t| t.behavior == wf && t.case == case)
            .filter_map(|t| {
                let learner = *results.session(wf, t.subject, case, last..).first()?;
                Some([
                    Drive {
                        eq4: t.performance,
                        every_lap: t.solo_finish_share == 1.0,
                    },
                    Drive {
                        eq4: learner.performance?,
                        every_lap: learner.solo_finish_share == Some(1.0),
                    },
                ])
            })
            .collect();
        let median = |side: usize| {
            let eq4: Vec<f64> = pairs.iter().map(|p| p[side].eq4).collect();
            stats::quantile(&eq4, 0.5)
        };
        let every_lap = |side: usize| pairs.iter().filter(|p| p[side].every_lap).count();
        let diffs: Vec<f64> = pairs.iter().map(|[t, l]| l.eq4 - t.eq4).collect();
        let (Some(t), Some(l), Some(d)) = (median(0), median(1), Paired::of(&diffs)) else {
            continue;
        };
        let n = pairs.len();
        let _ = writeln!(
            out,
            "| {} | {t:.2} | {} of {n} | {l:.2} | {} of {n} | {} |",
            case.number(),
            every_lap(0),
            every_lap(1),
            d.text(2)
        );
    }
}

/// One subject's evaluation laps, by the teacher alone or by its learner.
struct Drive {
    eq4: f64,
    every_lap: bool,
}
