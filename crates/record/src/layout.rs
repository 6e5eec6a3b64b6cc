//! The files of a session folder, named once.

use std::path::{Path, PathBuf};

/// A session folder: what `coherence teach` writes and `coherence serve` records into.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SessionDir {
    dir: PathBuf,
}

impl SessionDir {
    /// Every tick ([`crate::columns::EXAMPLES`]).
    pub const EXAMPLES: &'static str = "examples.csv";
    /// MQE after every example ([`crate::columns::MQE`]).
    pub const MQE: &'static str = "mqe.csv";
    /// One row per period ([`crate::columns::LAPS`]).
    pub const LAPS: &'static str = "laps.csv";
    /// The settings ([`crate::SessionJson`]).
    pub const ABOUT: &'static str = "session.json";
    /// The recording of a `coherence serve` session.
    pub const MCAP: &'static str = "session.mcap";
    /// The figure of the session's paths (`coherence teach`).
    pub const PATH_FIGURE: &'static str = "path.png";

    /// The session folder at `dir`.
    pub fn new(dir: impl Into<PathBuf>) -> Self {
        Self { dir: dir.into() }
    }

    /// Whether `dir` holds a session's ticks (the one file every session folder has).
    pub fn is_session(dir: &Path) -> bool {
        dir.join(Self::EXAMPLES).is_file()
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.dir
    }

    /// `examples.csv`.
    pub fn examples(&self) -> PathBuf {
        self.dir.join(Self::EXAMPLES)
    }

    /// `mqe.csv`.
    pub fn mqe(&self) -> PathBuf {
        self.dir.join(Self::MQE)
    }

    /// `laps.csv`.
    pub fn laps(&self) -> PathBuf {
        self.dir.join(Self::LAPS)
    }

    /// `session.json`.
    pub fn about(&self) -> PathBuf {
        self.dir.join(Self::ABOUT)
    }

    /// `session.mcap`.
    pub fn mcap(&self) -> PathBuf {
        self.dir.join(Self::MCAP)
    }

    /// `path.png`.
    pub fn path_figure(&self) -> PathBuf {
        self.dir.join(Self::PATH_FIGURE)
    }
}
