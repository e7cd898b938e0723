//! Shading normals for meshes that come without them.
//!
//! - glTF 2.0 says a client must use flat normals when a primitive has no `NORMAL`:
//!   [`flat_normals`] gives every triangle its own three vertices with the face normal.
//! - An OBJ without `vn` gets crease-angle normals ([`crease_normals`]): at each corner, the
//!   average of the faces around that position whose normal is within the crease angle of the
//!   corner's own face, each weighted by its angle at that corner (so the result does not depend
//!   on how a face was triangulated). Faces meeting at a sharper angle keep their own normal, so
//!   a box shades flat and a tessellated sphere smooth. The default angle is
//!   [`DEFAULT_CREASE_ANGLE_DEG`].
//!
//! Both split vertices where a position needs several normals; positions and winding are kept,
//! so the geometry (labels, surface, lengths) does not change.
//!
//! A mesh still missing some normals after import gets area-weighted smooth ones
//! ([`Mesh::fill_missing_normals`], the last step of validating a scene).

use std::collections::HashMap;

use glam::{DVec3, Vec3};

use crate::mesh::Mesh;
use crate::mesh_check::weld;

/// Faces meeting at more than this angle (degrees) keep their own normals by default.
pub const DEFAULT_CREASE_ANGLE_DEG: f64 = 40.0;

/// `mesh` with flat normals: each triangle's corners carry its face normal.
pub fn flat_normals(mesh: &Mesh) -> Mesh {
    crease_normals(mesh, 0.0)
}

/// `mesh` with crease-angle normals (see the module doc); `crease_deg` in 0..=180.
pub fn crease_normals(mesh: &Mesh, crease_deg: f64) -> Mesh {
    crease_normals_with_sources(mesh, crease_deg).0
}

/// [`crease_normals`], and for each of its vertices the vertex of `mesh` it was split from (so
/// that per-vertex data such as texture coordinates can follow).
pub fn crease_normals_with_sources(mesh: &Mesh, crease_deg: f64) -> (Mesh, Vec<u32>) {
    let cos_crease = crease_deg.clamp(0.0, 180.0).to_radians().cos();
    let welded = weld(&mesh.positions);
    let unit: Vec<DVec3> = mesh
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
            (b - a).cross(c - a).normalize_or_zero()
        })
        .collect();
    // Faces around each welded position, with their angle there.
    let mut around: Vec<Vec<(u32, f64)>> = vec![Vec::new(); welded.unique_count];
    for (f, t) in mesh.triangles.iter().enumerate() {
        let p = t.map(|i| mesh.positions[i as usize]);
        for k in 0..3 {
            let (u, v) = (p[(k + 1) % 3] - p[k], p[(k + 2) % 3] - p[k]);
            let angle = u.angle_between(v);
            let angle = if angle.is_finite() { angle } else { 0.0 };
            around[welded.ids[t[k] as usize] as usize].push((f as u32, angle));
        }
    }
    let mut out = Mesh {
        positions: Vec::with_capacity(mesh.positions.len()),
        normals: Vec::with_capacity(mesh.positions.len()),
        triangles: Vec::with_capacity(mesh.triangles.len()),
    };
    // One output vertex per (input vertex, normal): corners that agree share a vertex.
    let mut vertex_of: HashMap<(u32, [u32; 3]), u32> = HashMap::new();
    let mut sources: Vec<u32> = Vec::with_capacity(mesh.positions.len());
    for (f, t) in mesh.triangles.iter().enumerate() {
        let corners = t.map(|i| {
            let w = welded.ids[i as usize] as usize;
            let mut sum = DVec3::ZERO;
            for (g, angle) in &around[w] {
                let g = *g as usize;
                // The corner's own face always counts.
                if g == f || unit[g].dot(unit[f]) >= cos_crease - 1e-9 {
                    sum += unit[g] * *angle;
                }
            }
            if sum.length_squared() == 0.0 {
                sum = unit[f];
            }
            let n = if sum.length_squared() > 0.0 {
                sum.normalize().as_vec3()
            } else {
                Vec3::Y
            };
            *vertex_of
                .entry((i, n.to_array().map(f32::to_bits)))
                .or_insert_with(|| {
                    out.positions.push(mesh.positions[i as usize]);
                    out.normals.push(n);
                    sources.push(i);
                    (out.positions.len() - 1) as u32
                })
        });
        out.triangles.push(corners);
    }
    (out, sources)
}

impl Mesh {
    /// Computes area-weighted smooth normals for vertices that lack one (all of them when
    /// `normals` is empty); vertices sharing a position share the normal.
    pub fn fill_missing_normals(&mut self) {
        if self.normals.len() == self.positions.len() {
            return;
        }
        let welded = weld(&self.positions);
        let mut accum = vec![DVec3::ZERO; welded.unique_count];
        for t in &self.triangles {
            let [a, b, c] = t.map(|i| self.positions[i as usize]);
            let n = (b - a).cross(c - a);
            for i in t {
                accum[welded.ids[*i as usize] as usize] += n;
            }
        }
        self.normals = (0..self.positions.len())
            .map(|i| {
                let n = accum[welded.ids[i] as usize];
                if n.length_squared() > 0.0 {
                    n.normalize().as_vec3()
                } else {
                    Vec3::Y
                }
            })
            .collect();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The unit cube [0, 1]^3 (corners repeated per face; the normals weld them).
    fn shared_cube() -> Mesh {
        crate::shapes::cube(DVec3::splat(0.5), 1.0)
    }

    fn face_normal(m: &Mesh, t: [u32; 3]) -> DVec3 {
        let [a, b, c] = t.map(|i| m.positions[i as usize]);
        (b - a).cross(c - a).normalize()
    }

    #[test]
    fn a_box_without_normals_shades_flat_at_any_crease_below_90() {
        let cube = shared_cube();
        for mesh in [flat_normals(&cube), crease_normals(&cube, 40.0)] {
            // 6 faces x 4 corners: every corner carries its own face's normal.
            assert_eq!(mesh.positions.len(), 24);
            assert_eq!(mesh.triangles.len(), 12);
            for t in &mesh.triangles {
                let n = face_normal(&mesh, *t);
                for i in t {
                    let v = mesh.normals[*i as usize].as_dvec3();
                    assert!((v - n).length() < 1e-6, "corner normal {v} on face {n}");
                }
            }
        }
    }

    #[test]
    fn a_crease_past_90_degrees_smooths_the_box_corners() {
        let mesh = crease_normals(&shared_cube(), 100.0);
        for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
            let diagonal = (*p - DVec3::splat(0.5)).normalize();
            assert!((n.as_dvec3() - diagonal).length() < 1e-6, "{p}: {n}");
        }
    }

    #[test]
    fn positions_and_winding_are_kept() {
        let cube = shared_cube();
        let flat = flat_normals(&cube);
        for (a, b) in cube.triangles.iter().zip(&flat.triangles) {
            for k in 0..3 {
                assert_eq!(cube.positions[a[k] as usize], flat.positions[b[k] as usize]);
            }
        }
    }
}
