//! Integration tests of teaching sessions, over several seeds.

mod findings;
mod mcap;
mod records;
mod relevance;
mod switch;
