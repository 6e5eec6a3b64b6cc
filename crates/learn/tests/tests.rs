//! Integration tests of the learner.

mod learner;
mod memory;
mod relevance;
