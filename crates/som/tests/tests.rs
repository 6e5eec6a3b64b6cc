//! Integration tests of the SOM crate, one binary with modules by topic.

mod bad_input;
mod bmu;
mod exact_mqe;
