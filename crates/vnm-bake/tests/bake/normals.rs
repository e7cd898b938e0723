//! Files without normals shade as their format says: a glTF primitive without `NORMAL` flat
//! (glTF 2.0 spec), an OBJ without `vn` with crease-angle normals. Checked against the face
//! normals computed here from the loaded triangles, and the smooth case against the analytic
//! sphere normal.

use std::path::Path;

use glam::DVec3;
use vnm_bake::{load_scene, load_scene_with, ImportOptions, Mesh};

/// A box from -1 to 1: 8 shared corners, 12 outward triangles (1-based OBJ faces).
const BOX_FACES: [[u32; 3]; 12] = [
    [1, 3, 4],
    [1, 4, 2],
    [5, 6, 8],
    [5, 8, 7],
    [1, 2, 6],
    [1, 6, 5],
    [3, 7, 8],
    [3, 8, 4],
    [1, 5, 7],
    [1, 7, 3],
    [2, 4, 8],
    [2, 8, 6],
];

fn box_corner(i: u32) -> [f32; 3] {
    [i & 1, (i >> 1) & 1, (i >> 2) & 1].map(|b| if b == 1 { 1.0 } else { -1.0 })
}

fn write_box_obj(dir: &Path) -> std::path::PathBuf {
    let mut text = String::from("o box\n");
    for i in 0..8 {
        let [x, y, z] = box_corner(i);
        text.push_str(&format!("v {x} {y} {z}\n"));
    }
    for [a, b, c] in BOX_FACES {
        text.push_str(&format!("f {a} {b} {c}\n"));
    }
    let path = dir.join("box.obj");
    std::fs::write(&path, text).unwrap();
    path
}

/// The same box as a .gltf with an external .bin: POSITION and indices, no NORMAL.
fn write_box_gltf(dir: &Path) -> std::path::PathBuf {
    let mut bin: Vec<u8> = Vec::new();
    for i in 0..8 {
        for c in box_corner(i) {
            bin.extend_from_slice(&c.to_le_bytes());
        }
    }
    for t in BOX_FACES {
        for i in t {
            bin.extend_from_slice(&((i - 1) as u16).to_le_bytes());
        }
    }
    std::fs::write(dir.join("box.bin"), &bin).unwrap();
    let json = format!(
        r#"{{"asset": {{"version": "2.0"}},
  "buffers": [{{"uri": "box.bin", "byteLength": {len}}}],
  "bufferViews": [{{"buffer": 0, "byteOffset": 0, "byteLength": 96}},
                  {{"buffer": 0, "byteOffset": 96, "byteLength": 72}}],
  "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 8, "type": "VEC3",
                  "min": [-1, -1, -1], "max": [1, 1, 1]}},
                {{"bufferView": 1, "componentType": 5123, "count": 36, "type": "SCALAR"}}],
  "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}, "indices": 1}}]}}],
  "nodes": [{{"mesh": 0}}], "scenes": [{{"nodes": [0]}}], "scene": 0}}"#,
        len = bin.len()
    );
    let path = dir.join("box.gltf");
    std::fs::write(&path, json).unwrap();
    path
}

/// Largest angle (degrees) between a corner's shading normal and its triangle's face normal.
fn worst_corner_angle_deg(mesh: &Mesh) -> f64 {
    let mut worst = 0.0f64;
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
        let face = (b - a).cross(c - a).normalize();
        for i in t {
            let n = mesh.normals[*i as usize].as_dvec3();
            worst = worst.max(n.angle_between(face).to_degrees());
        }
    }
    worst
}

#[test]
fn a_box_without_normals_shades_flat_from_gltf_and_obj() {
    let dir = tempfile::tempdir().unwrap();
    for path in [write_box_gltf(dir.path()), write_box_obj(dir.path())] {
        let scene = load_scene(&path).unwrap();
        assert_eq!(scene.media.len(), 1, "{}", path.display());
        let mesh = &scene.media[0].mesh;
        assert_eq!(mesh.triangles.len(), 12);
        assert_eq!(mesh.normals.len(), mesh.positions.len());
        let worst = worst_corner_angle_deg(mesh);
        // Flat: every corner carries its face's normal (f32 rounding only).
        assert!(worst < 1e-3, "{}: {worst} degrees off flat", path.display());
    }
}

#[test]
fn obj_crease_angle_option_smooths_or_keeps_edges() {
    let dir = tempfile::tempdir().unwrap();
    let path = write_box_obj(dir.path());
    // Past 90 degrees the box's edges are smoothed: each corner normal is the box diagonal,
    // 54.7 degrees from every face.
    let smooth = load_scene_with(
        &path,
        &ImportOptions {
            crease_angle_deg: 100.0,
        },
    )
    .unwrap();
    let mesh = &smooth.media[0].mesh;
    for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
        let diagonal = p.normalize();
        assert!((n.as_dvec3() - diagonal).length() < 1e-5, "{p}: {n}");
    }
    let expected = (1.0f64 / 3.0f64.sqrt()).acos().to_degrees();
    assert!((worst_corner_angle_deg(mesh) - expected).abs() < 1e-3);
    // Out-of-range angles are refused.
    let bad = load_scene_with(
        &path,
        &ImportOptions {
            crease_angle_deg: -1.0,
        },
    );
    assert!(bad.unwrap_err().to_string().contains("crease angle"));
}

#[test]
fn a_tessellated_sphere_without_vn_shades_smooth() {
    // A UV sphere: neighbouring faces meet at a few degrees, far under the 40 degree crease.
    let (rings, segments) = (24u32, 48u32);
    let mut text = String::new();
    for r in 0..=rings {
        let theta = std::f64::consts::PI * r as f64 / rings as f64;
        for s in 0..segments {
            let phi = 2.0 * std::f64::consts::PI * s as f64 / segments as f64;
            // The poles exactly (each is one position repeated around the ring).
            let ring = if r == 0 || r == rings {
                0.0
            } else {
                theta.sin()
            };
            let p = DVec3::new(
                ring * phi.cos(),
                if r == rings { -1.0 } else { theta.cos() },
                ring * phi.sin(),
            );
            text.push_str(&format!("v {} {} {}\n", p.x, p.y, p.z));
        }
    }
    let id = |r: u32, s: u32| r * segments + s % segments + 1;
    for r in 0..rings {
        for s in 0..segments {
            let (a, b, c, d) = (id(r, s), id(r, s + 1), id(r + 1, s + 1), id(r + 1, s));
            if r > 0 {
                text.push_str(&format!("f {a} {b} {c}\n"));
            }
            if r + 1 < rings {
                text.push_str(&format!("f {a} {c} {d}\n"));
            }
        }
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sphere.obj");
    std::fs::write(&path, text).unwrap();
    let scene = load_scene(&path).unwrap();
    let mesh = &scene.media[0].mesh;
    // The shading normal is the analytic normal (the position) to within the tessellation.
    let worst = mesh
        .positions
        .iter()
        .zip(&mesh.normals)
        .map(|(p, n)| n.as_dvec3().angle_between(p.normalize()).to_degrees())
        .fold(0.0, f64::max);
    assert!(
        worst < 2.0,
        "smooth normals {worst} degrees from the sphere's"
    );
}
