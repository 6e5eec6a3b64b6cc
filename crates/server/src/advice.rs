//! The stop advice shown to the teacher: the stopping rule over the interactive laps ended so
//! far, and what stopping there would save at the session's rate of examples per lap.

use coherence_learn::stop_lap;
use coherence_teach::SessionRun;

use crate::protocol::StopAdvice;

/// The stopping rule over the interactive laps ended so far; it can fire at lap j only
/// once lap j + 1 has ended.
pub(crate) fn stop_advice(run: &SessionRun, last: u32) -> Option<StopAdvice> {
    if last < 3 {
        return None;
    }
    let predictions = run.monitor().predictions(1, last);
    let j = stop_lap(&predictions)?;
    if j >= last {
        return None;
    }
    let laps = run.laps();
    let examples_of = |range: std::ops::RangeInclusive<u32>| -> usize {
        laps.iter()
            .filter(|l| range.contains(&l.lap))
            .map(|l| l.examples as usize)
            .sum()
    };
    let at_stop = examples_of(1..=j);
    let total = run.config().laps;
    let rate = examples_of(1..=last) as f64 / f64::from(last);
    let left = total.saturating_sub(j);
    Some(StopAdvice {
        lap: j,
        examples_at_stop: at_stop,
        laps_left: left,
        examples_saved_estimate: (rate * f64::from(left)).round() as usize,
    })
}
