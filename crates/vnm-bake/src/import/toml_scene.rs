//! The scene TOML: `[[medium]]` tables in painter's order, `[[opaque]]` surfaces around them
//! (meshes by path relative to the file) and `[[light]]` tables (not baked).
//!
//! ```toml
//! [[medium]]
//! name = "jelly"
//! mesh = "cube.obj"            # .obj, .gltf or .glb; every mesh of the file, whatever its materials
//! sigma_t = [2.0, 3.0, 4.0]
//! scatter = 0.3                # optional, in [0, 1]: 1 (the default) diffuse translucency, 0
//!                              # seen through like clear glass, between a mix
//! translate = [0.0, 1.0, 0.0]  # optional placement, on [[medium]] and [[opaque]] alike
//! rotate = [0.0, 45.0, 0.0]    # degrees, about x, then y, then z
//! scale = 0.5                  # a number or [x, y, z]
//! [[opaque]]
//! name = "floor"
//! mesh = "floor.obj"
//! base_color = [0.8, 0.8, 0.8] # linear RGB in [0, 1]; the defaults shown
//! metallic = 0.0
//! roughness = 0.5
//! [[light]]
//! name = "sun"                 # optional; "light N" (N from 0, in file order) when left out
//! type = "directional"         # "directional", "point" or "spot"
//! direction = [0.0, -1.0, 0.0] # the way light travels: this sun shines straight down
//! intensity = 3.0              # lux; the default 1.0
//! color = [1.0, 0.95, 0.9]     # linear RGB, finite and >= 0; the default [1, 1, 1]
//! [[light]]
//! type = "point"
//! position = [0.0, 2.0, 0.0]
//! intensity = 40.0             # candela
//! range = 10.0                 # optional cut-off distance; none when left out
//! [[light]]
//! type = "spot"
//! position = [0.0, 3.0, 0.0]
//! direction = [0.0, -1.0, 0.0] # the axis of the cone, the way it shines
//! outer_deg = 30.0             # required: no light past 30 degrees off the axis
//! inner_deg = 10.0             # full intensity within 10 degrees; the default 0
//! ```
//! A mesh is scaled, then rotated, then translated; a negative scale (a mirror) flips its winding.
//! Lights are placed as written (no `translate` or `rotate`); a key a light's type does not read
//! (`position` on a directional light, `outer_deg` on a point light) is refused.

mod lights;

use std::path::Path;

use glam::DVec3;
use serde::Deserialize;

use self::lights::LightToml;
use super::file_name::file_stem;
use super::mesh_file::load_mesh_file;
use super::options::ImportOptions;
use super::transform::{place, world_from_local};
use crate::error::{BakeError, Result};
use crate::mesh::Mesh;
use crate::scene::{
    resolve_relative, Medium, OpaqueMaterial, OpaqueSurface, Scene, DEFAULT_IOR, DEFAULT_ROUGHNESS,
    DEFAULT_SCATTER,
};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneToml {
    name: Option<String>,
    #[serde(default)]
    medium: Vec<MediumToml>,
    #[serde(default)]
    opaque: Vec<OpaqueToml>,
    /// Read table by table ([`LightToml::read`]), so that a bad key's message names its light.
    #[serde(default)]
    light: Vec<toml::Table>,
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
    #[serde(default)]
    scatter: Option<f32>,
    #[serde(default, rename = "void")]
    is_void: bool,
    #[serde(default)]
    translate: Option<[f64; 3]>,
    #[serde(default)]
    rotate: Option<[f64; 3]>,
    #[serde(default)]
    scale: Option<ScaleToml>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct OpaqueToml {
    name: String,
    mesh: String,
    #[serde(default)]
    base_color: Option<[f32; 3]>,
    #[serde(default)]
    metallic: Option<f32>,
    #[serde(default)]
    roughness: Option<f32>,
    #[serde(default)]
    translate: Option<[f64; 3]>,
    #[serde(default)]
    rotate: Option<[f64; 3]>,
    #[serde(default)]
    scale: Option<ScaleToml>,
}

/// `scale = 2.0` or `scale = [1.0, 2.0, 1.0]`.
#[derive(Debug, Deserialize)]
#[serde(untagged, expecting = "a number or an array of three numbers")]
enum ScaleToml {
    Uniform(f64),
    Axes([f64; 3]),
}

pub(super) fn load(path: &Path, options: &ImportOptions) -> Result<Scene> {
    let text = std::fs::read_to_string(path).map_err(|e| BakeError::io(path, e))?;
    let parsed: SceneToml = toml::from_str(&text)
        .map_err(|e| BakeError::scene(path, format!("invalid scene TOML: {e}")))?;
    if parsed.medium.is_empty() && parsed.opaque.is_empty() {
        return Err(BakeError::scene(path, "no [[medium]] table"));
    }
    let mut media = Vec::with_capacity(parsed.medium.len());
    for m in parsed.medium {
        let what = format!("medium \"{}\"", m.name);
        if !m.is_void && m.sigma_t.is_none() {
            return Err(BakeError::scene(
                path,
                format!("{what}: sigma_t is required unless void = true"),
            ));
        }
        let placement = [m.translate, m.rotate];
        let mesh = placed_mesh(path, &what, &m.mesh, placement, &m.scale, options)?;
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
            scatter: m.scatter.unwrap_or(DEFAULT_SCATTER),
            is_void: m.is_void,
        });
    }
    let lights = parsed
        .light
        .into_iter()
        .enumerate()
        .map(|(i, table)| LightToml::read(table, i))
        .collect::<std::result::Result<Vec<_>, String>>()
        .map_err(|m| BakeError::scene(path, m))?;
    let mut opaque = Vec::with_capacity(parsed.opaque.len());
    for o in parsed.opaque {
        let what = format!("opaque \"{}\"", o.name);
        let placement = [o.translate, o.rotate];
        let mesh = placed_mesh(path, &what, &o.mesh, placement, &o.scale, options)?;
        let plain = OpaqueMaterial::PLAIN;
        opaque.push(OpaqueSurface {
            name: o.name,
            mesh,
            material: OpaqueMaterial {
                base_color: o.base_color.unwrap_or(plain.base_color),
                metallic: o.metallic.unwrap_or(plain.metallic),
                roughness: o.roughness.unwrap_or(plain.roughness),
            },
            texture: None,
        });
    }
    Ok(Scene {
        name: parsed.name.unwrap_or_else(|| file_stem(path)),
        media,
        warnings: Vec::new(),
        opaque,
        lights,
        cameras: Vec::new(),
    })
}

/// The mesh file `relative` (to the scene file), placed by `[translate, rotate]` and `scale`;
/// `what` names the table in errors.
fn placed_mesh(
    path: &Path,
    what: &str,
    relative: &str,
    [translate, rotate]: [Option<[f64; 3]>; 2],
    scale: &Option<ScaleToml>,
    options: &ImportOptions,
) -> Result<Mesh> {
    let bad = |message: String| BakeError::scene(path, format!("{what}: {message}"));
    let finite = |key: &str, v: Option<[f64; 3]>| match v {
        Some(v) if v.iter().any(|c| !c.is_finite()) => {
            Err(bad(format!("{key} {v:?} must be finite")))
        }
        v => Ok(DVec3::from_array(v.unwrap_or_default())),
    };
    let translate = finite("translate", translate)?;
    let rotate = finite("rotate", rotate)?;
    let scale = match scale {
        None => DVec3::ONE,
        Some(ScaleToml::Uniform(s)) => DVec3::splat(*s),
        Some(ScaleToml::Axes(s)) => DVec3::from_array(*s),
    };
    if scale.to_array().iter().any(|c| !c.is_finite() || *c == 0.0) {
        return Err(bad(format!(
            "scale {:?} must be finite and non-zero",
            scale.to_array()
        )));
    }
    let mesh_path = resolve_relative(path, relative);
    let mut mesh = load_mesh_file(&mesh_path, options).map_err(|e| bad(format!("mesh: {e}")))?;
    place(&mut mesh, world_from_local(translate, rotate, scale));
    Ok(mesh)
}
