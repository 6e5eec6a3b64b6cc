//! Scoring the coherence of any recorded demonstration data set: which episodes and
//! operators act consistently on the same sensor evidence, before anyone trains on them.
//!
//! - [`input`]: CSV and Parquet files (list columns such as LeRobot's `observation.state`
//!   expand to their elements), several files or a folder of them as one data set, LeRobot
//!   data set folders (codebase v3.0 and v2.1) and `coherence teach` session folders, into a
//!   [`Table`].
//! - [`score`]: the rows streamed through a sensor map and an action map with the exact
//!   incremental MQE (eq. 2), eq. 3 per episode, and a position-independent **incoherence**
//!   score per episode and operator (defined in [`score`]) with the evidence behind it, the
//!   ranking's stability across map seeds, and the sensor regions with the widest spread of
//!   actions.
//! - [`output`]: `mqe.csv`, `episodes.csv`, `operators.csv`, `regions.csv`,
//!   `dimensions.csv`, `summary.json`;
//!   [`figures`]: `mqe` and `episodes`.
//! - [`command`]: the whole `coherence analyze` run, inputs to a committed output folder.
//! - [`export`]: a session (or any frames) as a LeRobot v3.0 data set.
//! - [`bench`](mod@bench): data sets of known incoherence, and the score against three baselines on them
//!   (`coherence bench score`).
//!
//! Two ways to run ([`score`] explains): [`analyze`] holds the table and tracks the exact MQE
//! series, which eq. 3 needs; [`analyze_stream`] reads the files four times and holds none of
//! the rows, with the same scores, ranks and stability bit for bit but only the final MQE.
//!
//! # Speed
//!
//! In memory the exact MQE tracker is nearly all of the time: each episode end refreshes
//! every row's distance (eq. 2 sums them all), so the cost grows with episodes × rows.
//! Streamed, memory is 8 bytes a row with an operator column plus each map's sums per
//! (node, episode) and (node, operator) pair that occurs, and the diagnosis's per (masked
//! node, group) pair and sensor dimension. `coherence bench analyze` measures the real command;
//! the figures of one machine are in `docs/benchmarks.md`.
//!
//! ```
//! use coherence_analyze::{analyze, AnalyzeConfig, Table};
//!
//! // Four episodes of a 1-D policy a = s; the last one ignores its sensor.
//! let mut t = Table { sensor_names: vec!["s".into()], action_names: vec!["a".into()], ..Table::default() };
//! t.episode_names = ["one", "two", "three", "careless"].map(String::from).to_vec();
//! for k in 0..800 {
//!     let s = ((k / 4) % 20) as f64 / 20.0; // every episode visits every state
//!     let e = (k % 4) as u32;
//!     t.sensors.push(s);
//!     t.actions.push(if e < 3 { s } else { ((k * 37) % 20) as f64 / 20.0 });
//!     t.episode.push(e);
//!     t.source_row.push(k + 1);
//! }
//! let a = analyze(&t, &AnalyzeConfig::default(), &mut |_| {})?;
//! assert_eq!(a.episodes[3].rank, Some(4)); // the careless episode is the least coherent
//! # Ok::<(), coherence_analyze::AnalyzeError>(())
//! ```
#![deny(missing_docs)]

pub mod bench;
pub mod command;
mod error;
pub mod export;
pub mod figures;
pub mod input;
pub mod output;
pub mod score;

pub use error::AnalyzeError;
pub use error::Location;
pub use input::{ColumnSpec, Request, Table};
pub use score::{analyze, analyze_stream, Analysis, AnalyzeConfig, Normalize, StreamProgress};
