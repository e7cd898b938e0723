//! The meshes of a .obj, .gltf or .glb file on their own, for the scene TOML's media.

use std::path::Path;

use super::options::{ImportOptions, SceneFormat};
use super::{gltf_scene, obj_scene};
use crate::error::{BakeError, Result};
use crate::mesh::Mesh;

/// Loads only the meshes of a file, for the scene TOML: every medium of the file merged into one
/// mesh, whatever its materials say.
pub(super) fn load_mesh_file(path: &Path, options: &ImportOptions) -> Result<Mesh> {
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
    let mut mesh = Mesh::default();
    for m in &mut scene.media {
        m.mesh.fill_missing_normals();
        mesh.append(&m.mesh);
    }
    Ok(mesh)
}
