//! Integration tests of the simulator, one binary with modules by topic.

mod bad_arena;
mod motion;
mod reference;
mod sensing;
