//! Writing outputs: folders and files that appear whole or not at all, private scratch
//! folders, and what an interrupt removes before the program exits.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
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

/// What an interrupt removes before the program exits: the staging folders of outputs being
/// written (their removal is announced), and scratch folders and replaced outputs on their
/// way out (removed quietly).
struct Cleanup {
    partial: Vec<PathBuf>,
    quiet: Vec<PathBuf>,
}

static CLEANUP: Mutex<Cleanup> = Mutex::new(Cleanup {
    partial: Vec::new(),
    quiet: Vec::new(),
});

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
    pub fn create(target: &Path) -> Result<Self> {
        replaceable(target)?;
        let name = folder_name(target)?;
        remove_leftovers(target, &name);
        let staging = sibling(target, &format!(".{name}.partial-{}", std::process::id()));
        if let Some(parent) = staging.parent().filter(|p| !p.as_os_str().is_empty()) {
            ensure_dir(parent)?;
        }
        install_interrupt_handler();
        let mut cleanup = lock_cleanup();
        std::fs::create_dir(&staging)
            .with_context(|| format!("{}: cannot create folder", staging.display()))?;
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
    pub fn commit(mut self, command: &str) -> Result<()> {
        let marker = serde_json::json!({
            "command": command,
            "version": env!("CARGO_PKG_VERSION"),
        });
        write_atomic(&self.staging.join(MARKER), |w| {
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
                cleanup.quiet.retain(|p| p != &old);
            }
            return Err(e)
                .with_context(|| format!("{}: cannot move into place", self.target.display()));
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

/// A private scratch folder (mode 0700 on Unix) under the system's temporary folder, with a
/// name no other process can claim first; removed when dropped, and by SIGINT or SIGTERM
/// before the program exits.
pub struct ScratchDir {
    path: PathBuf,
}

impl ScratchDir {
    /// A new, empty scratch folder named `PREFIX-PID-N`.
    pub fn new(prefix: &str) -> Result<Self> {
        let base = std::env::temp_dir();
        remove_stale(&base, &format!("{prefix}-"));
        install_interrupt_handler();
        static NEXT: AtomicU64 = AtomicU64::new(0);
        // Creating the folder fails if the name exists (as a folder, file or link), so a
        // name someone else guessed first is skipped, never entered.
        for _ in 0..1000 {
            let n = NEXT.fetch_add(1, Ordering::Relaxed) ^ clock_bits();
            let path = base.join(format!("{prefix}-{}-{n:016x}", std::process::id()));
            let mut cleanup = lock_cleanup();
            match private_dir(&path) {
                Ok(()) => {
                    cleanup.quiet.push(path.clone());
                    return Ok(Self { path });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
                Err(e) => {
                    return Err(e)
                        .with_context(|| format!("{}: cannot create folder", path.display()))
                }
            }
        }
        anyhow::bail!(
            "{}: cannot find a free name for a scratch folder",
            base.display()
        )
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for ScratchDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.path);
        lock_cleanup().quiet.retain(|p| p != &self.path);
    }
}

/// Sub-second clock bits: scratch names differ between runs of the same process id.
fn clock_bits() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_nanos() as u64)
        .unwrap_or(0)
        .wrapping_mul(0x9E37_79B9_7F4A_7C15)
}

#[cfg(unix)]
fn private_dir(path: &Path) -> std::io::Result<()> {
    use std::os::unix::fs::DirBuilderExt;
    std::fs::DirBuilder::new().mode(0o700).create(path)
}

#[cfg(not(unix))]
fn private_dir(path: &Path) -> std::io::Result<()> {
    std::fs::create_dir(path)
}

fn lock_cleanup() -> std::sync::MutexGuard<'static, Cleanup> {
    // A panic while holding the lists leaves them usable: they are only lists of paths.
    CLEANUP.lock().unwrap_or_else(|e| e.into_inner())
}

fn folder_name(target: &Path) -> Result<String> {
    target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .with_context(|| format!("{}: an output folder needs a name", target.display()))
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

/// Removes the folders in `dir` named `PREFIX` + a process id (+ anything after a `-`) whose
/// process has ended. A process that may still run (or whose state cannot be known) keeps
/// its folder: it may be writing there.
fn remove_stale(dir: &Path, prefix: &str) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.filter_map(|e| e.ok()) {
        let name = e.file_name().to_string_lossy().into_owned();
        let Some(rest) = name.strip_prefix(prefix) else {
            continue;
        };
        let pid = rest.split('-').next().and_then(|p| p.parse::<u32>().ok());
        let is_dir = e.file_type().is_ok_and(|t| t.is_dir());
        if is_dir && pid.is_some_and(|p| !process_may_run(p)) && !in_use(&name) {
            let _ = std::fs::remove_dir_all(e.path());
        }
    }
}

/// Whether this process is using a folder named `name` now.
fn in_use(name: &str) -> bool {
    let cleanup = lock_cleanup();
    let named = |p: &PathBuf| p.file_name().is_some_and(|n| n == name);
    cleanup.partial.iter().chain(&cleanup.quiet).any(named)
}

/// Whether another process `pid` may be running: (Linux) one listed in `/proc`; elsewhere
/// every other process is assumed to run. Our own id marks an earlier process's folder
/// unless [`in_use`] says it is ours.
fn process_may_run(pid: u32) -> bool {
    if pid == std::process::id() {
        return false;
    }
    if cfg!(target_os = "linux") {
        Path::new("/proc").join(pid.to_string()).exists()
    } else {
        true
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

/// Set when SIGINT or SIGTERM arrived: the handler is removing folders and will end the
/// program with status 130.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// Blocks for good if an interrupt is being handled, so that the main thread does not end
/// the program (with its own status, or an error caused by the folders vanishing) before the
/// handler has removed them and exited with status 130.
pub fn wait_if_interrupted() {
    if INTERRUPTED.load(Ordering::SeqCst) {
        loop {
            std::thread::park();
        }
    }
}

fn install_interrupt_handler() {
    static INSTALLED: Once = Once::new();
    INSTALLED.call_once(|| {
        let handler = || {
            INTERRUPTED.store(true, Ordering::SeqCst);
            let cleanup = lock_cleanup();
            for dir in cleanup.partial.iter().chain(&cleanup.quiet) {
                // The main thread may still be writing there: try again if a file appeared
                // while the folder was being emptied.
                for _ in 0..3 {
                    if std::fs::remove_dir_all(dir).is_ok() || !dir.exists() {
                        break;
                    }
                }
            }
            if !cleanup.partial.is_empty() {
                eprintln!("interrupted: the partial output was removed");
            }
            std::process::exit(130);
        };
        if let Err(e) = ctrlc::set_handler(handler) {
            eprintln!("warning: cannot catch interrupts ({e}); an interrupted run may leave a hidden .partial folder");
        }
    });
}
