//! Online self-organizing maps that learn one example at a time from zero knowledge, and an
//! exact, incremental mean quantization error (MQE) — the paper's measure of coherence.
//!
//! - [`Som`]: the map (rectangular or hexagonal [`Grid`], [`Schedule`]s for learning rate and
//!   radius that need no horizon, a bounded [`Kernel`]), with BMU search, quantization and
//!   topographic error, U-matrix, and weights to/from JSON. Training state (the step count
//!   that drives the schedules) is part of the map and of its JSON, so training resumes where
//!   it stopped.
//! - [`MqeTracker`]: a map plus every example given so far; after each
//!   [`MqeTracker::train_one`] it knows, exactly, the MQE of eq. 2 and the BMU of every past
//!   example under the current weights, at a small fraction of the naive cost (how: see the
//!   [`tracker`] module).
//! - [`NaiveMqe`]: the naive O(N·u·n)-per-example reference.
//!
//! # What the MQE means here
//!
//! Eq. 2 of the paper: `MQE = (1/u) Σ_k (1/n) ‖m_bmu(k) − a_k‖`, summed over *all* examples
//! seen, `u` the number of nodes, `n` the dimension, `‖·‖` the Euclidean distance — not its
//! square (libraries differ: MiniSom's `quantization_error` is the mean Euclidean distance,
//! SOM Toolbox's `mqe` likewise, while some k-means style "inertia" uses squared distances).
//! Because it divides by the number of nodes, not of examples, it grows as examples arrive:
//! fast while examples are novel, slowly once they resemble earlier ones — the signature of
//! coherent teaching. Inputs are expected scaled to [0, 1] per dimension; the MQE is reported
//! in those units.
//!
//! # Speed (`coherence bench mqe`: 8-D sensor-like data, default 10×10 map)
//!
//! Measured on a 2-core AMD EPYC virtual machine, incremental and naive in the same run from
//! the same state (µs per example at N examples seen):
//!
//! | N | incremental | naive | speed-up | memory beyond the data |
//! |---|---|---|---|---|
//! | 1 000 | 44.6 µs | 718 µs | 16× | 72 B/example |
//! | 10 000 | 20.0 µs | 6 292 µs | 314× | 77 B/example |
//! | 100 000 | 120 µs | 61 839 µs | 517× | 82 B/example |
//!
//! (largest relative MQE difference from naive in that run: 6.5e-15.) The memory column counts
//! 28 bytes of bookkeeping per example plus the unused capacity of the per-node lists, which
//! grow by doubling, so up to the data's own size again.
//!
//! The radius floor of the default schedule (0.4 with a 2σ cut-off) means that once the map
//! has ordered itself only the winner moves, so each step revisits about 1 % of the examples
//! (those of the winner) plus the few near the winner's neighbours. Each node keeps its
//! members' rows side by side, so that revisit streams through memory; with the rows in
//! arrival order instead (the previous version, built and run beside this one), a cache miss
//! per revisited example made the 100k step 1.9× slower (231 µs against 120 µs). Per step the cost still grows with N
//! (the winner's members must all be re-measured for an exact sum of Euclidean distances), so
//! for very large data [`MqeTracker::train_batch`] refreshes the exact MQE every K rows.
//!
//! ```
//! use coherence_som::{MqeTracker, NaiveMqe, SomParams};
//!
//! let config = SomParams::with_grid(4, 4).validate()?;
//! let mut fast = MqeTracker::new(config.clone(), 2)?;
//! let mut slow = NaiveMqe::new(config, 2)?;
//! for k in 0..200 {
//!     let x = [(k % 10) as f64 / 10.0, (k % 7) as f64 / 7.0];
//!     let a = fast.train_one(&x)?;
//!     let b = slow.train_one(&x)?;
//!     assert_eq!(a.bmu, b.bmu);
//!     assert!((a.mqe - b.mqe).abs() <= 1e-9 * b.mqe);
//! }
//! assert_eq!(fast.bmus(), slow.bmus());
//! # Ok::<(), coherence_som::SomError>(())
//! ```
#![deny(missing_docs)]

pub mod bench;
mod config;
mod error;
mod grid;
mod map;
mod naive;
mod schedule;
pub mod tracker;

pub use config::{Kernel, SomConfig, SomParams, MAX_NODES};
pub use error::SomError;
pub use grid::{Grid, Topology};
pub use map::{distance, Moved, Som};
pub use naive::NaiveMqe;
pub use schedule::Schedule;
pub use tracker::{BmuChange, MqeTracker, Step};
