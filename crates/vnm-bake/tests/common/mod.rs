//! Analytic test geometry shared by the bake tests.
#![allow(dead_code, unreachable_pub, missing_docs)]

use std::collections::HashMap;

use glam::DVec3;
use vnm_bake::{Medium, Mesh, Scene};

/// An icosphere: `subdivisions` loop-free midpoint subdivisions of an icosahedron.
pub fn icosphere(centre: DVec3, radius: f64, subdivisions: u32) -> Mesh {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut verts: Vec<DVec3> = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ]
    .iter()
    .map(|p| DVec3::from_array(*p).normalize())
    .collect();
    let mut faces: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..subdivisions {
        let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
        let mut next = Vec::with_capacity(faces.len() * 4);
        for f in &faces {
            let mut m = [0u32; 3];
            for k in 0..3 {
                let (a, b) = (f[k], f[(k + 1) % 3]);
                let key = (a.min(b), a.max(b));
                m[k] = *mid.entry(key).or_insert_with(|| {
                    verts.push(((verts[a as usize] + verts[b as usize]) * 0.5).normalize());
                    verts.len() as u32 - 1
                });
            }
            next.push([f[0], m[0], m[2]]);
            next.push([f[1], m[1], m[0]]);
            next.push([f[2], m[2], m[1]]);
            next.push(m);
        }
        faces = next;
    }
    Mesh {
        positions: verts.iter().map(|v| centre + *v * radius).collect(),
        normals: verts.iter().map(|v| v.as_vec3()).collect(),
        triangles: faces,
    }
}

/// An axis-aligned box, each face split into `n x n` quads, outward CCW, shared vertices.
pub fn cuboid(lo: DVec3, hi: DVec3, n: u32) -> Mesh {
    let mut mesh = Mesh::default();
    let mut index: HashMap<[u64; 3], u32> = HashMap::new();
    let mut vertex = |mesh: &mut Mesh, p: DVec3| -> u32 {
        *index
            .entry(p.to_array().map(f64::to_bits))
            .or_insert_with(|| {
                mesh.positions.push(p);
                mesh.positions.len() as u32 - 1
            })
    };
    for axis in 0..3 {
        for side in [0.0, 1.0] {
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            let at = |i: u32, j: u32| {
                let mut f = DVec3::ZERO;
                f[axis] = side;
                f[u] = i as f64 / n as f64;
                f[v] = j as f64 / n as f64;
                lo + (hi - lo) * f
            };
            for i in 0..n {
                for j in 0..n {
                    let q = [at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)];
                    let q = q.map(|p| vertex(&mut mesh, p));
                    // (u, v, axis) is right-handed: CCW in (u, v) faces +axis.
                    let tris = if side == 1.0 {
                        [[q[0], q[1], q[2]], [q[0], q[2], q[3]]]
                    } else {
                        [[q[0], q[2], q[1]], [q[0], q[3], q[2]]]
                    };
                    mesh.triangles.extend(tris);
                }
            }
        }
    }
    mesh
}

pub fn medium(name: &str, mesh: Mesh, is_void: bool) -> Medium {
    Medium {
        name: name.into(),
        mesh,
        sigma_t: if is_void { [0.0; 3] } else { [1.0, 2.0, 3.0] },
        ior: 1.4,
        is_void,
    }
}

pub fn scene(media: Vec<Medium>) -> Scene {
    Scene {
        name: "test".into(),
        media,
        warnings: Vec::new(),
    }
    .validate(std::path::Path::new("test-scene"))
    .expect("valid test scene")
}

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
