//! Scene import: glTF 2.0, OBJ + MTL and the scene TOML (DESIGN §2).

mod gltf_scene;
mod obj_scene;
mod toml_scene;

use std::path::Path;

use crate::error::{BakeError, Result};
use crate::scene::Scene;

/// Scene file formats that [`load_scene`] reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SceneFormat {
    /// glTF 2.0, JSON (.gltf) or binary (.glb).
    Gltf,
    /// Wavefront OBJ with its MTL library.
    Obj,
    /// vnm's scene TOML.
    Toml,
}

impl SceneFormat {
    /// The format named by a file's extension, if it is a scene format.
    pub fn from_path(path: &Path) -> Option<Self> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "gltf" | "glb" => Some(Self::Gltf),
            "obj" => Some(Self::Obj),
            "toml" => Some(Self::Toml),
            _ => None,
        }
    }
}

/// Reads a scene from a .gltf, .glb, .obj or .toml file and validates it
/// (see [`Scene::validate`]).
pub fn load_scene(path: &Path) -> Result<Scene> {
    let format = SceneFormat::from_path(path).ok_or_else(|| BakeError::UnknownFormat {
        path: path.to_path_buf(),
    })?;
    if !path.is_file() {
        let source = std::fs::metadata(path)
            .err()
            .unwrap_or_else(|| std::io::Error::other("not a regular file"));
        return Err(BakeError::io(path, source));
    }
    let scene = match format {
        SceneFormat::Gltf => gltf_scene::load(path)?,
        SceneFormat::Obj => obj_scene::load(path)?,
        SceneFormat::Toml => toml_scene::load(path)?,
    };
    scene.validate(path)
}

/// The scene read from `path`, named after the file.
fn scene_from_file(path: &Path, media: Vec<crate::scene::Medium>, warnings: Vec<String>) -> Scene {
    Scene {
        name: file_stem(path),
        media,
        warnings,
    }
}

/// The file name of `path` without its extension (empty when it has none).
fn file_stem(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// Loads only the meshes of a file, for the scene TOML: every medium of the file merged into one
/// mesh, whatever its materials say.
pub(crate) fn load_mesh_file(path: &Path) -> Result<crate::scene::Mesh> {
    let mut scene = match SceneFormat::from_path(path) {
        Some(SceneFormat::Gltf) => gltf_scene::load(path)?,
        Some(SceneFormat::Obj) => obj_scene::load(path)?,
        _ => {
            return Err(BakeError::scene(
                path,
                "a medium's mesh must be a .obj, .gltf or .glb file",
            ))
        }
    };
    let mut mesh = crate::scene::Mesh::default();
    for m in &mut scene.media {
        m.mesh.fill_missing_normals();
        mesh.append(&m.mesh);
    }
    Ok(mesh)
}
