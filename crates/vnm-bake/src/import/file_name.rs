//! Scenes named after their file, and opaque surfaces named apart.

use std::path::Path;

use crate::scene::{Medium, OpaqueSurface, Scene};

/// The scene read from `path`, named after the file.
pub(super) fn scene_from_file(path: &Path, media: Vec<Medium>, warnings: Vec<String>) -> Scene {
    Scene {
        name: file_stem(path),
        media,
        opaque: Vec::new(),
        lights: Vec::new(),
        cameras: Vec::new(),
        warnings,
    }
}

/// The file name of `path` without its extension (empty when it has none).
pub(super) fn file_stem(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// `name`, or, when a surface in `taken` already has it, `name (material)`, else `name 2`,
/// `name 3`, ...
pub(super) fn unique_name(name: &str, material: Option<&str>, taken: &[OpaqueSurface]) -> String {
    let free = |n: &str| taken.iter().all(|o| o.name != n);
    if free(name) {
        return name.to_owned();
    }
    if let Some(m) = material.filter(|m| !m.is_empty() && *m != name) {
        let with = format!("{name} ({m})");
        if free(&with) {
            return with;
        }
    }
    (2..)
        .map(|k| format!("{name} {k}"))
        .find(|n| free(n))
        .unwrap_or_else(|| name.to_owned())
}
