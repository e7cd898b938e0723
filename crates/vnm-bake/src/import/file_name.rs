//! Scenes named after their file.

use std::path::Path;

use crate::scene::{Medium, Scene};

/// The scene read from `path`, named after the file.
pub(super) fn scene_from_file(path: &Path, media: Vec<Medium>, warnings: Vec<String>) -> Scene {
    Scene {
        name: file_stem(path),
        media,
        opaque: Vec::new(),
        warnings,
    }
}

/// The file name of `path` without its extension (empty when it has none).
pub(super) fn file_stem(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}
