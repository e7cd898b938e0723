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

/// How meshes are read where a file leaves something open.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImportOptions {
    /// OBJ meshes without `vn`: faces meeting at more than this angle (degrees) keep their own
    /// normals ([`crate::normals::crease_normals`]). glTF primitives without `NORMAL` are always
    /// flat, as the glTF 2.0 specification requires.
    pub crease_angle_deg: f64,
}

impl Default for ImportOptions {
    fn default() -> Self {
        Self {
            crease_angle_deg: crate::normals::DEFAULT_CREASE_ANGLE_DEG,
        }
    }
}

impl ImportOptions {
    /// Checks the crease angle (0..=180 degrees).
    pub fn validate(&self) -> Result<()> {
        if !(0.0..=180.0).contains(&self.crease_angle_deg) {
            return Err(BakeError::InvalidOptions(format!(
                "crease angle {} is out of range 0..=180 degrees",
                self.crease_angle_deg
            )));
        }
        Ok(())
    }
}

/// Reads a scene from a .gltf, .glb, .obj or .toml file with the default [`ImportOptions`] and
/// validates it (see [`Scene::validate`]).
pub fn load_scene(path: &Path) -> Result<Scene> {
    load_scene_with(path, &ImportOptions::default())
}

/// [`load_scene`] with explicit [`ImportOptions`].
pub fn load_scene_with(path: &Path, options: &ImportOptions) -> Result<Scene> {
    options.validate()?;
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
        SceneFormat::Obj => obj_scene::load(path, options)?,
        SceneFormat::Toml => toml_scene::load(path, options)?,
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
pub(crate) fn load_mesh_file(path: &Path, options: &ImportOptions) -> Result<crate::scene::Mesh> {
    let mut scene = match SceneFormat::from_path(path) {
        Some(SceneFormat::Gltf) => gltf_scene::load(path)?,
        Some(SceneFormat::Obj) => obj_scene::load(path, options)?,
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
