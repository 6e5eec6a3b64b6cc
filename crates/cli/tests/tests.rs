//! End-to-end tests: the real `coherence` binary, as a user runs it.

mod arena;
mod bench;
mod common;
mod study;
mod teach;
