//! Table II and the paper's findings, computed from the raw results.
//!
//! - [`table2`](mod@table2): the stopping rule per subject and case, and Table II beside
//!   the paper's;
//! - [`paired`]: paired differences per subject, summarised with their test;
//! - [`findings`](mod@findings): the paper's claims, one function each.

pub mod findings;
pub mod paired;
pub mod table2;

pub use findings::{findings, within_session_rho, Finding, CURVE_RHO, SMALL_LOSS_PCT};
pub use paired::{Paired, ALPHA};
pub use table2::{
    stop_outcomes, table2, write_table2_csv, PaperRow, StopOutcome, Table2Row, PAPER_TABLE2,
};
