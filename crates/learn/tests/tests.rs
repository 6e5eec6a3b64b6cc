//! Integration tests of the learner.

mod learner;
mod relevance;
