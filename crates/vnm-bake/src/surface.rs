//! Surface voxels (DESIGN §3.3–3.5): which triangles face the exterior, the voxels they pass
//! through, a deterministic numbering, and a representative surface point per voxel.

use std::collections::HashMap;

use glam::DVec3;
use rayon::prelude::*;

use crate::grid::Grid;
use crate::scene::Scene;
use crate::trace::{Crossing, MeshTracer};

/// The numbered surface of a scene.
#[derive(Clone, Debug, PartialEq)]
pub struct Surface {
    /// Linear voxel index of each surface voxel, in numbering order.
    pub voxels: Vec<u32>,
    /// A point on the exterior-facing surface inside each surface voxel (world space).
    pub points: Vec<DVec3>,
    /// Unit normal at each point, pointing to the exterior (whatever the mesh's winding).
    pub normals: Vec<DVec3>,
    /// Medium on the solid side of the surface at each point (index into the scene's media).
    pub media: Vec<u32>,
    /// For every triangle of every medium (media in order, triangles in order): its outward
    /// normal and the medium on its solid side when it is part of the exterior-facing surface.
    pub triangle_exterior: Vec<Vec<Option<ExteriorSide>>>,
}

/// How an exterior-facing triangle faces the outside.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExteriorSide {
    /// Unit normal pointing to the exterior.
    pub outward: DVec3,
    /// Medium on the solid side.
    pub medium: u32,
}

/// Finds the exterior-facing triangles of `scene` and numbers the voxels they pass through.
pub(crate) fn build_surface(
    scene: &Scene,
    grid: &Grid,
    labels: &[u8],
    exterior: &[bool],
    meshes: &MeshTracer,
) -> Surface {
    let triangle_exterior: Vec<Vec<Option<ExteriorSide>>> = scene
        .media
        .iter()
        .enumerate()
        .map(|(medium, m)| {
            m.mesh
                .triangles
                .par_iter()
                .map_init(Vec::new, |scratch, t| {
                    let [a, b, c] = t.map(|i| m.mesh.positions[i as usize]);
                    faces_exterior(
                        scene,
                        grid,
                        labels,
                        exterior,
                        meshes,
                        (medium, [a, b, c]),
                        scratch,
                    )
                })
                .collect()
        })
        .collect();

    // Clip every exterior triangle against the voxels of its bounding box.
    let mut pieces: HashMap<usize, VoxelPieces> = HashMap::new();
    for (medium, flags) in scene.media.iter().zip(&triangle_exterior) {
        for (t, side) in medium
            .mesh
            .triangles
            .iter()
            .zip(flags)
            .filter_map(|(t, f)| Some((t, (*f)?)))
        {
            let tri = t.map(|i| grid.to_grid(medium.mesh.positions[i as usize]));
            let lo = tri[0].min(tri[1]).min(tri[2]).floor();
            let hi = tri[0].max(tri[1]).max(tri[2]).floor();
            let clamp = |v: f64, a: usize| (v.max(0.0) as u32).min(grid.dims[a] - 1);
            for z in clamp(lo.z, 2)..=clamp(hi.z, 2) {
                for y in clamp(lo.y, 1)..=clamp(hi.y, 1) {
                    for x in clamp(lo.x, 0)..=clamp(hi.x, 0) {
                        let cell = DVec3::new(x as f64, y as f64, z as f64);
                        let polygon = clip_to_box(&tri, cell, cell + 1.0);
                        if polygon.is_empty() {
                            continue;
                        }
                        pieces
                            .entry(grid.linear([x, y, z]))
                            .or_default()
                            .add(polygon, side);
                    }
                }
            }
        }
    }

    let mut voxels: Vec<u32> = pieces.keys().map(|v| *v as u32).collect();
    voxels.sort_by_key(|v| morton(grid.coords(*v as usize)));
    let representatives: Vec<(DVec3, ExteriorSide)> = voxels
        .par_iter()
        .map(|v| {
            let (g, side) = pieces[&(*v as usize)].representative_point();
            (grid.origin() + g * grid.voxel_size, side)
        })
        .collect();
    Surface {
        voxels,
        points: representatives.iter().map(|r| r.0).collect(),
        normals: representatives.iter().map(|r| r.1.outward).collect(),
        media: representatives.iter().map(|r| r.1.medium).collect(),
        triangle_exterior,
    }
}

/// Whether a triangle separates a non-void medium from exterior empty space: a point just off
/// its centroid on one side is inside a non-void medium (painter's order) and a point on the
/// other side is outside every non-void medium and in the exterior region.
fn faces_exterior(
    scene: &Scene,
    grid: &Grid,
    labels: &[u8],
    exterior: &[bool],
    meshes: &MeshTracer,
    (own, tri): (usize, [DVec3; 3]),
    scratch: &mut Vec<Crossing>,
) -> Option<ExteriorSide> {
    let normal = (tri[1] - tri[0]).cross(tri[2] - tri[0]);
    let n = normal.try_normalize()?;
    let centroid = (tri[0] + tri[1] + tri[2]) / 3.0;
    let eps = grid.voxel_size * 1e-3;
    // The non-void medium owning a point, if any (painter's order).
    let solid = |inside: &[bool]| {
        inside
            .iter()
            .rposition(|i| *i)
            .filter(|m| !scene.media[*m].is_void)
            .map(|m| m as u32)
    };
    let front = centroid + n * eps;
    let back = centroid - n * eps;
    let (front_in, back_in) = meshes.containing_media_beside(own, &tri, (front, back), scratch);
    match (solid(&front_in), solid(&back_in)) {
        (Some(medium), None) if in_exterior(grid, labels, exterior, back) => Some(ExteriorSide {
            outward: -n,
            medium,
        }),
        (None, Some(medium)) if in_exterior(grid, labels, exterior, front) => {
            Some(ExteriorSide { outward: n, medium })
        }
        _ => None,
    }
}

/// Whether an empty point belongs to the exterior region: its voxel is exterior, or (when its
/// voxel's centre is inside a medium, as next to walls thinner than a voxel) a neighbour is.
fn in_exterior(grid: &Grid, labels: &[u8], exterior: &[bool], p: DVec3) -> bool {
    let Some(v) = grid.voxel_of(p) else {
        return true;
    };
    let i = grid.linear(v);
    if exterior[i] {
        return true;
    }
    if labels[i] == 0 {
        return false; // enclosed empty space
    }
    let mut found = false;
    for dz in -1i64..=1 {
        for dy in -1i64..=1 {
            for dx in -1i64..=1 {
                let n = [v[0] as i64 + dx, v[1] as i64 + dy, v[2] as i64 + dz];
                if (0..3).any(|a| n[a] < 0 || n[a] >= grid.dims[a] as i64) {
                    return true;
                }
                found |= exterior[grid.linear(n.map(|c| c as u32))];
            }
        }
    }
    found
}

/// Clipped triangle pieces inside one voxel (grid coordinates).
#[derive(Default)]
struct VoxelPieces {
    polygons: Vec<(Vec<DVec3>, ExteriorSide)>,
}

impl VoxelPieces {
    fn add(&mut self, polygon: Vec<DVec3>, side: ExteriorSide) {
        self.polygons.push((polygon, side));
    }

    /// The area centroid of the pieces, moved to the nearest point on them so that it lies on
    /// the surface (vertex average when every piece has zero area, as for a face on a voxel face).
    /// Also returns how the piece holding the point faces the exterior.
    fn representative_point(&self) -> (DVec3, ExteriorSide) {
        let (mut area, mut moment, mut vsum, mut vcount) = (0.0, DVec3::ZERO, DVec3::ZERO, 0.0);
        for (poly, _) in &self.polygons {
            for k in 1..poly.len().saturating_sub(1) {
                let (a, b, c) = (poly[0], poly[k], poly[k + 1]);
                let w = (b - a).cross(c - a).length() * 0.5;
                area += w;
                moment += (a + b + c) / 3.0 * w;
            }
            for p in poly {
                vsum += *p;
                vcount += 1.0;
            }
        }
        let centroid = if area > 1e-12 {
            moment / area
        } else {
            vsum / vcount
        };
        let mut best = (f64::INFINITY, centroid, self.polygons[0].1);
        for (poly, side) in &self.polygons {
            for k in 1..poly.len().saturating_sub(1) {
                let q = closest_point_on_triangle(centroid, poly[0], poly[k], poly[k + 1]);
                let d = q.distance_squared(centroid);
                // Near-ties (a centroid between two faces at an edge) go to the first piece, so
                // rounding cannot pick a different face for the same scene at another scale.
                if d < best.0 - 1e-9 {
                    best = (d, q, *side);
                }
            }
        }
        (best.1, best.2)
    }
}

/// Sutherland–Hodgman clip of a triangle to the closed box `[lo, hi]`; empty when they do not
/// touch. Touching (a face on a voxel face) keeps a degenerate polygon.
pub(crate) fn clip_to_box(tri: &[DVec3; 3], lo: DVec3, hi: DVec3) -> Vec<DVec3> {
    let mut poly: Vec<DVec3> = tri.to_vec();
    for axis in 0..3 {
        for (bound, keep_above) in [(lo[axis], true), (hi[axis], false)] {
            let inside = |p: &DVec3| {
                if keep_above {
                    p[axis] >= bound
                } else {
                    p[axis] <= bound
                }
            };
            let mut out = Vec::with_capacity(poly.len() + 2);
            for k in 0..poly.len() {
                let (cur, next) = (poly[k], poly[(k + 1) % poly.len()]);
                let (ci, ni) = (inside(&cur), inside(&next));
                if ci {
                    out.push(cur);
                }
                if ci != ni {
                    let s = (bound - cur[axis]) / (next[axis] - cur[axis]);
                    let mut p = cur + (next - cur) * s;
                    p[axis] = bound;
                    out.push(p);
                }
            }
            poly = out;
            if poly.is_empty() {
                return poly;
            }
        }
    }
    poly
}

/// Closest point to `p` on triangle `abc` (Ericson, Real-Time Collision Detection §5.1.5): the
/// first of the vertex and edge regions that holds `p`, else its projection on the plane.
pub(crate) fn closest_point_on_triangle(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> DVec3 {
    let (ab, ac) = (b - a, c - a);
    let (ap, bp, cp) = (p - a, p - b, p - c);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    // Barycentric weights (unnormalised) of a, b and c.
    let (va, vb, vc) = (d3 * d6 - d5 * d4, d5 * d2 - d1 * d6, d1 * d4 - d3 * d2);
    vertex_region(a, d1, d2)
        .or_else(|| vertex_region(b, -d3, d4 - d3))
        .or_else(|| edge_region(a, ab, vc, d1, d3))
        .or_else(|| vertex_region(c, -d6, d5 - d6))
        .or_else(|| edge_region(a, ac, vb, d2, d6))
        .or_else(|| edge_region(b, c - b, va, d4 - d3, d6 - d5))
        .unwrap_or_else(|| {
            let denom = va + vb + vc;
            if denom == 0.0 {
                a
            } else {
                a + ab * (vb / denom) + ac * (vc / denom)
            }
        })
}

/// Vertex `v` when the point lies in its region: its offset from `v` has no positive component
/// along either edge leaving `v` (`along_1`, `along_2`: the dot products with those edges).
fn vertex_region(v: DVec3, along_1: f64, along_2: f64) -> Option<DVec3> {
    (along_1 <= 0.0 && along_2 <= 0.0).then_some(v)
}

/// The point's projection on the edge `start -> start + edge` when it lies in the edge's region:
/// beyond the edge (`opposite`, the weight of the opposite vertex, `<= 0`) and between its ends
/// (`near`, `far`: dot products of `edge` with the offsets from its start and from its end).
fn edge_region(start: DVec3, edge: DVec3, opposite: f64, near: f64, far: f64) -> Option<DVec3> {
    (opposite <= 0.0 && near >= 0.0 && far <= 0.0).then(|| start + edge * (near / (near - far)))
}

/// Morton (Z-order) code of voxel coordinates below 2^21, for LUT locality.
pub(crate) fn morton(v: [u32; 3]) -> u64 {
    fn spread(x: u32) -> u64 {
        let mut x = x as u64 & 0x1f_ffff;
        x = (x | x << 32) & 0x1f_0000_0000_ffff;
        x = (x | x << 16) & 0x1f_0000_ff00_00ff;
        x = (x | x << 8) & 0x100f_00f0_0f00_f00f;
        x = (x | x << 4) & 0x10c3_0c30_c30c_30c3;
        (x | x << 2) & 0x1249_2492_4924_9249
    }
    spread(v[0]) | spread(v[1]) << 1 | spread(v[2]) << 2
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn morton_interleaves() {
        assert_eq!(morton([1, 0, 0]), 1);
        assert_eq!(morton([0, 1, 0]), 2);
        assert_eq!(morton([0, 0, 1]), 4);
        assert_eq!(morton([3, 0, 0]), 9);
    }

    #[test]
    fn closest_points_in_every_region_of_a_triangle() {
        let (a, b, c) = (DVec3::ZERO, DVec3::X, DVec3::Y);
        let v = |x: f64, y: f64| DVec3::new(x, y, 0.7);
        let cases = [
            (v(-1.0, -1.0), a),
            (v(2.0, -0.5), b),
            (v(-0.5, 2.0), c),
            (v(0.5, -1.0), DVec3::new(0.5, 0.0, 0.0)),
            (v(-1.0, 0.25), DVec3::new(0.0, 0.25, 0.0)),
            (v(1.0, 1.0), DVec3::new(0.5, 0.5, 0.0)),
            (v(0.25, 0.25), DVec3::new(0.25, 0.25, 0.0)),
        ];
        for (p, expected) in cases {
            let q = closest_point_on_triangle(p, a, b, c);
            assert!(
                q.distance(expected) < 1e-12,
                "{p}: {q} instead of {expected}"
            );
        }
    }

    #[test]
    fn clipping_keeps_area_inside_box() {
        let tri = [
            DVec3::new(-1.0, 0.5, 0.5),
            DVec3::new(2.0, 0.5, 0.5),
            DVec3::new(0.5, 3.0, 0.5),
        ];
        let poly = clip_to_box(&tri, DVec3::ZERO, DVec3::ONE);
        assert!(poly.len() >= 3);
        assert!(poly
            .iter()
            .all(|p| p.cmpge(DVec3::ZERO).all() && p.cmple(DVec3::ONE).all()));
        let far = [
            DVec3::splat(5.0),
            DVec3::splat(6.0),
            DVec3::new(5.0, 6.0, 5.0),
        ];
        assert!(clip_to_box(&far, DVec3::ZERO, DVec3::ONE).is_empty());
    }
}
