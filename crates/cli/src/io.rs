//! What the commands show and write: progress bars, and the output machinery of
//! `coherence-files` under the names the commands use.

use std::path::Path;

use indicatif::{ProgressBar, ProgressStyle};

pub use coherence_files::{wait_if_interrupted, OutputDir, ScratchDir};

/// The progress bars' look, from an indicatif `template`.
pub fn bar_style(template: &str) -> ProgressStyle {
    ProgressStyle::with_template(template)
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> ")
}

/// A progress bar of `len` steps drawn by `template`.
pub fn bar(len: usize, template: &str) -> ProgressBar {
    ProgressBar::new(len as u64).with_style(bar_style(template))
}

/// Creates `dir` and its parents.
pub fn ensure_dir(dir: &Path) -> anyhow::Result<()> {
    Ok(coherence_files::ensure_dir(dir)?)
}
