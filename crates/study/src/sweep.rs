//! Robustness: the wall-following study over a small grid of settings, and which findings
//! hold in which.
//!
//! The grid varies one thing at a time from the base configuration: who teaches (experts
//! only, novices only), how tolerant teachers are, the association rule, the map sizes and
//! the maps' schedules. A finding that holds only at the base setting is a fragile one.

use coherence_learn::Association;
use coherence_som::Schedule;
use coherence_teach::Behavior;

use crate::analysis::{findings, Finding};
use crate::error::StudyError;
use crate::protocol::{run, StudyConfig};

/// One setting of the grid.
#[derive(Debug, Clone)]
pub struct Setting {
    /// What differs from the base.
    pub name: String,
    /// The study to run.
    pub config: StudyConfig,
}

/// The default grid around `base` (wall following only): ten settings.
pub fn default_grid(base: &StudyConfig) -> Vec<Setting> {
    let mut base = base.clone();
    base.behaviors = vec![Behavior::WallFollowing];
    base.shard = None;
    let with = |name: &str, f: &dyn Fn(&mut StudyConfig)| {
        let mut config = base.clone();
        f(&mut config);
        Setting {
            name: name.to_string(),
            config,
        }
    };
    let scale_tolerance = |c: &mut StudyConfig, k: f64| {
        c.teacher.tolerance_mm.novice *= k;
        c.teacher.tolerance_mm.expert *= k;
    };
    vec![
        with("base", &|_| {}),
        with("experts only (expertise 0.8–1)", &|c| {
            (c.expertise_low, c.expertise_high) = (0.8, 1.0)
        }),
        with("novices only (expertise 0.2–0.4)", &|c| {
            (c.expertise_low, c.expertise_high) = (0.2, 0.4)
        }),
        with("tolerance × 1.4", &|c| scale_tolerance(c, 1.4)),
        with("tolerance × 0.7", &|c| scale_tolerance(c, 0.7)),
        with("association: vote", &|c| {
            c.learner.association = Association::Vote
        }),
        with("association: recent vote", &|c| {
            c.learner.association = Association::RecentVote { half_life: 200.0 }
        }),
        with("maps 6×6 and 4×4", &|c| {
            (c.learner.sensor_map.width, c.learner.sensor_map.height) = (6, 6);
            (c.learner.action_map.width, c.learner.action_map.height) = (4, 4);
        }),
        with("maps 14×14 and 8×8", &|c| {
            (c.learner.sensor_map.width, c.learner.sensor_map.height) = (14, 14);
            (c.learner.action_map.width, c.learner.action_map.height) = (8, 8);
        }),
        with("constant rates (0.05, radius 1)", &|c| {
            for m in [&mut c.learner.sensor_map, &mut c.learner.action_map] {
                m.learning_rate = Schedule::Constant { value: 0.05 };
                m.radius = Schedule::Constant { value: 1.0 };
            }
        }),
    ]
}

/// The findings of one setting.
#[derive(Debug, Clone)]
pub struct SweepRow {
    /// The setting.
    pub setting: String,
    /// Its findings, in the order [`findings()`] gives them.
    pub findings: Vec<Finding>,
}

/// Runs every setting; `session_done()` after each session, `setting_done(name)` after each
/// setting.
pub fn run_grid(
    grid: &[Setting],
    session_done: &(dyn Fn() + Sync),
    setting_done: &dyn Fn(&str),
) -> Result<Vec<SweepRow>, StudyError> {
    grid.iter()
        .map(|s| {
            let results = run(&s.config, session_done)?;
            setting_done(&s.name);
            Ok(SweepRow {
                setting: s.name.clone(),
                findings: findings(&results),
            })
        })
        .collect()
}

/// Sessions the grid runs (for a progress bar).
pub fn sessions(grid: &[Setting]) -> usize {
    grid.iter().map(|s| s.config.sessions()).sum()
}

/// The robustness table: one row per finding, one column per setting, ✓ where it holds.
pub fn markdown(rows: &[SweepRow]) -> String {
    let Some(first) = rows.first() else {
        return String::new();
    };
    let mut out = String::from("| finding |");
    for r in rows {
        out.push_str(&format!(" {} |", r.setting));
    }
    out.push_str("\n|---|");
    out.push_str(&"---|".repeat(rows.len()));
    out.push('\n');
    for (i, f) in first.findings.iter().enumerate() {
        out.push_str(&format!("| {} |", f.claim));
        for r in rows {
            let mark = match r.findings.get(i) {
                Some(x) if x.holds() => "✓",
                Some(x) if x.verdict == crate::analysis::Verdict::Untestable => "?",
                Some(_) => "✗",
                None => "–",
            };
            out.push_str(&format!(" {mark} |"));
        }
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use coherence_eval::Reference;

    #[test]
    fn the_grid_varies_one_thing_at_a_time_and_the_table_has_a_column_per_setting() {
        let Ok(reference) = Reference::builtin() else {
            unreachable!("the built-in reference parses")
        };
        let base = StudyConfig::quick(reference, 1);
        let grid = default_grid(&base);
        assert_eq!(grid.len(), 10);
        assert!(grid
            .iter()
            .all(|s| s.config.behaviors == [Behavior::WallFollowing]));
        assert_eq!(grid[5].config.learner.association, Association::Vote);
        assert_eq!(grid[0].config.learner, base.learner);
        let row = |name: &str, holds: bool| SweepRow {
            setting: name.into(),
            findings: vec![Finding {
                claim: "claim".into(),
                verdict: crate::analysis::Verdict::of(holds),
                evidence: String::new(),
                censoring: String::new(),
                reading: String::new(),
            }],
        };
        let md = markdown(&[row("a", true), row("b", false)]);
        assert!(md.contains("| claim | ✓ | ✗ |"), "{md}");
    }
}
