//! Small helpers for writing outputs.

use std::path::Path;

use anyhow::{Context, Result};

/// Creates `dir` and its parents.
pub fn ensure_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create folder", dir.display()))
}
