//! OBJ + MTL import through tobj: one medium per material.
//!
//! MTL has no extinction coefficient, so vnm reads its own keys from a material: `vnm_sigma_t r g b`
//! (per scene unit) and `vnm_void 1`; the index of refraction is the standard `Ni`. A material
//! without `vnm_sigma_t` gets sigma_t = 0 (as glTF without KHR_materials_volume). Roughness is
//! `Pr` (the PBR extension of MTL) or, without it, derived from the Phong exponent `Ns`
//! ([`roughness_from_phong_exponent`]); neither gives [`DEFAULT_ROUGHNESS`].

use std::collections::HashMap;
use std::path::Path;

use glam::{DVec3, Vec3};

use super::file_name::scene_from_file;
use super::options::ImportOptions;
use crate::error::{BakeError, Result};
use crate::mesh::Mesh;
use crate::scene::{roughness_from_phong_exponent, Medium, Scene, DEFAULT_IOR, DEFAULT_ROUGHNESS};

pub(super) fn load(path: &Path, import: &ImportOptions) -> Result<Scene> {
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ..Default::default()
    };
    let (models, materials) = tobj::load_obj(path, &options)
        .map_err(|e| BakeError::scene(path, format!("cannot read OBJ: {e}")))?;
    let mut warnings = Vec::new();
    let materials = match materials {
        Ok(m) => m,
        Err(e) => {
            warnings.push(format!("material library not loaded ({e}); using defaults"));
            Vec::new()
        }
    };
    let mut media: Vec<Medium> = Vec::new();
    let mut medium_of_material: HashMap<Option<usize>, usize> = HashMap::new();
    for model in &models {
        let mesh = &model.mesh;
        if mesh.positions.len() % 3 != 0 || mesh.indices.len() % 3 != 0 {
            return Err(BakeError::scene(
                path,
                format!("object \"{}\": malformed vertex or face lists", model.name),
            ));
        }
        let positions: Vec<DVec3> = mesh
            .positions
            .chunks_exact(3)
            .map(|p| DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64))
            .collect();
        let normals: Vec<Vec3> = if mesh.normals.len() == mesh.positions.len() {
            mesh.normals
                .chunks_exact(3)
                .map(|n| {
                    Vec3::new(n[0], n[1], n[2])
                        .try_normalize()
                        .unwrap_or(Vec3::Y)
                })
                .collect()
        } else {
            Vec::new()
        };
        let part = Mesh {
            positions,
            normals,
            triangles: mesh
                .indices
                .chunks_exact(3)
                .map(|t| [t[0], t[1], t[2]])
                .collect(),
        };
        let key = mesh.material_id.filter(|i| *i < materials.len());
        let index = match medium_of_material.get(&key) {
            Some(i) => *i,
            None => {
                let medium = match key {
                    Some(i) => medium_from_material(path, &materials[i])?,
                    None => Medium {
                        name: model.name.clone(),
                        mesh: Mesh::default(),
                        sigma_t: [0.0; 3],
                        ior: DEFAULT_IOR,
                        roughness: DEFAULT_ROUGHNESS,
                        is_void: false,
                    },
                };
                media.push(medium);
                medium_of_material.insert(key, media.len() - 1);
                media.len() - 1
            }
        };
        // No `vn`: crease-angle normals, so flat faces shade flat (crate::normals).
        let part = if part.normals.is_empty() {
            crate::normals::crease_normals(&part, import.crease_angle_deg)
        } else {
            part
        };
        media[index].mesh.append(&part);
    }
    Ok(scene_from_file(path, media, warnings))
}

fn medium_from_material(path: &Path, material: &tobj::Material) -> Result<Medium> {
    let name = material.name.clone();
    let bad = |key: &str, value: &str| {
        BakeError::scene(
            path,
            format!("material \"{name}\": {key} \"{value}\" is not valid"),
        )
    };
    let sigma_t = match material.unknown_param.get("vnm_sigma_t") {
        Some(value) => {
            let parts: Vec<f32> = value
                .split_whitespace()
                .map(str::parse)
                .collect::<std::result::Result<_, _>>()
                .map_err(|_| bad("vnm_sigma_t", value))?;
            match parts[..] {
                [r, g, b] => [r, g, b],
                [v] => [v; 3],
                _ => return Err(bad("vnm_sigma_t", value)),
            }
        }
        None => [0.0; 3],
    };
    let is_void = match material.unknown_param.get("vnm_void").map(|v| v.trim()) {
        None | Some("0") | Some("false") => false,
        Some("1") | Some("true") => true,
        Some(v) => return Err(bad("vnm_void", v)),
    };
    // `Pr` (the PBR extension of MTL) when given, else from the Phong exponent `Ns`.
    let roughness = match material.unknown_param.get("Pr") {
        Some(value) => value
            .trim()
            .parse::<f32>()
            .ok()
            .filter(|r| (0.0..=1.0).contains(r))
            .ok_or_else(|| bad("Pr", value))?,
        None => material
            .shininess
            .map_or(DEFAULT_ROUGHNESS, roughness_from_phong_exponent),
    };
    Ok(Medium {
        name,
        mesh: Mesh::default(),
        sigma_t,
        ior: material.optical_density.unwrap_or(DEFAULT_IOR),
        roughness,
        is_void,
    })
}
