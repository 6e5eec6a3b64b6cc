//! The paper's study, run with synthetic subjects: everything `coherence study` writes.
//!
//! - [`reference`]: the evolved reference controller that sets the weights of eq. 4
//!   ([`evolve`], [`Reference`]); the project's committed reference is built in.
//! - [`performance`]: eq. 4 over evaluation laps from fixed starts.
//! - [`protocol`]: subjects, sessions in parallel, per-lap performance ([`run`],
//!   [`StudyConfig`], [`StudyResults`]), with sharding.
//! - [`analysis`]: Table II and the paper's findings, each with its statistic, spread and a
//!   test across subjects; [`stopping`]: the stopping rule against baselines; [`sweep`]:
//!   which findings hold over a grid of settings.
//! - [`figures`]: figs. 4–10; [`report`]: `report.md`; [`tables`]: the raw CSV tables and
//!   the merge of shards.
//!
//! ```
//! use coherence_study::{analysis, run, Reference, StudyConfig};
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
//! # Ok::<(), coherence_study::StudyError>(())
//! ```
#![deny(missing_docs)]

pub mod analysis;
mod error;
pub mod figures;
pub mod performance;
pub mod protocol;
pub mod reference;
pub mod report;
pub mod stats;
pub mod stopping;
pub mod sweep;
pub mod tables;

pub use error::StudyError;
pub use protocol::{run, StudyConfig, StudyResults};
pub use reference::{evolve, EvolveConfig, LinearController, Reference};
