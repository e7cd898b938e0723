//! The triangle mesh of a medium (DESIGN §2): positions, normals and triangles, nothing more.
//! What is checked or computed about a mesh lives with its users: closure and welding in
//! `mesh_check`, missing normals in `normals`.

use glam::{DVec3, Vec3};

/// A triangle mesh in world space (scene units).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions.
    pub positions: Vec<DVec3>,
    /// Unit shading normals, one per vertex.
    pub normals: Vec<Vec3>,
    /// Counter-clockwise (seen from outside) vertex index triples.
    pub triangles: Vec<[u32; 3]>,
}

impl Mesh {
    /// Axis-aligned bounds `(min, max)`, or `None` for an empty mesh.
    pub fn bounds(&self) -> Option<(DVec3, DVec3)> {
        let first = *self.positions.first()?;
        Some(
            self.positions
                .iter()
                .fold((first, first), |(lo, hi), p| (lo.min(*p), hi.max(*p))),
        )
    }

    /// Appends `other`, offsetting its indices; normals are kept only when both meshes have them
    /// for every vertex (otherwise they are recomputed by [`Mesh::fill_missing_normals`]).
    pub fn append(&mut self, other: &Mesh) {
        let base = self.positions.len() as u32;
        let normals_complete = self.normals.len() == self.positions.len()
            && other.normals.len() == other.positions.len();
        self.positions.extend_from_slice(&other.positions);
        if normals_complete {
            self.normals.extend_from_slice(&other.normals);
        } else {
            self.normals.clear();
        }
        self.triangles
            .extend(other.triangles.iter().map(|t| t.map(|i| i + base)));
    }
}
