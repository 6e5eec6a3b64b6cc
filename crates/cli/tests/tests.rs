//! End-to-end tests: the real `coherence` binary, as a user runs it.

mod analyze;
mod arena;
mod bench;
mod common;
mod deploy;
mod reliability;
mod study;
mod teach;
