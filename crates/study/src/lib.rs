//! The paper's study, run with synthetic subjects: everything `coherence study` writes.
//!
//! - [`evolve`](mod@evolve): the search for the reference controller that sets the weights
//!   of eq. 4 (eq. 4 itself, the evaluation laps and the reference's data are
//!   `coherence-eval`'s, so that the server scores solo laps without the study).
//! - [`protocol`]: subjects, sessions in parallel, per-lap performance ([`run`],
//!   [`StudyConfig`], [`StudyResults`]), with sharding.
//! - [`analysis`]: Table II and the paper's findings, each with its statistic, spread and a
//!   test across subjects; `stopping`: the stopping rule against baselines; [`sweep`]:
//!   which findings hold over a grid of settings.
//! - `allows`: what cases 2 and 4 allow — the learner against the bound of their view, and
//!   the held-out prediction of the teacher against predicting the mean action.
//! - [`output`]: the files of a study's output folder, written and read back — figs. 4–10
//!   (`figures`), `report.md` (`report`) and the raw CSV tables with the merge of shards
//!   ([`tables`]).
//! - [`scenes`]: the figures of one arena and of one teaching session, which `coherence arena
//!   show` and `coherence teach` save.
//!
//! ```
//! use coherence_eval::Reference;
//! use coherence_study::{analysis, run, StudyConfig};
//! use coherence_teach::Behavior;
//!
//! let mut config = StudyConfig::quick(Reference::builtin().expect("built-in reference"), 3);
//! config.subjects = 1;
//! config.laps = 2;
//! config.behaviors = vec![Behavior::WallFollowing];
//! let results = run(&config, &|| {})?;
//! assert_eq!(results.laps.len(), 4 * 3); // 4 cases × (teleoperation + 2 laps)
//! let table = analysis::table2(&analysis::stop_outcomes(&results));
//! assert_eq!(table.len(), 4);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![deny(missing_docs)]

mod allows;
pub mod analysis;
mod error;
pub mod evolve;
mod figures;
pub mod output;
pub mod protocol;
mod report;
pub mod scenes;
mod stats;
mod stopping;
pub mod sweep;
pub mod tables;

pub use error::StudyError;
pub use evolve::{evolve, EvolveConfig};
pub use protocol::{run, StudyConfig, StudyResults};
