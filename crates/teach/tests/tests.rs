//! Integration tests of teaching sessions, over several seeds.

mod findings;
mod mcap;
mod memory;
mod records;
mod relevance;
mod switch;
mod takeover;
