//! What an interrupt removes before the program exits, and what runs killed outright left.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Mutex, Once};

/// What an interrupt removes before the program exits: the staging folders of outputs being
/// written (their removal is announced), and scratch folders and replaced outputs on their
/// way out (removed quietly).
pub(crate) struct Cleanup {
    pub(crate) partial: Vec<PathBuf>,
    pub(crate) quiet: Vec<PathBuf>,
}

static CLEANUP: Mutex<Cleanup> = Mutex::new(Cleanup {
    partial: Vec::new(),
    quiet: Vec::new(),
});

pub(crate) fn lock_cleanup() -> std::sync::MutexGuard<'static, Cleanup> {
    // A panic while holding the lists leaves them usable: they are only lists of paths.
    CLEANUP.lock().unwrap_or_else(|e| e.into_inner())
}

/// Removes the folders in `dir` named `PREFIX` + a process id (+ anything after a `-`) whose
/// process has ended. A process that may still run (or whose state cannot be known) keeps
/// its folder: it may be writing there.
pub(crate) fn remove_stale(dir: &Path, prefix: &str) {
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

pub(crate) fn install_interrupt_handler() {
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
