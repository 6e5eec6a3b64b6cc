//! What the single-session figures (7, 8, 10) show of the figure subject: the MQE series,
//! the teacher's teleoperation path and the learned robot's path alone after the last lap.

use coherence_learn::{Learner, Noise};
use coherence_sim::SimConfig;
use coherence_teach::{Behavior, Driver, Session};

use super::{MqeRow, PathRow, StudyConfig, StudyResults};

/// Adds the figure subject's rows of one session to `out`.
pub(super) fn figure_rows(
    config: &StudyConfig,
    subject: usize,
    behavior: Behavior,
    noise: &Noise,
    session: &Session,
    last_learner: Option<&Learner>,
    out: &mut StudyResults,
) {
    let sim = SimConfig::default();
    for pt in session.monitor.points() {
        out.mqe.push(MqeRow {
            behavior,
            subject,
            case: noise.case(),
            p: pt.p,
            lap: pt.lap,
            mqe_sensor: pt.mqe_sensor,
            mqe_action: pt.mqe_action,
        });
    }
    let row = |kind: &str, x: f64, y: f64| PathRow {
        behavior,
        case: noise.case(),
        kind: kind.to_string(),
        x,
        y,
    };
    out.paths.extend(
        session
            .ticks
            .iter()
            .filter(|t| t.lap == 0)
            .map(|t| row("teacher", t.pose.x, t.pose.y)),
    );
    if let Some(l) = last_learner {
        let start = config.arena.starts()[0];
        let run = config.eval.solo(behavior, &config.arena, &sim, noise).run(
            Driver::Learned(l),
            start,
            config.eval.seed,
        );
        out.paths
            .extend(run.path.iter().map(|&(x, y)| row("learned", x, y)));
    }
}
