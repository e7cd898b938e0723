//! Scene import: glTF 2.0, OBJ + MTL and the scene TOML (DESIGN §2): the media to bake and the
//! opaque surfaces around them. glTF materials with transmission, volume or `extras.vnm`, MTL
//! materials with `vnm_*` keys, meshes without a material and TOML `[[medium]]` tables are media;
//! other materials and TOML `[[opaque]]` tables are opaque (each importer's module says how).

mod file_name;
mod gltf_scene;
mod mesh_file;
mod obj_scene;
mod options;
mod textures;
mod toml_scene;
mod transform;

pub use options::{ImportOptions, SceneFormat};

use std::path::Path;

use crate::error::{BakeError, Result};
use crate::scene::Scene;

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
