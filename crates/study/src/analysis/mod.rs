//! Table II and the paper's findings, computed from the raw results.
//!
//! - [`table2`](mod@table2): the stopping rule per subject and case, and Table II beside
//!   the paper's;
//! - [`paired`]: paired differences per subject, summarised with their test;
//! - [`findings`](mod@findings): the paper's claims, one function each, and
//!   [`ranking`]: those that rank a session's laps by eq. 3;
//! - [`censor`]: which sessions are censored, and the "untestable" verdict;
//! - [`control`]: the positive control of eq. 3 (a noise case switched at a known lap);
//! - [`versus`](mod@versus): one study against another, paired per subject (comparing learners).

pub mod censor;
pub mod control;
pub mod findings;
pub mod paired;
pub mod ranking;
pub mod table2;
pub mod versus;

pub use censor::Verdict;
pub use control::positive_control;
pub use findings::{findings, Finding, SMALL_LOSS_PCT};
pub use paired::{Paired, ALPHA};
pub use ranking::{within_session_rho, WithinSession, CURVE_RHO};
pub use table2::{
    stop_outcomes, table2, write_table2_csv, PaperRow, StopOutcome, Table2Row, PAPER_TABLE2,
};
pub use versus::{versus, Figures, Versus};
