//! Relearning a recorded session from its ticks alone.

use coherence_learn::{Backlog, Learner, Monitor, MqePoint};

use crate::config::SessionConfig;
use crate::error::TeachError;
use crate::run::{summarize, teach_tick};
use crate::session::{LapRecord, Session, TickRecord};

/// How a relearned MQE series compares with the recorded one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MqeAgreement {
    /// As many points, each equal to the last bit.
    pub same: bool,
    /// The largest difference of either map's MQE at the same point.
    pub largest_difference: f64,
}

impl MqeAgreement {
    /// Compares the `recorded` series with the `relearned` one, point by point. A
    /// recording's numbers read back exactly (serde_json's float_roundtrip), so the same
    /// examples in the same order give the same MQE to the last bit.
    pub fn of(recorded: &[MqePoint], relearned: &[MqePoint]) -> Self {
        let largest_difference = recorded
            .iter()
            .zip(relearned)
            .map(|(a, b)| {
                (a.mqe_sensor - b.mqe_sensor)
                    .abs()
                    .max((a.mqe_action - b.mqe_action).abs())
            })
            .fold(0.0, f64::max);
        Self {
            same: recorded.len() == relearned.len() && largest_difference == 0.0,
            largest_difference,
        }
    }
}

/// Re-runs the examples of recorded `ticks` through a fresh learner, in order, as the session
/// learned them (the teleoperation lap's readings observed first, as the session did): the
/// MQE series, eq. 3 and the period summaries, rebuilt from the ticks
/// alone. `finished` lists the recorded periods and whether each completed its lap; a
/// period without a record (cut off) counts as unfinished.
pub fn replay(
    config: &SessionConfig,
    ticks: Vec<TickRecord>,
    finished: &[LapRecord],
) -> Result<Session, TeachError> {
    let mut learner = Learner::new(&config.learner)?;
    let mut monitor = Monitor::new();
    // The learner's memory runs over every tick, as in the session.
    let percepts = config
        .learner
        .memory
        .percepts(ticks.iter().map(|t| (&t.sensors, t.action)));
    // And so does what a takeover teaches of the robot's own ticks before it.
    let mut backlog = Backlog::new(config.learner.takeover);
    for (t, percept) in ticks.iter().zip(&percepts) {
        let held = t.under_control.then_some(t.action);
        if let Some(step) = teach_tick(&mut learner, &mut backlog, config, t.lap, percept, held)? {
            monitor.record(t.lap, step.mqe_sensor, step.mqe_action);
        }
    }
    let laps = period_summaries(config, &ticks, finished, &monitor);
    Ok(Session {
        config: config.clone(),
        ticks,
        monitor,
        laps,
        learner,
    })
}

/// The summary of every period that has ticks or a record (a skipped teleoperation lap has no
/// ticks), in period order, in time linear in the ticks: ticks come in period order (sorted
/// copies are made only for a recording that is not), so each period is one slice of them.
fn period_summaries(
    config: &SessionConfig,
    ticks: &[TickRecord],
    finished: &[LapRecord],
    monitor: &Monitor,
) -> Vec<LapRecord> {
    let sorted: std::borrow::Cow<'_, [TickRecord]> = if ticks.is_sorted_by_key(|t| t.lap) {
        ticks.into()
    } else {
        let mut copy = ticks.to_vec();
        copy.sort_by_key(|t| t.lap);
        copy.into()
    };
    let recorded: std::collections::BTreeMap<u32, bool> =
        finished
            .iter()
            .fold(std::collections::BTreeMap::new(), |mut m, l| {
                *m.entry(l.lap).or_insert(false) |= l.finished;
                m
            });
    let mut slices = sorted.chunk_by(|a, b| a.lap == b.lap).peekable();
    let mut records = recorded.iter().peekable();
    let mut periods: Vec<(u32, &[TickRecord], bool)> = Vec::new();
    loop {
        let lap = match (slices.peek().map(|s| s[0].lap), records.peek()) {
            (None, None) => break,
            (Some(t), None) => t,
            (None, Some((&r, _))) => r,
            (Some(t), Some((&r, _))) => t.min(r),
        };
        let period = slices.next_if(|s| s[0].lap == lap).unwrap_or(&[]);
        let done = records.next_if(|(&r, _)| r == lap).is_some_and(|(_, &f)| f);
        periods.push((lap, period, done));
    }
    let laps: Vec<u32> = periods.iter().map(|p| p.0).collect();
    periods
        .iter()
        .zip(monitor.predictions_of(&laps))
        .map(|(&(lap, period, done), p)| {
            let mut rec = summarize(lap, period, done, config.sim.dt_s);
            rec.prediction_sensor = p.sensor;
            rec.prediction_action = p.action;
            rec
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Behavior;
    use coherence_learn::{Action, NoiseCase};
    use coherence_sim::Pose;

    #[test]
    fn period_summaries_do_not_depend_on_tick_order() {
        // A recording whose periods come out of order still gives one summary per period,
        // in period order, each over that period's ticks in their recorded order.
        let config = SessionConfig::new(Behavior::WallFollowing, NoiseCase::Case1, 1);
        let tick = |lap, clearance_mm, under_control| TickRecord {
            tick: 0,
            lap,
            pose: Pose::new(0.0, 0.0, 0.0),
            sensors: [0.0; 8],
            action: Action::default(),
            under_control,
            correcting: under_control,
            collided: false,
            clearance_mm,
        };
        let ticks = [
            tick(2, 10.0, true),
            tick(1, 20.0, false),
            tick(2, 30.0, false),
            tick(1, 40.0, true),
        ];
        let finished = [LapRecord {
            lap: 3,
            interventions: 0,
            examples: 0,
            prediction_sensor: 0.0,
            prediction_action: 0.0,
            lap_time_s: 0.0,
            mean_wall_distance_mm: 0.0,
            collisions: 0,
            finished: true,
        }];
        let laps = period_summaries(&config, &ticks, &finished, &Monitor::new());
        let got: Vec<(u32, u32, f64, bool)> = laps
            .iter()
            .map(|l| (l.lap, l.examples, l.mean_wall_distance_mm, l.finished))
            .collect();
        assert_eq!(
            got,
            vec![(1, 1, 30.0, false), (2, 1, 20.0, false), (3, 0, 0.0, true)]
        );
    }
}
