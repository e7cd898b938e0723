//! Topology checks on imported meshes: welding by position, open and degenerate geometry.

use std::collections::HashMap;

use glam::DVec3;

use crate::scene::Mesh;

/// Vertices identified by bit-identical position.
pub(crate) struct Welded {
    /// Welded id of each input vertex.
    pub(crate) ids: Vec<u32>,
    /// Number of distinct positions.
    pub(crate) unique_count: usize,
}

/// The welding key of a position: its bits, with `-0.0` and `0.0` the same.
fn position_key(p: DVec3) -> [u64; 3] {
    p.to_array().map(|c| (c + 0.0).to_bits())
}

/// Identifies vertices whose positions are bit-identical (`-0.0` and `0.0` are the same).
pub(crate) fn weld(positions: &[DVec3]) -> Welded {
    let mut map: HashMap<[u64; 3], u32> = HashMap::with_capacity(positions.len());
    let ids = positions
        .iter()
        .map(|p| {
            let key = position_key(*p);
            let next = map.len() as u32;
            *map.entry(key).or_insert(next)
        })
        .collect();
    Welded {
        ids,
        unique_count: map.len(),
    }
}

/// What [`check`] found.
pub(crate) struct MeshReport {
    /// Triangles with non-zero area.
    pub(crate) kept: Vec<[u32; 3]>,
    /// Number of zero-area triangles (dropped from `kept`).
    pub(crate) degenerate: usize,
    /// Welded edges used by one triangle only.
    pub(crate) boundary_edges: usize,
    /// Welded edges used by more than two triangles.
    pub(crate) nonmanifold_edges: usize,
}

/// Drops zero-area triangles and counts open and non-manifold edges after welding.
pub(crate) fn check(mesh: &Mesh) -> MeshReport {
    let welded = weld(&mesh.positions);
    let mut kept = Vec::with_capacity(mesh.triangles.len());
    let mut edges: HashMap<(u32, u32), u32> = HashMap::new();
    for t in &mesh.triangles {
        let w = t.map(|i| welded.ids[i as usize]);
        let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
        if w[0] == w[1] || w[1] == w[2] || w[0] == w[2] || (b - a).cross(c - a) == DVec3::ZERO {
            continue;
        }
        kept.push(*t);
        for k in 0..3 {
            let (u, v) = (w[k], w[(k + 1) % 3]);
            *edges.entry((u.min(v), u.max(v))).or_default() += 1;
        }
    }
    MeshReport {
        degenerate: mesh.triangles.len() - kept.len(),
        kept,
        boundary_edges: edges.values().filter(|n| **n == 1).count(),
        nonmanifold_edges: edges.values().filter(|n| **n > 2).count(),
    }
}

/// Whether the triangles have an edge (after welding by position) used an odd number of times:
/// then the surface has a boundary and crossing parity is not well defined.
pub(crate) fn has_odd_edge(triangles: &[[DVec3; 3]]) -> bool {
    let mut edges: HashMap<([u64; 3], [u64; 3]), u32> = HashMap::new();
    for t in triangles {
        for k in 0..3 {
            let (a, b) = (position_key(t[k]), position_key(t[(k + 1) % 3]));
            *edges.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    edges.values().any(|n| n % 2 == 1)
}
