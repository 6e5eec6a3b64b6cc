//! Writing outputs: folders and files that appear whole or not at all.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, Once};

use anyhow::{Context, Result};

/// Creates `dir` and its parents.
pub fn ensure_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create folder", dir.display()))
}

/// Writes `path` through `fill` into a temporary file beside it, renamed into place only when
/// `fill` succeeds — an interrupted or failed run leaves no half-written file.
pub fn write_atomic<E>(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::result::Result<(), E>,
) -> Result<()>
where
    E: std::error::Error + Send + Sync + 'static,
{
    Ok(coherence_teach::record::write_atomic(path, fill)?)
}

/// The output folders being written now, so that an interrupt can remove them.
static STAGING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Name of the file that marks a folder as a finished `coherence` output. It is written last,
/// so a folder holding it is complete; a folder without it is never replaced.
const MARKER: &str = ".coherence-output";

/// An output folder that appears complete or not at all: the files go into a hidden staging
/// folder beside the target, which [`OutputDir::commit`] renames into place. An error drops
/// the staging folder; SIGINT or SIGTERM removes it before the program exits with status 130.
/// A folder the run replaces must be empty or an earlier `coherence` output, so that a
/// mistyped `--out` never deletes someone's files.
pub struct OutputDir {
    target: PathBuf,
    staging: PathBuf,
    committed: bool,
}

impl OutputDir {
    /// Starts writing the folder `target`.
    pub fn create(target: &Path) -> Result<Self> {
        replaceable(target)?;
        let name = target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .with_context(|| format!("{}: an output folder needs a name", target.display()))?;
        let staging = sibling(target, &format!(".{name}.partial-{}", std::process::id()));
        if staging.exists() {
            std::fs::remove_dir_all(&staging)
                .with_context(|| format!("{}: cannot clear", staging.display()))?;
        }
        ensure_dir(&staging)?;
        install_interrupt_handler();
        lock_staging().push(staging.clone());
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
    pub fn commit(mut self, command: &str) -> Result<()> {
        let marker = serde_json::json!({
            "command": command,
            "version": env!("CARGO_PKG_VERSION"),
        });
        write_atomic(&self.staging.join(MARKER), |w| {
            serde_json::to_writer_pretty(w, &marker)
        })?;
        // Held across the renames so that an interrupt waits for them to finish.
        let mut staging = lock_staging();
        let old = sibling(
            &self.target,
            &format!(
                ".{}.old-{}",
                self.target
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default(),
                std::process::id()
            ),
        );
        let had_old = self.target.exists();
        if had_old {
            replaceable(&self.target)?;
            std::fs::rename(&self.target, &old).with_context(|| {
                format!(
                    "{}: cannot move the old output aside",
                    self.target.display()
                )
            })?;
        }
        if let Err(e) = std::fs::rename(&self.staging, &self.target) {
            if had_old {
                let _ = std::fs::rename(&old, &self.target);
            }
            return Err(e)
                .with_context(|| format!("{}: cannot move into place", self.target.display()));
        }
        staging.retain(|p| p != &self.staging);
        drop(staging);
        if had_old {
            std::fs::remove_dir_all(&old)
                .with_context(|| format!("{}: cannot remove the old output", old.display()))?;
        }
        self.committed = true;
        Ok(())
    }
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        if self.committed {
            return;
        }
        let _ = std::fs::remove_dir_all(&self.staging);
        lock_staging().retain(|p| p != &self.staging);
    }
}

fn lock_staging() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    // A panic while holding the list leaves it usable: it is only a list of paths.
    STAGING.lock().unwrap_or_else(|e| e.into_inner())
}

fn sibling(target: &Path, name: &str) -> PathBuf {
    match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.join(name),
        _ => PathBuf::from(name),
    }
}

/// Whether `target` may be replaced: absent, an empty folder, or an earlier output.
fn replaceable(target: &Path) -> Result<()> {
    if !target.exists() {
        return Ok(());
    }
    if !target.is_dir() {
        anyhow::bail!("{}: exists and is not a folder", target.display());
    }
    let empty = std::fs::read_dir(target)
        .with_context(|| format!("{}: cannot read folder", target.display()))?
        .next()
        .is_none();
    if empty || target.join(MARKER).is_file() {
        Ok(())
    } else {
        anyhow::bail!(
            "{}: exists and is not an output of coherence (no {MARKER}); choose another --out or remove it",
            target.display()
        )
    }
}

fn install_interrupt_handler() {
    static INSTALLED: Once = Once::new();
    INSTALLED.call_once(|| {
        let handler = || {
            let staging = lock_staging();
            for dir in staging.iter() {
                let _ = std::fs::remove_dir_all(dir);
            }
            if !staging.is_empty() {
                eprintln!("interrupted: the partial output was removed");
            }
            std::process::exit(130);
        };
        if let Err(e) = ctrlc::set_handler(handler) {
            eprintln!("warning: cannot catch interrupts ({e}); an interrupted run may leave a hidden .partial folder");
        }
    });
}
