//! Teaching sessions: the control loop where a robot acts from what it has learned and a
//! teacher takes over when unhappy, synthetic teachers of varying expertise, and the records.
//!
//! - [`run_session`] runs the paper's protocol ([`SessionConfig`]): one teleoperation lap,
//!   then interactive laps; every tick under teacher control is an example learned at once.
//!   Its loop is [`SessionRun`], stepped one tick at a time; a person's stick in the browser
//!   UI feeds the same [`SessionRun::step`].
//! - [`SyntheticTeacher`] drives like a person from the overhead view, for
//!   [`Behavior::WallFollowing`] or [`Behavior::Wandering`]; its human factors follow from
//!   its expertise ([`Style`], [`preset`]); every trait's constant lives in
//!   [`TeacherParams`]; a teacher may also get better lap after lap by the power law of
//!   practice ([`practice`], [`SyntheticTeacher::practising`]).
//!   A band teacher keeps the wall inside the sensor range; a by-sight
//!   one ([`TeacherKind::BySight`], [`SightParams`]) drives a line seen on the map, as a
//!   person at the teaching page does.
//! - [`Solo`] lets a learned behaviour drive alone, for evaluation, or a synthetic teacher with
//!   no learner, for its own score ([`Driver`]).
//! - [`record`] writes a session's folder and [`mcap_record`] records a session as MCAP while
//!   it runs and reads it back, both through the session record's one owner,
//!   `coherence-record`; [`replay`] relearns a recording.
//!
//! ```
//! use coherence_learn::NoiseCase;
//! use coherence_teach::{preset, run_session, Behavior, SessionConfig, SyntheticTeacher};
//!
//! let mut config = SessionConfig::new(Behavior::WallFollowing, NoiseCase::Case1, 7);
//! config.laps = 1;
//! let mut teacher = SyntheticTeacher::new(Behavior::WallFollowing, preset::EXPERT);
//! let session = run_session(&config, &mut teacher, &mut |_, _| {})?;
//! assert_eq!(session.laps.len(), 2); // the teleoperation lap and one interactive lap
//! assert!(session.laps[1].examples > 0);
//! # Ok::<(), coherence_teach::TeachError>(())
//! ```
#![deny(missing_docs)]

mod behavior;
mod config;
mod error;
mod joystick;
pub mod mcap_record;
mod params;
mod percept;
pub mod practice;
pub mod record;
mod replay;
mod run;
mod session;
mod solo;
mod teacher;

pub use behavior::{Behavior, WANDER_PERIOD_TICKS};
pub use config::{CaseSwitch, SessionConfig};
pub use error::TeachError;
pub use joystick::{Joystick, DEAD_ZONE, FULL_SPEED};
pub use params::{Span, Style, TeacherParams};
pub use practice::PracticeLaw;
pub use replay::{replay, MqeAgreement};
pub use run::{run_session, run_session_with, SessionRun, Step};
pub use session::{LapRecord, Session, TickRecord};
pub use solo::{Driver, Solo, SoloRun};
pub use teacher::{preset, SightParams, SightStyle, SyntheticTeacher, Teacher, TeacherKind, View};
