//! The binary glTF 2.0 writer: one node holding one mesh with a primitive per medium, each
//! material with `KHR_materials_volume`, `KHR_materials_ior`, `KHR_materials_transmission` and
//! `extras.vnm`.

use std::collections::BTreeMap;

use anyhow::{Context, Result};
use gltf_json as json;
use json::validation::{Checked::Valid, USize64};
use vnm_bake::Mesh;

use super::{Medium, Optics, Scene};

/// Extensions every generated file uses.
const EXTENSIONS_USED: [&str; 3] = [
    "KHR_materials_ior",
    "KHR_materials_transmission",
    "KHR_materials_volume",
];

/// Encodes a scene as a binary glTF file: one node holding one mesh with a primitive per medium,
/// in painter's order.
pub(super) fn encode_glb(scene: &Scene) -> Result<Vec<u8>> {
    let mut root = json::Root {
        asset: json::Asset {
            generator: Some("vnm xtask assets".to_owned()),
            ..Default::default()
        },
        extensions_used: EXTENSIONS_USED.map(str::to_owned).to_vec(),
        ..Default::default()
    };
    let buffer = root.push(json::Buffer {
        byte_length: USize64(0),
        name: None,
        uri: None,
        extensions: None,
        extras: None,
    });
    let mut bin = Vec::new();
    let mut primitives = Vec::new();
    for medium in &scene.media {
        let material = root.push(material(medium)?);
        let primitive = primitive(&mut root, &mut bin, buffer, &medium.mesh, material)
            .with_context(|| format!("{}: medium {}", scene.name, medium.name))?;
        primitives.push(primitive);
    }
    root.buffers[buffer.value()].byte_length = USize64(bin.len() as u64);
    let mesh = root.push(json::Mesh {
        name: Some(scene.object_name.to_owned()),
        primitives,
        weights: None,
        extensions: None,
        extras: None,
    });
    let node = root.push(json::Node {
        name: Some(scene.object_name.to_owned()),
        mesh: Some(mesh),
        ..Default::default()
    });
    let scene_index = root.push(json::Scene {
        name: Some(scene.name.to_owned()),
        nodes: vec![node],
        extensions: None,
        extras: None,
    });
    root.scene = Some(scene_index);
    let json_bytes = json::serialize::to_vec(&root).context("serialising glTF JSON")?;
    glb_container(&json_bytes, &bin)
}

/// The glTF material of a medium.
// The extension struct gains fields with gltf-json features that other crates may enable.
#[allow(clippy::needless_update)]
fn material(medium: &Medium) -> Result<json::Material> {
    use json::extensions::material as ext;
    let (ior, volume, vnm) = match medium.optics {
        Optics::Solid {
            sigma_t,
            scatter,
            ior,
            attenuation_distance,
            thickness,
        } => {
            let volume = ext::Volume {
                thickness_factor: ext::ThicknessFactor(thickness as f32),
                attenuation_distance: ext::AttenuationDistance(attenuation_distance as f32),
                attenuation_color: ext::AttenuationColor(
                    sigma_t.map(|s| (-s * attenuation_distance).exp() as f32),
                ),
                ..Default::default()
            };
            (
                ior,
                Some(volume),
                serde_json::json!({ "sigma_t": sigma_t, "scatter": scatter }),
            )
        }
        Optics::Void => (1.0, None, serde_json::json!({ "void": true })),
    };
    let extras = serde_json::to_string(&serde_json::json!({ "vnm": vnm }))?;
    Ok(json::Material {
        name: Some(medium.name.to_owned()),
        pbr_metallic_roughness: json::material::PbrMetallicRoughness {
            base_color_factor: json::material::PbrBaseColorFactor(medium.look.base_color),
            metallic_factor: json::material::StrengthFactor(0.0),
            roughness_factor: json::material::StrengthFactor(medium.look.roughness),
            ..Default::default()
        },
        extensions: Some(ext::Material {
            transmission: Some(ext::Transmission {
                transmission_factor: ext::TransmissionFactor(medium.look.transmission),
                ..Default::default()
            }),
            volume,
            ior: Some(ext::Ior {
                ior: ext::IndexOfRefraction(ior as f32),
                ..Default::default()
            }),
            ..Default::default()
        }),
        extras: Some(json::extras::RawValue::from_string(extras)?),
        ..Default::default()
    })
}

/// Appends a mesh's indices, positions and normals (as `f32`) to `bin` and returns its
/// primitive; fails on a mesh without a vertex.
fn primitive(
    root: &mut json::Root,
    bin: &mut Vec<u8>,
    buffer: json::Index<json::Buffer>,
    mesh: &Mesh,
    material: json::Index<json::Material>,
) -> Result<json::mesh::Primitive> {
    use json::accessor::{ComponentType, Type};
    use json::buffer::Target;
    let (min, max) = mesh.bounds().context("the mesh has no vertex")?;
    let (min, max) = (min.as_vec3().to_array(), max.as_vec3().to_array());
    let vertices = mesh.positions.len();
    let indices: Vec<u32> = mesh.triangles.iter().flatten().copied().collect();
    type Bounds = Option<([f32; 3], [f32; 3])>;
    let mut accessor = |bytes: Vec<u8>, count: usize, component, type_, target, bounds: Bounds| {
        let view = root.push(json::buffer::View {
            buffer,
            byte_length: USize64(bytes.len() as u64),
            byte_offset: Some(USize64(bin.len() as u64)),
            byte_stride: None,
            name: None,
            target: Some(Valid(target)),
            extensions: None,
            extras: None,
        });
        bin.extend_from_slice(&bytes);
        let (min, max) = bounds.unzip();
        root.push(json::Accessor {
            buffer_view: Some(view),
            byte_offset: None,
            count: USize64(count as u64),
            component_type: Valid(json::accessor::GenericComponentType(component)),
            extensions: None,
            extras: None,
            type_: Valid(type_),
            min: min.map(|v| serde_json::json!(v)),
            max: max.map(|v| serde_json::json!(v)),
            name: None,
            normalized: false,
            sparse: None,
        })
    };
    let index_accessor = accessor(
        le_bytes(indices.iter().map(|i| i.to_le_bytes())),
        indices.len(),
        ComponentType::U32,
        Type::Scalar,
        Target::ElementArrayBuffer,
        None,
    );
    let position_accessor = accessor(
        le_bytes(
            mesh.positions
                .iter()
                .flat_map(|p| p.as_vec3().to_array())
                .map(f32::to_le_bytes),
        ),
        vertices,
        ComponentType::F32,
        Type::Vec3,
        Target::ArrayBuffer,
        Some((min, max)),
    );
    let normal_accessor = accessor(
        le_bytes(
            mesh.normals
                .iter()
                .flat_map(|n| n.to_array())
                .map(f32::to_le_bytes),
        ),
        vertices,
        ComponentType::F32,
        Type::Vec3,
        Target::ArrayBuffer,
        None,
    );
    Ok(json::mesh::Primitive {
        attributes: BTreeMap::from([
            (Valid(json::mesh::Semantic::Positions), position_accessor),
            (Valid(json::mesh::Semantic::Normals), normal_accessor),
        ]),
        extensions: None,
        extras: None,
        indices: Some(index_accessor),
        material: Some(material),
        mode: Valid(json::mesh::Mode::Triangles),
        targets: None,
    })
}

/// Concatenates little-endian 4-byte words.
fn le_bytes(words: impl Iterator<Item = [u8; 4]>) -> Vec<u8> {
    words.flatten().collect()
}

/// Wraps JSON and binary data in a GLB container: 12-byte header, JSON chunk padded with
/// spaces, BIN chunk padded with zeros, both to 4-byte multiples.
fn glb_container(json: &[u8], bin: &[u8]) -> Result<Vec<u8>> {
    let json_length = json.len().next_multiple_of(4);
    let bin_length = bin.len().next_multiple_of(4);
    let total = u32::try_from(12 + 8 + json_length + 8 + bin_length)
        .context("the GLB file would exceed 4 GiB")?;
    let mut out = Vec::with_capacity(total as usize);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&total.to_le_bytes());
    for (kind, data, padded, pad) in [
        (b"JSON", json, json_length, b' '),
        (b"BIN\0", bin, bin_length, 0),
    ] {
        out.extend_from_slice(&(padded as u32).to_le_bytes());
        out.extend_from_slice(kind);
        out.extend_from_slice(data);
        out.resize(out.len() + padded - data.len(), pad);
    }
    Ok(out)
}

#[cfg(test)]
pub(super) mod tests {
    use std::path::Path;

    use super::*;
    use crate::assets::{check, scenes};

    /// What `gltf::import` returns.
    type Imported = (
        gltf::Document,
        Vec<gltf::buffer::Data>,
        Vec<gltf::image::Data>,
    );

    /// Checks a GLB, as the `gltf` crate imports it, against the scene it was made from: the
    /// meshes bit for bit, and the material encoding that only ordinary viewers read.
    pub(in crate::assets) fn check_import(scene: &Scene, imported: Imported) {
        let (document, buffers, _) = imported;
        let primitives: Vec<_> = document.meshes().flat_map(|m| m.primitives()).collect();
        assert_eq!(primitives.len(), scene.media.len(), "{}", scene.name);
        for (primitive, medium) in primitives.iter().zip(&scene.media) {
            let material = primitive.material();
            assert_eq!(material.name(), Some(medium.name));
            let reader = primitive.reader(|b| Some(&buffers[b.index()]));
            let indices: Vec<u32> = reader.read_indices().expect("indices").into_u32().collect();
            let imported = Mesh {
                positions: reader
                    .read_positions()
                    .expect("positions")
                    .map(|p| p.map(f64::from).into())
                    .collect(),
                normals: reader
                    .read_normals()
                    .expect("normals")
                    .map(Into::into)
                    .collect(),
                triangles: indices.chunks(3).map(|t| [t[0], t[1], t[2]]).collect(),
            };
            assert_eq!(imported, medium.mesh, "{}", medium.name);
            let extras: serde_json::Value =
                serde_json::from_str(material.extras().as_ref().expect("extras").get())
                    .expect("extras JSON");
            match medium.optics {
                Optics::Solid {
                    sigma_t,
                    ior,
                    scatter,
                    ..
                } => {
                    assert_eq!(extras["vnm"]["scatter"].as_f64(), Some(scatter));
                    let volume = material.volume().expect("KHR_materials_volume");
                    let color = volume.attenuation_color();
                    let distance = volume.attenuation_distance();
                    for c in 0..3 {
                        let read = -f64::from(color[c]).ln() / f64::from(distance);
                        let error = (read - sigma_t[c]).abs() / sigma_t[c];
                        assert!(
                            error < 1e-4,
                            "{}: sigma_t {read} vs {}",
                            medium.name,
                            sigma_t[c]
                        );
                        assert_eq!(extras["vnm"]["sigma_t"][c].as_f64(), Some(sigma_t[c]));
                    }
                    assert_eq!(material.ior(), Some(ior as f32));
                }
                Optics::Void => {
                    assert!(material.volume().is_none());
                    assert_eq!(extras["vnm"]["void"], serde_json::json!(true));
                }
            }
        }
        let used: Vec<&str> = document.extensions_used().collect();
        assert_eq!(used, EXTENSIONS_USED);
    }

    /// Loads a written GLB with the renderer's importer (`vnm_bake::load_scene`) and checks that
    /// it reads exactly the scene that was checked before writing, and that it passes the checks.
    pub(in crate::assets) fn check_load_scene(scene: &Scene, path: &Path) {
        let loaded = vnm_bake::load_scene(path).unwrap_or_else(|e| panic!("{e}"));
        assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
        let expected = check::bake_scene(scene).media;
        let mut read = loaded.media.clone();
        assert_eq!(read.len(), expected.len(), "{}", scene.name);
        for (got, want) in read.iter_mut().zip(&expected) {
            // The importer renormalises each normal, which may move it by an ulp.
            let normals = &mut got.mesh.normals;
            assert_eq!(normals.len(), want.mesh.normals.len(), "{}", got.name);
            for (n, m) in normals.iter_mut().zip(&want.mesh.normals) {
                assert!(n.abs_diff_eq(*m, 1e-6), "{}: normal {n} vs {m}", got.name);
                *n = *m;
            }
        }
        assert_eq!(read, expected, "{}", scene.name);
        check::check_scene(loaded, path).unwrap_or_else(|e| panic!("{e:#}"));
    }

    #[test]
    fn glb_round_trips_through_the_gltf_crate_deterministically() {
        for scene in scenes() {
            let bytes = encode_glb(&scene).expect("encode");
            assert_eq!(bytes.len() % 4, 0);
            assert_eq!(bytes, encode_glb(&scene).expect("encode again"));
            check_import(&scene, gltf::import_slice(&bytes).expect("gltf import"));
        }
    }

    #[test]
    fn vnm_bake_loads_what_was_checked() {
        let dir = std::env::temp_dir().join(format!("vnm-xtask-assets-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temporary folder");
        for scene in scenes() {
            let path = dir.join(scene.file_name);
            std::fs::write(&path, encode_glb(&scene).expect("encode")).expect("write");
            check_load_scene(&scene, &path);
        }
        std::fs::remove_dir_all(&dir).expect("remove the temporary folder");
    }
}
