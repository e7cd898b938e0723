//! Analytic test geometry, tiny scene files for the importer tests and bakes made once per test
//! binary, shared by the bake tests.
#![allow(dead_code, unreachable_pub, missing_docs)]

mod bake_once;
pub mod winding_truth;

use std::path::{Path, PathBuf};

// Each test binary uses some of the helpers.
#[allow(unused_imports)]
pub use bake_once::{bake_bundled, bake_once, bundled_path, bundled_scene};
use glam::DVec3;
#[allow(unused_imports)]
pub use vnm_bake::shapes::{cuboid, icosphere};
use vnm_bake::{BakeOptions, LutMethod, Medium, Mesh, Scene};

/// Bake options at `res` with `method` (the rest default).
pub fn options(res: u32, method: LutMethod) -> BakeOptions {
    BakeOptions {
        res,
        method,
        ..BakeOptions::default()
    }
}

pub fn medium(name: &str, mesh: Mesh, is_void: bool) -> Medium {
    Medium {
        name: name.into(),
        mesh,
        sigma_t: if is_void { [0.0; 3] } else { [1.0, 2.0, 3.0] },
        ior: 1.4,
        roughness: vnm_bake::DEFAULT_ROUGHNESS,
        scatter: vnm_bake::DEFAULT_SCATTER,
        is_void,
    }
}

pub fn scene(media: Vec<Medium>) -> Scene {
    Scene {
        name: "test".into(),
        media,
        warnings: Vec::new(),
        opaque: Vec::new(),
        lights: Vec::new(),
        cameras: Vec::new(),
    }
    .validate(std::path::Path::new("test-scene"))
    .expect("valid test scene")
}

/// A closed tetrahedron (positions then u16 indices) in a base64 data URI.
pub const TETRA_BUFFER: &str = "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAAAAAAAAAAAAIA/AAACAAEAAAABAAMAAAADAAIAAQACAAMA";

/// A glTF of one tetrahedron; `material` is the primitive's material JSON, or none.
pub fn tetra_gltf(material: Option<&str>) -> String {
    let (materials, reference) = match material {
        Some(m) => (format!(r#","materials":[{m}]"#), r#","material":0"#),
        None => (String::new(), ""),
    };
    format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"indices":1{reference}}}]}}],
"buffers":[{{"byteLength":72,"uri":"{TETRA_BUFFER}"}}],
"bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":48}},{{"buffer":0,"byteOffset":48,"byteLength":24}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[0,0,0],"max":[1,1,1]}},
{{"bufferView":1,"componentType":5123,"count":12,"type":"SCALAR"}}]{materials}}}"#
    )
}

/// Writes `text` to `dir/name`; returns the path.
pub fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// An OBJ tetrahedron (outward faces) of material `m` from `t.mtl`.
pub const TETRA_OBJ: &str =
    "mtllib t.mtl\no t\nusemtl m\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";

/// Length of segment `a -> b` inside the analytic sphere `(c, r)`.
pub fn chord_in_sphere(a: DVec3, b: DVec3, c: DVec3, r: f64) -> f64 {
    let len = a.distance(b);
    if len == 0.0 {
        return 0.0;
    }
    let d = (b - a) / len;
    let oc = a - c;
    let half_b = oc.dot(d);
    let disc = half_b * half_b - (oc.length_squared() - r * r);
    if disc <= 0.0 {
        return 0.0;
    }
    let s = disc.sqrt();
    let (t0, t1) = ((-half_b - s).max(0.0), (-half_b + s).min(len));
    (t1 - t0).max(0.0)
}

/// Length of segment `a -> b` inside the analytic box `[lo, hi]`.
pub fn chord_in_box(a: DVec3, b: DVec3, lo: DVec3, hi: DVec3) -> f64 {
    let len = a.distance(b);
    if len == 0.0 {
        return 0.0;
    }
    let d = (b - a) / len;
    let (mut t0, mut t1) = (0.0f64, len);
    for k in 0..3 {
        if d[k].abs() < 1e-300 {
            if a[k] < lo[k] || a[k] > hi[k] {
                return 0.0;
            }
            continue;
        }
        let (u, v) = ((lo[k] - a[k]) / d[k], (hi[k] - a[k]) / d[k]);
        t0 = t0.max(u.min(v));
        t1 = t1.min(u.max(v));
    }
    (t1 - t0).max(0.0)
}

/// Deterministic sample of pairs (i <= j) among `s` surface voxels.
pub fn sample_pairs(s: usize, count: usize) -> Vec<(usize, usize)> {
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    (0..count)
        .map(|_| {
            let (a, b) = ((next() % s as u64) as usize, (next() % s as u64) as usize);
            (a.min(b), a.max(b))
        })
        .collect()
}

/// Absolute errors in voxels between the LUT and `truth(a, b) -> per-channel lengths`.
pub fn lut_errors_voxels(
    bake: &vnm_bake::Bake,
    pairs: &[(usize, usize)],
    truth: impl Fn(DVec3, DVec3) -> Vec<f64>,
) -> Vec<Vec<f64>> {
    let c = bake.lut.channels;
    let mut errors = vec![Vec::new(); c];
    for &(i, j) in pairs {
        let (a, b) = (bake.surface_point(i), bake.surface_point(j));
        let t = truth(a, b);
        for ch in 0..c {
            let e = (bake.lut.length(i, j, ch) as f64 - t[ch]).abs() / bake.grid.voxel_size;
            errors[ch].push(e);
        }
    }
    errors
}

pub fn percentile(v: &[f64], p: f64) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    s[((s.len() - 1) as f64 * p).round() as usize]
}

pub fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}
