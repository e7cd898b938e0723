//! The meshes of a .obj, .gltf or .glb file on their own, for the scene TOML's tables.

use std::path::Path;

use super::options::{ImportOptions, SceneFormat};
use super::{gltf_scene, obj_scene};
use crate::error::{BakeError, Result};
use crate::mesh::Mesh;

/// Loads only the meshes of a file, for the scene TOML: every medium and opaque surface of the
/// file merged into one mesh, whatever its materials say (the table says what it is).
pub(super) fn load_mesh_file(path: &Path, options: &ImportOptions) -> Result<Mesh> {
    let mut scene = match SceneFormat::from_path(path) {
        Some(SceneFormat::Gltf) => gltf_scene::load(path)?,
        Some(SceneFormat::Obj) => obj_scene::load(path, options)?,
        _ => {
            return Err(BakeError::scene(
                path,
                "a mesh must be a .obj, .gltf or .glb file",
            ))
        }
    };
    let mut mesh = Mesh::default();
    let meshes = scene
        .media
        .iter_mut()
        .map(|m| &mut m.mesh)
        .chain(scene.opaque.iter_mut().map(|o| &mut o.mesh));
    for m in meshes {
        m.fill_missing_normals();
        mesh.append(m);
    }
    Ok(mesh)
}
