//! Analytic test and demo geometry: closed, outward-oriented triangle meshes.

use std::collections::HashMap;

use glam::DVec3;

use crate::mesh::Mesh;

/// An icosphere of `radius` at `centre`: an icosahedron subdivided `subdivisions` times at edge
/// midpoints pushed onto the sphere; closed, counter-clockwise outward, unit vertex normals.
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

/// The axis-aligned box `[lo, hi]`, each face split into `n x n` quads; closed (vertices shared
/// between faces), counter-clockwise outward; normals left to [`Mesh::fill_missing_normals`].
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

/// An axis-aligned cube of edge `size` centred at `centre`, counter-clockwise outward, with four
/// vertices of its own per face so that each face keeps its flat normal (closed once welded by
/// position; [`cuboid`] shares vertices between faces instead).
pub fn cube(centre: DVec3, size: f64) -> Mesh {
    let mut mesh = Mesh::default();
    let h = size * 0.5;
    for axis in 0..3 {
        for sign in [-1.0, 1.0] {
            let mut n = DVec3::ZERO;
            n[axis] = sign;
            let (u, v) = {
                let mut u = DVec3::ZERO;
                let mut v = DVec3::ZERO;
                u[(axis + 1) % 3] = 1.0;
                v[(axis + 2) % 3] = 1.0;
                if sign < 0.0 {
                    (v, u)
                } else {
                    (u, v)
                }
            };
            let base = mesh.positions.len() as u32;
            for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                mesh.positions.push(centre + (n + u * a + v * b) * h);
                mesh.normals.push(n.as_vec3());
            }
            mesh.triangles
                .extend([[base, base + 1, base + 2], [base, base + 2, base + 3]]);
        }
    }
    mesh
}
