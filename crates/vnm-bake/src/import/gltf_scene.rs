//! glTF 2.0 import: node transforms, KHR_materials_volume, KHR_materials_ior, `extras.vnm`.

use std::collections::HashMap;
use std::path::Path;

use glam::{DMat4, DVec3, Vec3};
use serde::Deserialize;

use super::file_name::scene_from_file;
use crate::error::{BakeError, Result};
use crate::mesh::Mesh;
use crate::scene::{Medium, Scene, DEFAULT_IOR, DEFAULT_ROUGHNESS};

/// `extras.vnm` on a material: overrides of what the glTF extensions say.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct VnmExtras {
    sigma_t: Option<[f32; 3]>,
    #[serde(rename = "void")]
    is_void: Option<bool>,
    ior: Option<f32>,
    roughness: Option<f32>,
}

#[derive(Debug, Default, Deserialize)]
struct Extras {
    vnm: Option<VnmExtras>,
}

pub(super) fn load(path: &Path) -> Result<Scene> {
    let (document, buffers, _images) =
        gltf::import(path).map_err(|e| BakeError::scene(path, format!("cannot read glTF: {e}")))?;
    let scene = document
        .default_scene()
        .or_else(|| document.scenes().next())
        .ok_or_else(|| BakeError::scene(path, "the glTF file has no scene"))?;

    let mut media: Vec<Medium> = Vec::new();
    let mut medium_of_material: HashMap<Option<usize>, usize> = HashMap::new();
    let mut warnings = Vec::new();
    let mut stack: Vec<(gltf::Node, DMat4)> = scene.nodes().map(|n| (n, DMat4::IDENTITY)).collect();
    stack.reverse();
    while let Some((node, parent)) = stack.pop() {
        let local = DMat4::from_cols_array_2d(&node.transform().matrix().map(|c| c.map(f64::from)));
        let world_from_local = parent * local;
        if let Some(mesh) = node.mesh() {
            for primitive in mesh.primitives() {
                if primitive.mode() != gltf::mesh::Mode::Triangles {
                    warnings.push(format!(
                        "mesh \"{}\": skipped a primitive in {:?} mode (only triangles bound media)",
                        mesh.name().unwrap_or("unnamed"),
                        primitive.mode()
                    ));
                    continue;
                }
                let part = read_primitive(path, &primitive, &buffers, world_from_local)?;
                let material = primitive.material();
                let key = material.index();
                let index = match medium_of_material.get(&key) {
                    Some(i) => *i,
                    None => {
                        media.push(medium_from_material(path, &material, media.len())?);
                        medium_of_material.insert(key, media.len() - 1);
                        media.len() - 1
                    }
                };
                media[index].mesh.append(&part);
            }
        }
        for child in node.children().collect::<Vec<_>>().into_iter().rev() {
            stack.push((child, world_from_local));
        }
    }
    Ok(scene_from_file(path, media, warnings))
}

fn read_primitive(
    path: &Path,
    primitive: &gltf::Primitive,
    buffers: &[gltf::buffer::Data],
    world_from_local: DMat4,
) -> Result<Mesh> {
    let reader = primitive.reader(|b| buffers.get(b.index()).map(|d| &d.0[..]));
    let positions: Vec<DVec3> = reader
        .read_positions()
        .ok_or_else(|| BakeError::scene(path, "a mesh primitive has no POSITION attribute"))?
        .map(|p| world_from_local.transform_point3(Vec3::from(p).as_dvec3()))
        .collect();
    let normal_from_local = glam::DMat3::from_mat4(world_from_local)
        .inverse()
        .transpose();
    let normals: Vec<Vec3> = match reader.read_normals() {
        Some(iter) => iter
            .map(|n| {
                let n = normal_from_local * Vec3::from(n).as_dvec3();
                if n.length_squared() > 0.0 && n.is_finite() {
                    n.normalize().as_vec3()
                } else {
                    Vec3::Y
                }
            })
            .collect(),
        None => Vec::new(),
    };
    let indices: Vec<u32> = match reader.read_indices() {
        Some(i) => i.into_u32().collect(),
        None => (0..positions.len() as u32).collect(),
    };
    if indices.len() % 3 != 0 {
        return Err(BakeError::scene(
            path,
            format!(
                "a primitive has {} indices, not a multiple of 3",
                indices.len()
            ),
        ));
    }
    let flip = world_from_local.determinant() < 0.0;
    let triangles = indices
        .chunks_exact(3)
        .map(|t| {
            if flip {
                [t[0], t[2], t[1]]
            } else {
                [t[0], t[1], t[2]]
            }
        })
        .collect();
    let mesh = Mesh {
        positions,
        normals,
        triangles,
    };
    // glTF 2.0: "When normals are not specified, client implementations MUST calculate flat
    // normals."
    if mesh.normals.len() == mesh.positions.len() {
        Ok(mesh)
    } else {
        Ok(crate::normals::flat_normals(&mesh))
    }
}

fn medium_from_material(path: &Path, material: &gltf::Material, ordinal: usize) -> Result<Medium> {
    let name = material
        .name()
        .map(str::to_owned)
        .unwrap_or_else(|| format!("medium{ordinal}"));
    let extras: Extras = match material.extras() {
        Some(raw) => serde_json::from_str(raw.get())
            .map_err(|e| BakeError::scene(path, format!("material \"{name}\": extras.vnm: {e}")))?,
        None => Extras::default(),
    };
    let vnm = extras.vnm.unwrap_or_default();
    let sigma_t = match (vnm.sigma_t, material.volume()) {
        (Some(s), _) => s,
        (None, Some(volume)) => {
            sigma_t_from_attenuation(volume.attenuation_color(), volume.attenuation_distance())
                .map_err(|m| BakeError::scene(path, format!("material \"{name}\": {m}")))?
        }
        (None, None) => [0.0; 3],
    };
    // A primitive without a material gets glTF's default material, whose roughness (1) is
    // meant for opaque surfaces; a translucent medium without a word gets vnm's default.
    let roughness = match (vnm.roughness, material.index()) {
        (Some(r), _) => r,
        (None, Some(_)) => material.pbr_metallic_roughness().roughness_factor(),
        (None, None) => DEFAULT_ROUGHNESS,
    };
    Ok(Medium {
        name,
        mesh: Mesh::default(),
        sigma_t,
        ior: vnm.ior.or(material.ior()).unwrap_or(DEFAULT_IOR),
        roughness,
        is_void: vnm.is_void.unwrap_or(false),
    })
}

/// `sigma_t = -ln(attenuationColor) / attenuationDistance` per channel (KHR_materials_volume).
fn sigma_t_from_attenuation(
    color: [f32; 3],
    distance: f32,
) -> std::result::Result<[f32; 3], String> {
    if distance.is_nan() || distance <= 0.0 {
        return Err(format!(
            "KHR_materials_volume.attenuationDistance {distance} must be > 0"
        ));
    }
    let mut out = [0.0; 3];
    for (o, c) in out.iter_mut().zip(color) {
        if !(c > 0.0 && c <= 1.0) {
            return Err(format!(
                "KHR_materials_volume.attenuationColor component {c} must be in (0, 1]"
            ));
        }
        *o = if distance.is_infinite() {
            0.0
        } else {
            -(c as f64).ln() as f32 / distance
        };
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::sigma_t_from_attenuation;

    #[test]
    fn attenuation_maps_to_sigma_t() {
        let s = sigma_t_from_attenuation([0.5, 1.0, (-2.0f32).exp()], 2.0).unwrap();
        assert!((s[0] - std::f32::consts::LN_2 / 2.0).abs() < 1e-6);
        assert_eq!(s[1], 0.0);
        assert!((s[2] - 1.0).abs() < 1e-6);
        assert_eq!(
            sigma_t_from_attenuation([0.5; 3], f32::INFINITY).unwrap(),
            [0.0; 3]
        );
        assert!(sigma_t_from_attenuation([0.0, 1.0, 1.0], 1.0).is_err());
        assert!(sigma_t_from_attenuation([0.5; 3], 0.0).is_err());
    }
}
