//! The scene TOML: media in painter's order, meshes by path relative to the file.

use std::path::Path;

use serde::Deserialize;

use super::file_name::file_stem;
use super::mesh_file::load_mesh_file;
use super::options::ImportOptions;
use crate::error::{BakeError, Result};
use crate::scene::{resolve_relative, Medium, Scene, DEFAULT_IOR, DEFAULT_ROUGHNESS};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneToml {
    name: Option<String>,
    #[serde(default)]
    medium: Vec<MediumToml>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MediumToml {
    name: String,
    mesh: String,
    #[serde(default)]
    sigma_t: Option<[f32; 3]>,
    #[serde(default)]
    ior: Option<f32>,
    #[serde(default)]
    roughness: Option<f32>,
    #[serde(default, rename = "void")]
    is_void: bool,
}

pub(super) fn load(path: &Path, options: &ImportOptions) -> Result<Scene> {
    let text = std::fs::read_to_string(path).map_err(|e| BakeError::io(path, e))?;
    let parsed: SceneToml = toml::from_str(&text)
        .map_err(|e| BakeError::scene(path, format!("invalid scene TOML: {e}")))?;
    if parsed.medium.is_empty() {
        return Err(BakeError::scene(path, "no [[medium]] table"));
    }
    let mut media = Vec::with_capacity(parsed.medium.len());
    for m in parsed.medium {
        if !m.is_void && m.sigma_t.is_none() {
            return Err(BakeError::scene(
                path,
                format!(
                    "medium \"{}\": sigma_t is required unless void = true",
                    m.name
                ),
            ));
        }
        let mesh_path = resolve_relative(path, &m.mesh);
        let mesh = load_mesh_file(&mesh_path, options)
            .map_err(|e| BakeError::scene(path, format!("medium \"{}\": mesh: {e}", m.name)))?;
        media.push(Medium {
            name: m.name,
            mesh,
            sigma_t: if m.is_void {
                [0.0; 3]
            } else {
                m.sigma_t.unwrap_or_default()
            },
            ior: m.ior.unwrap_or(if m.is_void { 1.0 } else { DEFAULT_IOR }),
            roughness: m.roughness.unwrap_or(DEFAULT_ROUGHNESS),
            is_void: m.is_void,
        });
    }
    Ok(Scene {
        name: parsed.name.unwrap_or_else(|| file_stem(path)),
        media,
        warnings: Vec::new(),
        opaque: Vec::new(),
    })
}
