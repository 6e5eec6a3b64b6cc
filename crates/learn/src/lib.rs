//! Learning a reactive behaviour from teleoperation examples, and measuring how coherent they
//! are (sections III–IV of the paper).
//!
//! - [`Learner`]: a sensor SOM over the 8 IR readings (and the odometry, with
//!   [`Memory::Odometry`]), an action SOM over the two wheel
//!   speeds, and the association X̂ → Ŷ ([`Association`]: by default the action node nearest
//!   the recent mean action of the sensor node, so later corrections win); learns online
//!   ([`Learner::learn`]) or in batch ([`Learner::batch`]), and acts ([`Learner::act`]);
//!   [`Learner::frozen`] is the same policy for a solo drive, each node's command computed once.
//!   Readings are scaled by 1/1023 and speeds from ±20 units to [0, 1] ([`scale`]) before the
//!   maps see them, so MQEs are in those units.
//! - [`Monitor`]: MQE after every example (every tick taught), eq. 3 per period ([`Prediction`]), and the
//!   stopping rule ([`stop_lap`]).
//! - [`relevance`]: per-dimension weights of the readings from their smoothness
//!   ([`Relevance`], off by default), for views where some sensors carry only noise.
//! - [`association`]: how a sensor node picks its action node, and the medoid of its recent
//!   commands; [`nearest`]: or of the examples nearest the percept.
//! - [`memory`]: a decaying memory of what each sensor last saw ([`Memory`], off by
//!   default), kept per drive ([`Trace`]) for every controller ([`Policy`]), which acts on a
//!   [`Percept`]; or [`odometry`] since a sensor last saw.
//! - [`takeover`]: what a takeover teaches besides the ticks held ([`Takeover`], nothing by
//!   default): the robot's own last percepts before it ([`Backlog`]).
//! - [`regions`]: per sensor node, the spread of the actions taught there.
//! - [`Noise`]: the four cases of Table I ([`NoiseCase`], [`NoiseParams`]).
//! - [`stats`]: rank statistics (Spearman) shared by the study and the analyzer.
//! - [`guard`]: a third-party decoder's panic on a damaged file, contained and not printed.
//!
//! ```
//! use coherence_learn::{Action, Example, Learner, LearnerConfig};
//!
//! let mut learner = Learner::new(&LearnerConfig::default())?;
//! assert_eq!(learner.act(&[0.0; 8]), Action::default()); // no knowledge: stand still
//! let near_right = [0.0, 0.0, 0.0, 300.0, 600.0, 900.0, 0.0, 0.0];
//! for _ in 0..50 {
//!     learner.learn(&Example { sensors: near_right, action: Action { left: 4.0, right: 10.0 } })?;
//!     learner.learn(&Example { sensors: [0.0; 8], action: Action { left: 10.0, right: 4.0 } })?;
//! }
//! let a = learner.act(&near_right);
//! assert!(a.right > a.left, "too close on the right: turn left, got {a:?}");
//! # Ok::<(), coherence_learn::LearnError>(())
//! ```
#![deny(missing_docs)]

pub mod association;
mod error;
mod frozen;
pub mod guard;
mod learner;
pub mod memory;
mod monitor;
pub mod nearest;
mod noise;
pub mod odometry;
mod percept;
mod regions;
pub mod relevance;
pub mod scale;
pub mod stats;
pub mod takeover;

pub use association::Association;
pub use error::LearnError;
pub use frozen::Frozen;
pub use learner::{Action, Example, LearnStep, Learner, LearnerConfig, MAX_ASSOCIATION_CELLS};
pub use memory::{Memory, Trace};
pub use monitor::{stop_lap, Monitor, MqePoint, Prediction};
pub use noise::{Noise, NoiseCase, NoiseParams};
pub use percept::{Percept, Policy};
pub use regions::{regions, Region, RegionStats};
pub use relevance::Relevance;
pub use takeover::{Backlog, Takeover, BACKFILL_TICKS};
