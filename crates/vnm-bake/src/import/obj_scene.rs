//! OBJ + MTL import through tobj: one medium per translucent material, one opaque surface per
//! object/group and plain material.
//!
//! Translucent or opaque, by the group's material:
//! - **a medium** when its material has any `vnm_*` key, or when the group has no material (no
//!   `usemtl`, a name the MTL lacks, or a missing MTL): a bare mesh is what `vnm bake mesh.obj`
//!   is for. The groups of one material form one medium, named after the material.
//! - **opaque** when its material has no `vnm_*` key: one [`OpaqueSurface`] per (object/group,
//!   material), named after the group (else the material); base colour `Kd` (default 0.8),
//!   metallic `Pm` (default 0), roughness as for media (without `Pr` or `Ns`, 0.5). What vnm does
//!   not model (texture maps, `bump`, emission `Ke`, dissolve `d` < 1) is named in a warning.
//!
//! MTL has no extinction coefficient, so vnm reads its own keys from a material: `vnm_sigma_t r g b`
//! (per scene unit), `vnm_void 1` and `vnm_scatter S` (how light leaves the medium, in [0, 1]: 1
//! diffuse translucency, 0 seen through; without it [`DEFAULT_SCATTER`]); the index of refraction
//! is the standard `Ni`. A medium without `vnm_sigma_t` (say `vnm_void 0` alone) gets
//! sigma_t = 0. Roughness is `Pr` (the PBR extension of MTL) or, without it, derived from the
//! Phong exponent `Ns` ([`roughness_from_phong_exponent`]); neither gives [`DEFAULT_ROUGHNESS`].

use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

use glam::{DVec3, Vec3};

use super::file_name::{scene_from_file, unique_name};
use super::options::ImportOptions;
use super::textures::read_image_file;
use crate::error::{BakeError, Result};
use crate::mesh::Mesh;
use crate::scene::{
    resolve_relative, roughness_from_phong_exponent, Medium, OpaqueMaterial, OpaqueSurface, Scene,
    SurfaceTexture, TextureImage, TextureWrap, DEFAULT_IOR, DEFAULT_ROUGHNESS, DEFAULT_SCATTER,
};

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
    let mut opaque: Vec<OpaqueSurface> = Vec::new();
    let mut opaque_of: HashMap<(&str, usize), usize> = HashMap::new();
    let mut images: HashMap<usize, Option<Arc<TextureImage>>> = HashMap::new();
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
        // OBJ's `v` runs up the image, glTF's (vnm's) down.
        let uvs: Option<Vec<[f32; 2]>> = (mesh.texcoords.len() / 2 == part.positions.len()
            && !mesh.texcoords.is_empty())
        .then(|| {
            mesh.texcoords
                .chunks_exact(2)
                .map(|t| [t[0], 1.0 - t[1]])
                .collect()
        });
        // No `vn`: crease-angle normals, so flat faces shade flat (crate::normals).
        let (part, uvs) = if part.normals.is_empty() {
            let (part, sources) =
                crate::normals::crease_normals_with_sources(&part, import.crease_angle_deg);
            let uvs = uvs.map(|uvs| sources.iter().map(|i| uvs[*i as usize]).collect());
            (part, uvs)
        } else {
            (part, uvs)
        };
        let key = mesh.material_id.filter(|i| *i < materials.len());
        if let Some(i) = key.filter(|i| !is_translucent(&materials[*i])) {
            let material = &materials[i];
            match opaque_of.get(&(model.name.as_str(), i)) {
                Some(k) => opaque[*k].append(&part, uvs.as_deref()),
                None => {
                    let first_use = opaque_of.keys().all(|(_, m)| *m != i);
                    if first_use {
                        warnings.extend(unmodelled(material));
                    }
                    let image = diffuse_map(path, material, i, &mut images, &mut warnings);
                    let texture = image.map(|image| {
                        if uvs.is_none() {
                            warnings.push(format!(
                                "object \"{}\": no texture coordinates (vt) for map_Kd of \
                                 material \"{}\", texel (0, 0) was used",
                                model.name, material.name
                            ));
                        }
                        SurfaceTexture {
                            image,
                            uvs: uvs
                                .clone()
                                .unwrap_or_else(|| vec![[0.0; 2]; part.positions.len()]),
                        }
                    });
                    let name = if model.name.is_empty() || model.name == "unnamed_object" {
                        &material.name
                    } else {
                        &model.name
                    };
                    opaque.push(OpaqueSurface {
                        name: unique_name(name, Some(&material.name), &opaque),
                        mesh: part,
                        material: opaque_from_material(path, material)?,
                        texture,
                    });
                    opaque_of.insert((model.name.as_str(), i), opaque.len() - 1);
                }
            }
            continue;
        }
        let index = match medium_of_material.get(&key) {
            Some(i) => *i,
            None => {
                let medium = match key {
                    Some(i) => {
                        warnings.extend(unknown_vnm_keys(&materials[i]));
                        medium_from_material(path, &materials[i])?
                    }
                    None => Medium {
                        name: model.name.clone(),
                        mesh: Mesh::default(),
                        sigma_t: [0.0; 3],
                        ior: DEFAULT_IOR,
                        roughness: DEFAULT_ROUGHNESS,
                        scatter: DEFAULT_SCATTER,
                        is_void: false,
                    },
                };
                media.push(medium);
                medium_of_material.insert(key, media.len() - 1);
                media.len() - 1
            }
        };
        media[index].mesh.append(&part);
    }
    let mut scene = scene_from_file(path, media, warnings);
    scene.opaque = opaque;
    Ok(scene)
}

/// The image of material `index`'s `map_Kd` (relative to the OBJ's directory, where tobj
/// reads the MTL from), read once per material (`images`); `None` without one, or with a
/// warning when it cannot be read (`Kd` is used alone). Options before the file name
/// (`-s 1 1 1 wood.png`) are not read: the last word is the file.
fn diffuse_map(
    path: &Path,
    material: &tobj::Material,
    index: usize,
    images: &mut HashMap<usize, Option<Arc<TextureImage>>>,
    warnings: &mut Vec<String>,
) -> Option<Arc<TextureImage>> {
    let map = material.diffuse_texture.as_deref()?.trim();
    images
        .entry(index)
        .or_insert_with(|| {
            let file = if map.starts_with('-') {
                map.split_whitespace().last().unwrap_or(map)
            } else {
                map
            };
            let file = resolve_relative(path, file);
            match read_image_file(&file, [TextureWrap::Repeat; 2]) {
                Ok(image) => Some(Arc::new(image)),
                Err(e) => {
                    warnings.push(format!(
                        "material \"{}\" (opaque): map_Kd not read ({e}), Kd was used",
                        material.name
                    ));
                    None
                }
            }
        })
        .clone()
}

/// The `vnm_*` keys of an MTL material.
const VNM_KEYS: [&str; 3] = ["vnm_sigma_t", "vnm_void", "vnm_scatter"];

/// A warning naming the `vnm_*` keys of a material that vnm does not read (a misspelt key),
/// or none.
fn unknown_vnm_keys(material: &tobj::Material) -> Option<String> {
    let mut unknown: Vec<&str> = material
        .unknown_param
        .keys()
        .map(String::as_str)
        .filter(|k| k.starts_with("vnm_") && !VNM_KEYS.contains(k))
        .collect();
    unknown.sort_unstable();
    (!unknown.is_empty()).then(|| {
        format!(
            "material \"{}\": unknown key(s) {} ignored (vnm reads {})",
            material.name,
            unknown.join(", "),
            VNM_KEYS.join(", ")
        )
    })
}

/// A material with any `vnm_*` key is a medium's.
fn is_translucent(material: &tobj::Material) -> bool {
    material.unknown_param.keys().any(|k| k.starts_with("vnm_"))
}

/// A plain material as an opaque surface's: `Kd`, `Pm`, roughness from `Pr` or `Ns`.
fn opaque_from_material(path: &Path, material: &tobj::Material) -> Result<OpaqueMaterial> {
    let plain = OpaqueMaterial::PLAIN;
    Ok(OpaqueMaterial {
        base_color: material.diffuse.unwrap_or(plain.base_color),
        metallic: match material.unknown_param.get("Pm") {
            Some(value) => unit_value(path, material, "Pm", value)?,
            None => plain.metallic,
        },
        roughness: roughness(path, material)?.unwrap_or(plain.roughness),
    })
}

/// What an opaque material holds that vnm does not model, with what was used instead: one
/// warning naming the material, or none.
fn unmodelled(material: &tobj::Material) -> Option<String> {
    let mut notes = Vec::new();
    if material.normal_texture.is_some() {
        notes.push("bump map not read, the mesh's normals were used".to_owned());
    }
    let maps = [
        ("map_Ka", material.ambient_texture.is_some()),
        ("map_Ks", material.specular_texture.is_some()),
        ("map_Ns", material.shininess_texture.is_some()),
        ("map_d", material.dissolve_texture.is_some()),
    ];
    let mut others: Vec<&str> = maps
        .iter()
        .filter(|(_, given)| *given)
        .map(|(key, _)| *key)
        .collect();
    let mut unknown: Vec<&str> = material
        .unknown_param
        .keys()
        .map(String::as_str)
        .filter(|k| k.starts_with("map_") || *k == "norm" || *k == "disp")
        .collect();
    unknown.sort_unstable();
    others.extend(unknown);
    if !others.is_empty() {
        notes.push(format!("{} not read", others.join(", ")));
    }
    let emissive = material
        .emissive
        .is_some_and(|e| e.iter().any(|c| *c != 0.0));
    if emissive {
        notes.push("emission Ke not modelled, drawn without it".to_owned());
    }
    if material.dissolve.is_some_and(|d| d < 1.0) {
        notes.push("dissolve d < 1 not modelled, drawn opaque".to_owned());
    }
    (!notes.is_empty()).then(|| {
        format!(
            "material \"{}\" (opaque): {}",
            material.name,
            notes.join("; ")
        )
    })
}

/// An MTL value that must be a number in [0, 1].
fn unit_value(path: &Path, material: &tobj::Material, key: &str, value: &str) -> Result<f32> {
    value
        .trim()
        .parse::<f32>()
        .ok()
        .filter(|r| (0.0..=1.0).contains(r))
        .ok_or_else(|| {
            BakeError::scene(
                path,
                format!(
                    "material \"{}\": {key} \"{value}\" is not valid",
                    material.name
                ),
            )
        })
}

/// `Pr` (the PBR extension of MTL) when given, else from the Phong exponent `Ns`; `None` when
/// the material has neither.
fn roughness(path: &Path, material: &tobj::Material) -> Result<Option<f32>> {
    match material.unknown_param.get("Pr") {
        Some(value) => unit_value(path, material, "Pr", value).map(Some),
        None => Ok(material.shininess.map(roughness_from_phong_exponent)),
    }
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
    let roughness = roughness(path, material)?.unwrap_or(DEFAULT_ROUGHNESS);
    let scatter = match material.unknown_param.get("vnm_scatter") {
        Some(value) => unit_value(path, material, "vnm_scatter", value)?,
        None => DEFAULT_SCATTER,
    };
    Ok(Medium {
        name,
        mesh: Mesh::default(),
        sigma_t,
        ior: material.optical_density.unwrap_or(DEFAULT_IOR),
        roughness,
        scatter,
        is_void,
    })
}
