//! Integration tests of the analyzer.

mod bad_input;
mod known_noise;
