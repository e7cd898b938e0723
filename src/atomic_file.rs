//! Output files written whole or not at all: each is written to a temporary sibling, then
//! renamed into place.

use std::path::{Path, PathBuf};

use anyhow::Context;

/// A temporary sibling of `path` (same directory, so the final rename is atomic).
pub(crate) fn temp_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

/// Writes `json` to `path` through a temporary sibling (as the other outputs), so that no
/// partial file is left.
pub(crate) fn write_atomically(path: &Path, json: &str) -> anyhow::Result<()> {
    let tmp = temp_path(path);
    let written = std::fs::write(&tmp, json).and_then(|()| std::fs::rename(&tmp, path));
    if written.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    written.with_context(|| format!("writing {}", path.display()))
}
