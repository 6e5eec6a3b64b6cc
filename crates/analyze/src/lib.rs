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
//! # Speed (`coherence bench analyze`: 8 sensor + 2 action columns, episodes of 500 rows)
//!
//! On a 2-core AMD EPYC virtual machine, the two maps on one thread each:
//!
//! | rows | MQE | seconds | peak memory |
//! |---|---|---|---|
//! | 100 000 | exact after every row | 7.8 s | 61 MiB |
//! | 1 000 000 | exact after each episode's first row, every 1 000 rows and at each episode end (`--mqe-every 1000`) | 63 s | 357 MiB |
//!
//! In the same session the version before member-local storage in the SOM tracker took
//! 10.8 s and 133 s on the same inputs (the latter with half the checkpoints: it had none at
//! episode starts). `coherence analyze` on a 1M-row LeRobot-style Parquet file of other
//! synthetic data (list columns, 2000 episodes, 7 operators) took 84 s and 391 MiB, reading
//! and all outputs included; `perf` put 95 % of that in the tracker. This machine's speed
//! drifted by about 20 % over that session (the 100k run took 6.5 s to 7.8 s, the old
//! version 9.4 s to 12.2 s), so compare runs made side by side.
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
pub use score::{analyze, Analysis, AnalyzeConfig, Normalize};
