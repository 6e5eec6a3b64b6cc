//! End-to-end tests: the real `coherence` binary, as a user runs it.

mod analyze;
mod arena;
mod bench;
mod by_sight;
mod cdp;
mod common;
mod crash;
mod deploy;
mod flags;
mod full_disk;
mod reliability;
mod serve;
mod study;
mod tabs;
mod teach;
