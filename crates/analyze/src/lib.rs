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
//! - [`output`]: `mqe.csv`, `episodes.csv`, `operators.csv`, `regions.csv`, `summary.json`;
//!   [`figures`]: `mqe` and `episodes`.
//! - [`export`]: a session (or any frames) as a LeRobot v3.0 data set.
//!
//! # Speed (`coherence bench analyze`: the whole command on a LeRobot v3.0 data set)
//!
//! The bench writes a synthetic data set (8 state + 2 action elements, episodes of 500
//! frames, 7 operators named in the tasks) and times `analyze` on it: reading the Parquet
//! data, both maps, the scores, the 4 extra stability maps and every output file. Measured on
//! a 2-core virtual machine shared with other builds (load average 5–7 during the runs, so
//! absolute times are about 1.7 times those of a quiet machine; compare runs side by side):
//!
//! | frames | MQE | seconds | read / maps+scores / write | peak memory |
//! |---|---|---|---|---|
//! | 100 000 | exact after every row | 15.7 | 0.06 / 15.6 / 0.08 | 104 MiB |
//! | 1 000 000 | `--mqe-every 1000` | 143 | 0.7 / 142 / 0.02 | 649 MiB |
//!
//! Reading and writing add under 1 %: the exact MQE tracker is the cost. Side by side with
//! the version before (in-memory core only, no reading, stability or outputs) at 100 000
//! rows: 13.5 s and 61 MiB, against 15.7 s and 104 MiB for the whole command. The data set
//! is held in memory (row-major f64 plus the trackers' copies), so 10 M frames need several
//! GiB; streaming them in under 1 GiB is not done.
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
