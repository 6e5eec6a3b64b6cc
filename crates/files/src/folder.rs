//! Output folders that appear complete or not at all.

use std::path::{Path, PathBuf};

use crate::cleanup::{install_interrupt_handler, lock_cleanup, remove_stale};
use crate::FileError;

/// Name of the file that marks a folder as a finished `coherence` output. It is written last,
/// so a folder holding it is complete; a folder without it is never replaced.
const MARKER: &str = ".coherence-output";

/// An output folder that appears complete or not at all: the files go into a hidden staging
/// folder `.NAME.partial-PID` beside the target, which [`OutputDir::commit`] renames into
/// place. An error drops the staging folder; SIGINT or SIGTERM removes it before the program
/// exits with status 130. A folder the run replaces must be empty or an earlier `coherence`
/// output, so that a mistyped `--out` never deletes someone's files.
///
/// Replacing is crash-safe: the old output is renamed aside to `.NAME.old-PID`, the new one
/// renamed in, and only then is the old one removed, so at every instant `NAME` is the old
/// output whole, the new one whole, or (between the two renames) absent — never a mix. A run killed outright (SIGKILL, power loss) may leave a
/// hidden `.NAME.partial-PID` or `.NAME.old-PID`; readers never look at them, and the next
/// run into the same folder removes those whose process is gone.
pub struct OutputDir {
    target: PathBuf,
    staging: PathBuf,
    committed: bool,
}

impl OutputDir {
    /// Starts writing the folder `target`.
    pub fn create(target: &Path) -> Result<Self, FileError> {
        replaceable(target)?;
        let name = folder_name(target)?;
        remove_leftovers(target, &name);
        let staging = sibling(target, &format!(".{name}.partial-{}", std::process::id()));
        if let Some(parent) = staging.parent().filter(|p| !p.as_os_str().is_empty()) {
            crate::ensure_dir(parent)?;
        }
        install_interrupt_handler();
        let mut cleanup = lock_cleanup();
        std::fs::create_dir(&staging)
            .map_err(|e| FileError::new(&staging, format!("cannot create folder: {e}")))?;
        cleanup.partial.push(staging.clone());
        drop(cleanup);
        Ok(Self {
            target: target.to_path_buf(),
            staging,
            committed: false,
        })
    }

    /// Where the files go until the folder is committed.
    pub fn path(&self) -> &Path {
        &self.staging
    }

    /// Marks the folder complete and moves it into place, replacing an earlier output.
    pub fn commit(mut self, command: &str) -> Result<(), FileError> {
        let marker = serde_json::json!({
            "command": command,
            "version": env!("CARGO_PKG_VERSION"),
        });
        crate::write_atomic(&self.staging.join(MARKER), |w| {
            serde_json::to_writer_pretty(w, &marker)
        })?;
        let name = folder_name(&self.target)?;
        let old = sibling(&self.target, &format!(".{name}.old-{}", std::process::id()));
        // Held across the renames so that an interrupt waits for them to finish.
        let mut cleanup = lock_cleanup();
        let had_old = self.target.exists();
        if had_old {
            replaceable(&self.target)?;
            // Registered first: an interrupt while it is removed below finishes the removal.
            cleanup.quiet.push(old.clone());
            std::fs::rename(&self.target, &old).map_err(|e| {
                FileError::new(
                    &self.target,
                    format!("cannot move the old output aside: {e}"),
                )
            })?;
        }
        if let Err(e) = std::fs::rename(&self.staging, &self.target) {
            if had_old {
                let _ = std::fs::rename(&old, &self.target);
                cleanup.quiet.retain(|p| p != &old);
            }
            return Err(FileError::new(
                &self.target,
                format!("cannot move into place: {e}"),
            ));
        }
        cleanup.partial.retain(|p| p != &self.staging);
        drop(cleanup);
        self.committed = true;
        if had_old {
            // The new output is in place whatever happens now: a failure here only leaves a
            // hidden folder that the next run removes.
            if let Err(e) = std::fs::remove_dir_all(&old) {
                eprintln!(
                    "warning: {}: cannot remove the replaced output ({e}); the next run into {} removes it",
                    old.display(),
                    self.target.display()
                );
            }
            lock_cleanup().quiet.retain(|p| p != &old);
        }
        Ok(())
    }
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        if self.committed {
            return;
        }
        let _ = std::fs::remove_dir_all(&self.staging);
        lock_cleanup().partial.retain(|p| p != &self.staging);
    }
}

fn folder_name(target: &Path) -> Result<String, FileError> {
    target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .ok_or_else(|| FileError::new(target, "an output folder needs a name"))
}

fn sibling(target: &Path, name: &str) -> PathBuf {
    match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.join(name),
        _ => PathBuf::from(name),
    }
}

/// Removes the hidden `.NAME.partial-PID` and `.NAME.old-PID` folders beside `target` that
/// runs killed outright left.
fn remove_leftovers(target: &Path, name: &str) {
    let dir = sibling(target, "");
    let dir = if dir.as_os_str().is_empty() {
        Path::new(".")
    } else {
        dir.as_path()
    };
    for kind in ["partial", "old"] {
        remove_stale(dir, &format!(".{name}.{kind}-"));
    }
}

/// Whether `target` may be replaced: absent, an empty folder, or an earlier output.
fn replaceable(target: &Path) -> Result<(), FileError> {
    if !target.exists() {
        return Ok(());
    }
    if !target.is_dir() {
        return Err(FileError::new(target, "exists and is not a folder"));
    }
    let empty = std::fs::read_dir(target)
        .map_err(|e| FileError::new(target, format!("cannot read folder: {e}")))?
        .next()
        .is_none();
    if empty || target.join(MARKER).is_file() {
        Ok(())
    } else {
        Err(FileError::new(
            target,
            format!("exists and is not an output of coherence (no {MARKER}); choose another --out or remove it"),
        ))
    }
}
