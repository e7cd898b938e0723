//! The bake's mesh as the renderers draw it: one shading normal and one medium per vertex, and
//! the exterior (rendered) triangles. The GPU's vertex and index buffers and the CPU reference's
//! ray hits (the mesh tracer built from a bake) both come from here, so they shade the same
//! normals.

use glam::Vec3;

use crate::bake::BakedMesh;
use crate::error::{BakeError, Result};

/// One vertex of a bake's mesh as the renderers shade it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShadingVertex {
    /// World position.
    pub position: [f32; 3],
    /// Unit shading normal.
    pub normal: [f32; 3],
    /// Medium index (of the last triangle that uses the vertex).
    pub medium: u32,
}

impl BakedMesh {
    /// Every vertex with its shading normal and medium. The normal is the bake's vertex normal,
    /// or, when the bake has none, the area-weighted average of the faces around the vertex
    /// (`+y` where they cancel). The medium is that of the last triangle using the vertex
    /// (vertices are not shared between media in a bake, so it is the medium of every triangle
    /// using it).
    ///
    /// Fails when the triangle attributes do not match the triangles or a triangle indexes past
    /// the vertices.
    pub fn shading_vertices(&self) -> Result<Vec<ShadingVertex>> {
        let n = self.positions.len();
        if self.triangle_medium.len() != self.triangles.len()
            || self.triangle_exterior.len() != self.triangles.len()
        {
            return Err(BakeError::InvalidMesh(
                "triangle attributes do not match the triangles".into(),
            ));
        }
        let mut medium = vec![0u32; n];
        let mut normals = vec![Vec3::ZERO; n];
        for (t, m) in self.triangles.iter().zip(&self.triangle_medium) {
            if t.iter().any(|i| *i as usize >= n) {
                return Err(BakeError::InvalidMesh(format!(
                    "triangle {t:?} indexes past {n} vertices"
                )));
            }
            let [a, b, c] = t.map(|i| Vec3::from(self.positions[i as usize]));
            let face = (b - a).cross(c - a);
            for i in t {
                medium[*i as usize] = *m;
                normals[*i as usize] += face;
            }
        }
        let have_normals = self.normals.len() == n;
        Ok((0..n)
            .map(|i| ShadingVertex {
                position: self.positions[i],
                normal: if have_normals {
                    self.normals[i]
                } else {
                    normals[i].normalize_or(Vec3::Y).to_array()
                },
                medium: medium[i],
            })
            .collect())
    }

    /// The exterior-facing triangles (those the renderers draw), in order, with their index
    /// in [`BakedMesh::triangles`].
    pub fn exterior_triangles(&self) -> impl Iterator<Item = (usize, [u32; 3])> + '_ {
        self.triangles
            .iter()
            .zip(&self.triangle_exterior)
            .enumerate()
            .filter(|(_, (_, e))| **e != 0)
            .map(|(i, (t, _))| (i, *t))
    }

    /// The vertex indices of the exterior triangles, three per triangle: the index buffer of
    /// the rendered surface (over [`BakedMesh::shading_vertices`]).
    pub fn exterior_indices(&self) -> Vec<u32> {
        self.exterior_triangles().flat_map(|(_, t)| t).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two triangles of a unit square in the z = 0 plane, counter-clockwise from +z.
    fn square() -> BakedMesh {
        BakedMesh {
            positions: vec![[0.0; 3], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
            normals: Vec::new(),
            triangles: vec![[0, 1, 2], [0, 2, 3]],
            triangle_medium: vec![0, 1],
            triangle_exterior: vec![0, 1],
        }
    }

    #[test]
    fn normals_from_faces_media_from_the_last_triangle_and_exterior_indices() {
        let mesh = square();
        let v = mesh.shading_vertices().unwrap();
        assert!(v.iter().all(|v| v.normal == [0.0, 0.0, 1.0]), "{v:?}");
        assert_eq!(v.iter().map(|v| v.medium).collect::<Vec<_>>(), [1, 0, 1, 1]);
        assert_eq!(mesh.exterior_indices(), [0, 2, 3]);
        assert_eq!(
            mesh.exterior_triangles().collect::<Vec<_>>(),
            [(1, [0, 2, 3])]
        );
        // Normals the bake has are kept as they are.
        let mut with_normals = square();
        with_normals.normals = vec![[1.0, 0.0, 0.0]; 4];
        let v = with_normals.shading_vertices().unwrap();
        assert!(v.iter().all(|v| v.normal == [1.0, 0.0, 0.0]));
    }

    #[test]
    fn inconsistent_meshes_are_refused() {
        let mut short = square();
        short.triangle_exterior.pop();
        assert!(short.shading_vertices().is_err());
        let mut past = square();
        past.triangles[1][2] = 4;
        let e = past.shading_vertices().unwrap_err().to_string();
        assert_eq!(e, "triangle [0, 2, 4] indexes past 4 vertices");
    }
}
