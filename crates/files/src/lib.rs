//! Files and folders that appear whole or not at all, for every crate that writes outputs
//! (sessions, figures, the study's and the analyzer's folders, the binary's own files).
//!
//! - [`write_atomic`]: one file;
//! - [`OutputDir`]: a whole output folder, staged beside its place and renamed in, which
//!   replaces only an earlier output (it holds a marker file) and never anyone's files;
//! - [`ScratchDir`]: a private scratch folder, removed when dropped;
//! - SIGINT and SIGTERM remove the staging and scratch folders before the program exits
//!   with status 130 ([`wait_if_interrupted`] keeps the main thread from exiting first).
//!
//! A file is written into a hidden temporary file beside its place, `.NAME.PID.partial.EXT`
//! (same folder, so the rename cannot cross file systems; the extension kept, so writers that
//! pick a format by it still can), and renamed into place only when it is complete: an
//! interrupted or failed run leaves no half-written file under the real name.
//!
//! ```
//! let dir = std::env::temp_dir().join(format!("coherence-files-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir)?;
//! let path = dir.join("hello.txt");
//! coherence_files::write_atomic(&path, |w| w.write_all(b"hello"))?;
//! assert_eq!(std::fs::read_to_string(&path)?, "hello");
//! # std::fs::remove_dir_all(&dir)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![deny(missing_docs)]

mod cleanup;
mod folder;
mod scratch;

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

pub use cleanup::wait_if_interrupted;
pub use folder::OutputDir;
pub use scratch::ScratchDir;

/// A file that could not be written or moved into place.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {message}")]
pub struct FileError {
    /// The file's real name.
    pub path: String,
    /// What went wrong.
    pub message: String,
}

impl FileError {
    pub(crate) fn new(path: &Path, message: impl ToString) -> Self {
        Self {
            path: path.display().to_string(),
            message: message.to_string(),
        }
    }
}

/// Creates `dir` and its parents.
pub fn ensure_dir(dir: &Path) -> Result<(), FileError> {
    std::fs::create_dir_all(dir)
        .map_err(|e| FileError::new(dir, format!("cannot create folder: {e}")))
}

/// The temporary file beside `path` that [`write_atomic`] fills and [`commit`] renames.
pub fn temp_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let ext = path
        .extension()
        .map(|e| format!(".{}", e.to_string_lossy()))
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.{}.partial{ext}", std::process::id()))
}

/// `message` (an error's text) with this process's hidden staging names — an
/// [`OutputDir`]'s folder `.NAME.partial-PID` and [`write_atomic`]'s file
/// `.NAME.PID.partial.EXT` — put back as the NAME they were to become: the user asked for
/// that name and never sees the staging one, which is gone once the error has dropped it.
pub fn real_names(message: &str) -> String {
    let pid = std::process::id();
    let folder = format!(".partial-{pid}");
    let file = format!(".{pid}.partial");
    let mut out = String::with_capacity(message.len());
    for piece in message.split_inclusive(['/', ' ', '\'', '"']) {
        out.push_str(&real_name(piece, &folder, &file).unwrap_or_else(|| piece.to_string()));
    }
    out
}

/// One path component (with what follows it) renamed, if it is a staging name.
fn real_name(piece: &str, folder: &str, file: &str) -> Option<String> {
    let hidden = piece.strip_prefix('.')?;
    // The PID must end where the suffix does, or pid 12 would match 123.
    let at = |suffix: &str| {
        hidden
            .find(suffix)
            .filter(|&i| !hidden[i + suffix.len()..].starts_with(|c: char| c.is_ascii_digit()))
    };
    if let Some(i) = at(folder) {
        return Some(format!("{}{}", &hidden[..i], &hidden[i + folder.len()..]));
    }
    let i = at(file)?;
    let name = &hidden[..i];
    let rest = &hidden[i + file.len()..];
    let ext = Path::new(name)
        .extension()
        .map(|e| format!(".{}", e.to_string_lossy()))
        .unwrap_or_default();
    Some(format!(
        "{name}{}",
        rest.strip_prefix(ext.as_str()).unwrap_or(rest)
    ))
}

/// Moves the finished temporary file `tmp` to `path`; on failure `tmp` is removed.
pub fn commit(tmp: &Path, path: &Path) -> Result<(), FileError> {
    std::fs::rename(tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(tmp);
        FileError::new(path, format!("cannot move into place: {e}"))
    })
}

/// Writes `path` through `fill` into its [`temp_path`], renamed into place only when `fill`
/// and the flush succeed; otherwise the temporary file is removed and `path` untouched.
pub fn write_atomic<E: std::fmt::Display>(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> Result<(), E>,
) -> Result<(), FileError> {
    let tmp = temp_path(path);
    let file = std::fs::File::create(&tmp)
        .map_err(|e| FileError::new(path, format!("cannot create {}: {e}", tmp.display())))?;
    let mut w = BufWriter::new(file);
    let result = fill(&mut w)
        .map_err(|e| FileError::new(path, e))
        .and_then(|()| w.flush().map_err(|e| FileError::new(path, e)));
    drop(w);
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(e);
    }
    commit(&tmp, path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_fill_leaves_neither_the_file_nor_the_temporary() {
        let dir = std::env::temp_dir().join(format!("coherence-files-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap_or_default();
        let path = dir.join("out.csv");
        let e = write_atomic(&path, |w| {
            w.write_all(b"half")?;
            Err(std::io::Error::other("disk full"))
        });
        assert!(e.is_err_and(|e| e.to_string().contains("disk full")));
        assert!(!path.exists() && !temp_path(&path).exists());
        assert!(temp_path(&path).to_string_lossy().ends_with(".partial.csv"));
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn staging_names_become_the_names_asked_for() {
        let pid = std::process::id();
        let file = temp_path(Path::new("/d/out/fig4.png"));
        let msg = format!(
            "/d/.out.partial-{pid}/summary.json: No space; {}: full; '.out.partial-{pid}0' and \
             .notes.partial-{pid}: x",
            file.display()
        );
        assert_eq!(
            real_names(&msg),
            format!(
                "/d/out/summary.json: No space; /d/out/fig4.png: full; \
                 '.out.partial-{pid}0' and notes: x"
            )
        );
        assert_eq!(real_names("plain: text"), "plain: text");
    }
}
