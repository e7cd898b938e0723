//! glTF 2.0 import: node transforms, KHR_materials_volume, KHR_materials_ior,
//! KHR_materials_transmission, `extras.vnm`, and the opaque surfaces around the media.
//!
//! Each triangle primitive of the default scene (else the first) is, by its material:
//! - **a medium** (translucent, baked) when the material has `KHR_materials_transmission` or
//!   `KHR_materials_volume` (whatever their factors) or an `extras.vnm` object, or when the
//!   primitive has no material at all: a bare mesh is what `vnm bake mesh.glb` is for. The
//!   primitives of one material form one medium, named after the material.
//! - **opaque** otherwise (a plain metallic-roughness material): one [`OpaqueSurface`] per
//!   (node, material), named after the node, else its mesh, else the material, else `opaqueN`
//!   (made unique); base colour is `baseColorFactor` (rgb, linear), then `metallicFactor` and
//!   `roughnessFactor`. What such a material holds that vnm does not model (textures, emission,
//!   `alphaMode` BLEND or MASK, `KHR_materials_ior`, extensions not read) is named in one warning
//!   per material, with what was used instead.
//!
//! A medium's `scatter` (how light leaves it: 1 the VNM term's diffuse translucency, 0 seen
//! through; DESIGN §9):
//! - `1 - transmissionFactor` when the material has `KHR_materials_transmission` (the factor
//!   defaults to 0, so the extension without it gives 1, and must be in [0, 1]); a
//!   `transmissionTexture` is not read, only the factor is used (a warning says so);
//! - [`DEFAULT_SCATTER`] without it (`KHR_materials_volume` alone, `extras.vnm` alone, no
//!   material);
//! - `KHR_materials_diffuse_transmission` leaves it as the above gives it: diffuse transmission
//!   is the VNM term's own kind of light, and its spec mixes it into the `1 - transmission`
//!   share too;
//! - `extras.vnm.scatter` (a number) overrides all of these;
//! - a void medium's is [`DEFAULT_SCATTER`] whatever it says (empty space is never a surface).
//!
//! Node transforms apply to both, and to the lights of KHR_lights_punctual: each node with a
//! light gives one [`SceneLight`], in node order, named after the light, else the node, else
//! `light N`; a directional light shines towards the node's -Z (`towards` is its +Z), a spot
//! along its -Z, the cone angles turned from radians to degrees. Images are not loaded (no
//! texture is read), so a missing image file is no error.

use std::collections::{HashMap, HashSet};
use std::path::Path;
use std::sync::Arc;

use glam::{DMat4, DVec3, Vec3};
use serde::Deserialize;

use super::file_name::{scene_from_file, unique_name};
use super::textures::{gltf_wrap, read_gltf_image};
use crate::error::{BakeError, Result};
use crate::mesh::Mesh;
use crate::scene::{
    default_camera_name, default_light_name, LightKind, Medium, OpaqueMaterial, OpaqueSurface,
    Scene, SceneCamera, SceneLight, SurfaceTexture, TextureImage, DEFAULT_IOR, DEFAULT_ROUGHNESS,
    DEFAULT_SCATTER,
};

/// `extras.vnm` on a material: overrides of what the glTF extensions say.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct VnmExtras {
    sigma_t: Option<[f32; 3]>,
    #[serde(rename = "void")]
    is_void: Option<bool>,
    ior: Option<f32>,
    roughness: Option<f32>,
    scatter: Option<f32>,
}

pub(super) fn load(path: &Path) -> Result<Scene> {
    let cannot = |e: gltf::Error| BakeError::scene(path, format!("cannot read glTF: {e}"));
    let gltf::Gltf { document, blob } = gltf::Gltf::open(path).map_err(cannot)?;
    let buffers = gltf::import_buffers(&document, path.parent(), blob).map_err(cannot)?;
    let scene = document
        .default_scene()
        .or_else(|| document.scenes().next())
        .ok_or_else(|| BakeError::scene(path, "the glTF file has no scene"))?;

    let mut media: Vec<Medium> = Vec::new();
    let mut medium_of_material: HashMap<Option<usize>, usize> = HashMap::new();
    let mut opaque: Vec<OpaqueSurface> = Vec::new();
    let mut opaque_of: HashMap<(usize, usize), usize> = HashMap::new();
    let mut warned: HashSet<usize> = HashSet::new();
    let mut images: HashMap<usize, Option<Arc<TextureImage>>> = HashMap::new();
    let mut warnings = Vec::new();
    let mut lights: Vec<SceneLight> = Vec::new();
    let mut cameras: Vec<SceneCamera> = Vec::new();
    let mut stack: Vec<(gltf::Node, DMat4)> = scene.nodes().map(|n| (n, DMat4::IDENTITY)).collect();
    stack.reverse();
    while let Some((node, parent)) = stack.pop() {
        let local = DMat4::from_cols_array_2d(&node.transform().matrix().map(|c| c.map(f64::from)));
        let world_from_local = parent * local;
        if let Some(light) = node.light() {
            lights.push(scene_light(&node, &light, world_from_local, lights.len()));
        }
        if let Some(camera) = node.camera() {
            match scene_camera(&node, &camera, world_from_local, cameras.len()) {
                Some(c) => cameras.push(c),
                None => warnings.push(format!(
                    "camera \"{}\": orthographic cameras are not modelled, skipped",
                    camera.name().or(node.name()).unwrap_or("unnamed")
                )),
            }
        }
        if let Some(mesh) = node.mesh() {
            for primitive in mesh.primitives() {
                if primitive.mode() != gltf::mesh::Mode::Triangles {
                    warnings.push(format!(
                        "mesh \"{}\": skipped a primitive in {:?} mode (only triangles are read)",
                        mesh.name().unwrap_or("unnamed"),
                        primitive.mode()
                    ));
                    continue;
                }
                let material = primitive.material();
                let uv_set = material
                    .pbr_metallic_roughness()
                    .base_color_texture()
                    .map(|info| base_color_uv_set(&info));
                let (part, uvs) =
                    read_primitive(path, &primitive, &buffers, world_from_local, uv_set)?;
                let uvs = uvs.map(|uvs| transformed_uvs(uvs, &material));
                let vnm = vnm_extras(path, &material)?;
                let opaque_index = material.index().filter(|_| {
                    vnm.is_none()
                        && material.transmission().is_none()
                        && material.volume().is_none()
                });
                let Some(material_index) = opaque_index else {
                    let key = material.index();
                    let index = match medium_of_material.get(&key) {
                        Some(i) => *i,
                        None => {
                            let medium = medium_from_material(
                                path,
                                &material,
                                vnm,
                                media.len(),
                                &mut warnings,
                            )?;
                            media.push(medium);
                            medium_of_material.insert(key, media.len() - 1);
                            media.len() - 1
                        }
                    };
                    media[index].mesh.append(&part);
                    continue;
                };
                let key = (node.index(), material_index);
                if let Some(i) = opaque_of.get(&key) {
                    opaque[*i].append(&part, uvs.as_deref());
                    continue;
                }
                let texture =
                    base_color_texture(path, &material, &buffers, &mut images, &mut warnings);
                if warned.insert(material_index) {
                    warnings.extend(unmodelled(&material));
                }
                let texture = texture.map(|image| {
                    if uvs.is_none() {
                        warnings.push(format!(
                            "{}: a primitive has no TEXCOORD_{} for its baseColorTexture, \
                             texel (0, 0) was used",
                            material_label(&material),
                            uv_set.unwrap_or(0)
                        ));
                    }
                    SurfaceTexture {
                        image,
                        uvs: uvs
                            .clone()
                            .unwrap_or_else(|| vec![[0.0; 2]; part.positions.len()]),
                    }
                });
                let name = [node.name(), mesh.name(), material.name()]
                    .into_iter()
                    .flatten()
                    .find(|n| !n.is_empty())
                    .map_or_else(|| format!("opaque{}", opaque.len()), str::to_owned);
                let name = unique_name(&name, material.name(), &opaque);
                let pbr = material.pbr_metallic_roughness();
                let [r, g, b, _] = pbr.base_color_factor();
                opaque.push(OpaqueSurface {
                    name,
                    mesh: part,
                    material: OpaqueMaterial {
                        base_color: [r, g, b],
                        metallic: pbr.metallic_factor(),
                        roughness: pbr.roughness_factor(),
                    },
                    texture,
                });
                opaque_of.insert(key, opaque.len() - 1);
            }
        }
        for child in node.children().collect::<Vec<_>>().into_iter().rev() {
            stack.push((child, world_from_local));
        }
    }
    let mut scene = scene_from_file(path, media, warnings);
    scene.opaque = opaque;
    scene.lights = lights;
    scene.cameras = cameras;
    Ok(scene)
}

/// The perspective `camera` of `node`, placed by `world_from_local` (it looks along the node's
/// -Z with +Y up); `None` for an orthographic one. `ordinal` is its index among the scene's
/// cameras (for the name of an unnamed camera on an unnamed node).
fn scene_camera(
    node: &gltf::Node,
    camera: &gltf::Camera,
    world_from_local: DMat4,
    ordinal: usize,
) -> Option<SceneCamera> {
    let gltf::camera::Projection::Perspective(p) = camera.projection() else {
        return None;
    };
    let direction = |v: glam::DVec3| {
        world_from_local
            .transform_vector3(v)
            .normalize_or_zero()
            .as_vec3()
            .to_array()
    };
    let name = [camera.name(), node.name()]
        .into_iter()
        .flatten()
        .find(|n| !n.is_empty())
        .map_or_else(|| default_camera_name(ordinal), str::to_owned);
    Some(SceneCamera {
        name,
        position: world_from_local
            .transform_point3(glam::DVec3::ZERO)
            .as_vec3()
            .to_array(),
        forward: direction(-glam::DVec3::Z),
        up: direction(glam::DVec3::Y),
        yfov_deg: p.yfov().to_degrees(),
    })
}

/// The KHR_lights_punctual `light` of `node`, placed by `world_from_local`; `ordinal` is its
/// index among the scene's lights (for the name of an unnamed light on an unnamed node).
/// Checked later, with the rest of the scene ([`SceneLight::validate`]).
fn scene_light(
    node: &gltf::Node,
    light: &gltf::khr_lights_punctual::Light,
    world_from_local: DMat4,
    ordinal: usize,
) -> SceneLight {
    let point = |p: DVec3| world_from_local.transform_point3(p).as_vec3().to_array();
    let direction = |d: DVec3| {
        let v = world_from_local.transform_vector3(d);
        // Scaled to unit length in f64 here (a node may be scaled); zero stays zero, and is
        // refused by the scene's validation.
        let v = if v.length_squared() > 0.0 {
            v.normalize()
        } else {
            v
        };
        v.as_vec3().to_array()
    };
    let kind = match light.kind() {
        gltf::khr_lights_punctual::Kind::Directional => LightKind::Directional {
            towards: direction(DVec3::Z),
        },
        gltf::khr_lights_punctual::Kind::Point => LightKind::Point {
            position: point(DVec3::ZERO),
        },
        gltf::khr_lights_punctual::Kind::Spot {
            inner_cone_angle,
            outer_cone_angle,
        } => LightKind::Spot {
            position: point(DVec3::ZERO),
            axis: direction(DVec3::NEG_Z),
            inner_deg: inner_cone_angle.to_degrees(),
            outer_deg: outer_cone_angle.to_degrees(),
        },
    };
    let name = [light.name(), node.name()]
        .into_iter()
        .flatten()
        .find(|n| !n.is_empty())
        .map_or_else(|| default_light_name(ordinal), str::to_owned);
    SceneLight {
        name,
        kind,
        color: light.color(),
        intensity: light.intensity(),
        range: light.range(),
    }
}

/// The material's `extras.vnm` object, if it has one (other extras are the application's and
/// are ignored).
fn vnm_extras(path: &Path, material: &gltf::Material) -> Result<Option<VnmExtras>> {
    let Some(raw) = material.extras() else {
        return Ok(None);
    };
    let bad = |e: serde_json::Error| {
        BakeError::scene(
            path,
            format!("{}: extras.vnm: {e}", material_label(material)),
        )
    };
    let extras: serde_json::Value = serde_json::from_str(raw.get()).map_err(bad)?;
    match extras.get("vnm") {
        Some(vnm) => Ok(Some(VnmExtras::deserialize(vnm).map_err(bad)?)),
        None => Ok(None),
    }
}

/// `material "name"`, or `material N` for an unnamed one.
fn material_label(material: &gltf::Material) -> String {
    match (material.name(), material.index()) {
        (Some(name), _) => format!("material \"{name}\""),
        (None, Some(i)) => format!("material {i}"),
        (None, None) => "the default material".to_owned(),
    }
}

/// What an opaque material holds that vnm does not model, with what was used instead: one
/// warning naming the material, or none.
fn unmodelled(material: &gltf::Material) -> Option<String> {
    let pbr = material.pbr_metallic_roughness();
    let mut notes = Vec::new();
    if pbr.metallic_roughness_texture().is_some() {
        notes.push(
            "metallicRoughnessTexture not read, metallicFactor and roughnessFactor were used"
                .to_owned(),
        );
    }
    if material.normal_texture().is_some() {
        notes.push("normalTexture not read, the mesh's normals were used".to_owned());
    }
    if material.occlusion_texture().is_some() {
        notes.push("occlusionTexture not read, no ambient occlusion".to_owned());
    }
    if material.emissive_factor() != [0.0; 3] || material.emissive_texture().is_some() {
        notes.push("emission not modelled, drawn without it".to_owned());
    }
    let alpha = match material.alpha_mode() {
        gltf::material::AlphaMode::Opaque => None,
        gltf::material::AlphaMode::Blend => Some("BLEND"),
        gltf::material::AlphaMode::Mask => Some("MASK"),
    };
    if let Some(mode) = alpha {
        notes.push(format!("alphaMode {mode} not modelled, drawn opaque"));
    }
    if material.ior().is_some_and(|ior| ior != DEFAULT_IOR) {
        notes.push(
            "KHR_materials_ior not read for an opaque surface, its specular reflectance is 0.04"
                .to_owned(),
        );
    }
    if let Some(others) = material.extensions() {
        for name in others.keys() {
            notes.push(format!(
                "{name} not read, drawn with its metallic-roughness values"
            ));
        }
    }
    (!notes.is_empty()).then(|| {
        format!(
            "{} (opaque): {}",
            material_label(material),
            notes.join("; ")
        )
    })
}

/// The triangles of `primitive` placed by `world_from_local`, and with `uv_set` its texture
/// coordinates `TEXCOORD_<uv_set>` (`None` where it has none), per vertex of the mesh.
fn read_primitive(
    path: &Path,
    primitive: &gltf::Primitive,
    buffers: &[gltf::buffer::Data],
    world_from_local: DMat4,
    uv_set: Option<u32>,
) -> Result<(Mesh, Option<Vec<[f32; 2]>>)> {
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
    let uvs: Option<Vec<[f32; 2]>> = uv_set
        .and_then(|set| reader.read_tex_coords(set))
        .map(|c| c.into_f32().collect())
        .filter(|c: &Vec<[f32; 2]>| c.len() == positions.len());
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
        return Ok((mesh, uvs));
    }
    let (mesh, sources) = crate::normals::crease_normals_with_sources(&mesh, 0.0);
    let uvs = uvs.map(|uvs| sources.iter().map(|i| uvs[*i as usize]).collect());
    Ok((mesh, uvs))
}

/// `uvs` through the base-colour texture's `KHR_texture_transform`, if it has one (its spec:
/// scaled, then rotated, then offset).
fn transformed_uvs(uvs: Vec<[f32; 2]>, material: &gltf::Material) -> Vec<[f32; 2]> {
    let Some(t) = material
        .pbr_metallic_roughness()
        .base_color_texture()
        .and_then(|info| info.texture_transform())
    else {
        return uvs;
    };
    let ([ox, oy], [sx, sy]) = (t.offset(), t.scale());
    let (sin, cos) = t.rotation().sin_cos();
    uvs.into_iter()
        .map(|[u, v]| {
            let (u, v) = (u * sx, v * sy);
            [cos * u + sin * v + ox, -sin * u + cos * v + oy]
        })
        .collect()
}

/// The texture coordinate set a base-colour texture reads (`KHR_texture_transform` may name
/// another than the texture info's).
fn base_color_uv_set(info: &gltf::texture::Info) -> u32 {
    info.texture_transform()
        .and_then(|t| t.tex_coord())
        .unwrap_or_else(|| info.tex_coord())
}

/// The base-colour image of an opaque `material`, read once per glTF texture (`images`); `None`
/// without one, or with a warning when it cannot be read (the factor is used alone).
fn base_color_texture(
    path: &Path,
    material: &gltf::Material,
    buffers: &[gltf::buffer::Data],
    images: &mut HashMap<usize, Option<Arc<TextureImage>>>,
    warnings: &mut Vec<String>,
) -> Option<Arc<TextureImage>> {
    let info = material.pbr_metallic_roughness().base_color_texture()?;
    let texture = info.texture();
    let sampler = texture.sampler();
    let wrap = [gltf_wrap(sampler.wrap_s()), gltf_wrap(sampler.wrap_t())];
    let image = texture.source();
    images
        .entry(texture.index())
        .or_insert_with(|| match read_gltf_image(path, image, buffers, wrap) {
            Ok(image) => Some(Arc::new(image)),
            Err(e) => {
                warnings.push(format!(
                    "{} (opaque): baseColorTexture not read ({e}), its factor was used",
                    material_label(material)
                ));
                None
            }
        })
        .clone()
}

/// The medium of a translucent `material` (`ordinal`: its index among the media, for the name
/// of an unnamed one); what it holds that is not read is pushed onto `warnings`.
fn medium_from_material(
    path: &Path,
    material: &gltf::Material,
    vnm: Option<VnmExtras>,
    ordinal: usize,
    warnings: &mut Vec<String>,
) -> Result<Medium> {
    let name = material
        .name()
        .map(str::to_owned)
        .unwrap_or_else(|| format!("medium{ordinal}"));
    let vnm = vnm.unwrap_or_default();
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
    let is_void = vnm.is_void.unwrap_or(false);
    let scatter = match (vnm.scatter, material.transmission()) {
        // Empty space has no light of its own to leave.
        _ if is_void => DEFAULT_SCATTER,
        (Some(s), _) => s,
        (None, Some(transmission)) => {
            if transmission.transmission_texture().is_some() {
                warnings.push(format!(
                    "{}: KHR_materials_transmission.transmissionTexture not read, its \
                     transmissionFactor was used (scatter = 1 - transmissionFactor)",
                    material_label(material)
                ));
            }
            scatter_from_transmission(transmission.transmission_factor())
                .map_err(|m| BakeError::scene(path, format!("material \"{name}\": {m}")))?
        }
        (None, None) => DEFAULT_SCATTER,
    };
    Ok(Medium {
        name,
        mesh: Mesh::default(),
        sigma_t,
        ior: vnm.ior.or(material.ior()).unwrap_or(DEFAULT_IOR),
        roughness,
        scatter,
        is_void,
    })
}

/// `scatter = 1 - transmissionFactor` (KHR_materials_transmission): the light it transmits
/// specularly is the light seen through.
fn scatter_from_transmission(factor: f32) -> std::result::Result<f32, String> {
    if !(0.0..=1.0).contains(&factor) {
        return Err(format!(
            "KHR_materials_transmission.transmissionFactor {factor} must be in [0, 1]"
        ));
    }
    Ok(1.0 - factor)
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
    use super::{scatter_from_transmission, sigma_t_from_attenuation};

    #[test]
    fn transmission_maps_to_scatter() {
        assert_eq!(scatter_from_transmission(0.0), Ok(1.0));
        assert_eq!(scatter_from_transmission(1.0), Ok(0.0));
        assert!((scatter_from_transmission(0.8).unwrap() - 0.2).abs() < 1e-6);
        assert!(scatter_from_transmission(1.5).is_err());
        assert!(scatter_from_transmission(-0.1).is_err());
    }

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
