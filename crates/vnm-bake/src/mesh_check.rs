//! Topology checks on imported meshes: welding by position, open and degenerate geometry.

use std::collections::HashMap;

use glam::DVec3;

use crate::mesh::Mesh;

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

/// How a triangle soup closes up, after welding by position: what decides its inside.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Closure {
    /// Some edge is used an odd number of times: the surface has a boundary (holes, an open
    /// rim), and only the generalized winding number says what is inside.
    Open,
    /// Every edge is used as often in one direction as in the other: the surface is a closed,
    /// consistently oriented cycle, so its winding number is an integer everywhere and equals
    /// the signed count of crossings along any line (also where it self-intersects or covers a
    /// region twice).
    Oriented,
    /// Every edge is used an even number of times, but not as often in each direction (some
    /// triangles are flipped): the winding number is meaningless, crossing parity is not.
    Unoriented,
}

/// Classifies `triangles` (see [`Closure`]).
pub(crate) fn closure(triangles: &[[DVec3; 3]]) -> Closure {
    // Per undirected edge: (uses, uses from the smaller key to the larger).
    let mut edges: HashMap<([u64; 3], [u64; 3]), (u32, u32)> = HashMap::new();
    for t in triangles {
        for k in 0..3 {
            let (a, b) = (position_key(t[k]), position_key(t[(k + 1) % 3]));
            let entry = edges.entry((a.min(b), a.max(b))).or_default();
            entry.0 += 1;
            entry.1 += u32::from(a < b);
        }
    }
    if edges.values().any(|(n, _)| n % 2 == 1) {
        Closure::Open
    } else if edges.values().all(|(n, forward)| 2 * forward == *n) {
        Closure::Oriented
    } else {
        Closure::Unoriented
    }
}

impl Mesh {
    /// How the mesh closes up (see [`Closure`]).
    pub(crate) fn closure(&self) -> Closure {
        let triangles: Vec<[DVec3; 3]> = self
            .triangles
            .iter()
            .map(|t| t.map(|i| self.positions[i as usize]))
            .collect();
        closure(&triangles)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes::cuboid;

    fn soup(mesh: &Mesh) -> Vec<[DVec3; 3]> {
        mesh.triangles
            .iter()
            .map(|t| t.map(|i| mesh.positions[i as usize]))
            .collect()
    }

    #[test]
    fn closure_tells_open_oriented_and_flipped_meshes_apart() {
        let cube = cuboid(DVec3::ZERO, DVec3::ONE, 2);
        let mut tris = soup(&cube);
        assert_eq!(closure(&tris), Closure::Oriented);
        // Two cubes in one soup, overlapping: still oriented.
        let other = soup(&cuboid(DVec3::splat(0.5), DVec3::splat(1.5), 2));
        let both: Vec<_> = tris.iter().chain(&other).copied().collect();
        assert_eq!(closure(&both), Closure::Oriented);
        // One triangle flipped: every edge still used twice, not oriented.
        tris[0].swap(1, 2);
        assert_eq!(closure(&tris), Closure::Unoriented);
        tris.pop();
        assert_eq!(closure(&tris), Closure::Open);
    }
}
