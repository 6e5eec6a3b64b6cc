//! Eq. 4 — `performance = α1·d + α2·t`, smaller is better — in one place below both the
//! study and the server.
//!
//! - [`evaluation`]: a controller run alone for one lap from each of several fixed starts
//!   ([`evaluate`], [`EvalSettings`], [`Evaluation`]), or a synthetic teacher driving the same
//!   laps itself ([`Driven`]).
//! - [`reference`](mod@reference): the reference controller whose distance and lap time give eq. 4's
//!   weights ([`Reference`], [`Eq4Weights`]); the project's committed reference is built in,
//!   and so is the bound of what case 2's view allows ([`CASE2_BOUND`]).
//!
//! The search that finds a reference (`evolve`) stays in `coherence-study`: it is the only
//! user of the genetic algorithm and of rayon, and the server needs neither.
//!
//! ```
//! use coherence_eval::{evaluate, Driven, EvalSettings, Reference};
//! use coherence_learn::{Action, Noise};
//! use coherence_sim::{Arena, SimConfig};
//! use coherence_teach::Behavior;
//!
//! let reference = Reference::builtin()?;
//! let settings = EvalSettings { starts: 1, ..EvalSettings::default() };
//! let arena = Arena::by_name_or_path("paper").expect("built-in arena");
//! let policy = |r: &[f64; 8]| reference.controller.act(r);
//! let e = evaluate(Driven::Learned(&policy), Behavior::WallFollowing, &arena,
//!                  &SimConfig::default(), &Noise::none(), &settings);
//! assert_eq!(e.performances(&reference, &settings).len(), 1);
//! # Ok::<(), coherence_eval::EvalError>(())
//! ```
#![deny(missing_docs)]

mod error;
pub mod evaluation;
pub mod reference;

pub use error::EvalError;
pub use evaluation::{evaluate, Driven, EvalSettings, Evaluation};
pub use reference::{Eq4Weights, LinearController, Reference, CASE2_BOUND, DEFAULT_REFERENCE};
