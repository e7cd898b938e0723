//! What a scene file is and how it is read: [`SceneFormat`] and [`ImportOptions`].

use std::path::Path;

use crate::error::{BakeError, Result};

/// Scene file formats that `load_scene` reads.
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
