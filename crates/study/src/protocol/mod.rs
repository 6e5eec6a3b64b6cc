//! The paper's protocol over synthetic subjects.
//!
//! Subject `i` has an expertise drawn once from U(`expertise_low`, `expertise_high`) with the
//! study seed (default U(0.2, 1.0): from novice to expert), and teaches every case of Table I
//! with it, one session per behaviour and case (one teleoperation lap, then `laps` interactive
//! laps). After each interactive lap of wall following, the learner as it stands — the one
//! batch learning from the examples of laps 1..k would build — runs alone from the evaluation
//! starts and is scored with eq. 4. Wandering has no agreed performance metric (the paper says
//! so of its Fig. 10); its laps carry the interventions and predictions only.
//!
//! Jobs (subject × behaviour × case) run in parallel; results are sorted, so the output does
//! not depend on scheduling. `shard = (k, n)` runs the subjects with `i % n == k` only; the
//! shards' raw tables concatenate into the full study ([`crate::tables::merge`]).
//!
//! The module's parts: [`StudyConfig`] (configuration and seeds), the result rows
//! ([`LapRow`], [`MqeRow`], [`PathRow`], [`HeldoutRow`], [`TeacherRow`], [`StudyResults`]), job running ([`run`]) and the
//! capture of the figure subject's series and paths.

mod capture;
mod config;
mod jobs;
mod rows;

pub use config::{StudyConfig, MAX_LAPS, MAX_SUBJECTS, MIN_LAPS};
pub use jobs::run;
pub(crate) use rows::case_number;
pub use rows::{per_lap, HeldoutRow, LapRow, MqeRow, PathRow, StudyResults, TeacherRow};
