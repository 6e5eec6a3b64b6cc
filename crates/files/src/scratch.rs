//! Private scratch folders, removed when dropped and on interrupt.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use crate::cleanup::{install_interrupt_handler, lock_cleanup, remove_stale};
use crate::FileError;

/// A private scratch folder (mode 0700 on Unix) under the system's temporary folder, with a
/// name no other process can claim first; removed when dropped, and by SIGINT or SIGTERM
/// before the program exits.
pub struct ScratchDir {
    path: PathBuf,
}

impl ScratchDir {
    /// A new, empty scratch folder named `PREFIX-PID-N`.
    pub fn new(prefix: &str) -> Result<Self, FileError> {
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
                Err(e) => return Err(FileError::new(&path, format!("cannot create folder: {e}"))),
            }
        }
        Err(FileError::new(
            &base,
            "cannot find a free name for a scratch folder",
        ))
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
