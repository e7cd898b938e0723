//! Watertight line–mesh crossings over a BVH (the `bvh` crate), the geometric core of
//! inside/outside tests, the `exact` LUT method and the CPU reference.
//!
//! A line is projected onto the plane perpendicular to its direction; each triangle becomes a 2D
//! triangle and the line hits it when the origin lies inside. Edge functions are computed so that
//! a shared edge gives exactly opposite values in its two triangles, and points exactly on an edge
//! or a vertex are assigned by a top-left rule, so a line through an edge or a vertex of a closed
//! mesh crosses it exactly once (or, at a silhouette, zero or two times). Parity along a line is
//! therefore exact for closed meshes whatever the alignment of the line with the mesh.

use bvh::aabb::{Aabb, Bounded, IntersectsAabb};
use bvh::bounding_hierarchy::BHShape;
use bvh::bvh::Bvh;
use glam::DVec3;
use nalgebra::Point3;

/// One triangle with the medium it bounds.
#[derive(Clone, Debug)]
struct Triangle {
    vertices: [DVec3; 3],
    medium: u16,
    aabb: Aabb<f64, 3>,
    node_index: usize,
}

impl Bounded<f64, 3> for Triangle {
    fn aabb(&self) -> Aabb<f64, 3> {
        self.aabb
    }
}

impl BHShape<f64, 3> for Triangle {
    fn set_bh_node_index(&mut self, index: usize) {
        self.node_index = index;
    }
    fn bh_node_index(&self) -> usize {
        self.node_index
    }
}

/// All triangles of all media with a BVH over them.
pub struct MeshSet {
    triangles: Vec<Triangle>,
    bvh: Bvh<f64, 3>,
    medium_count: usize,
    /// Padding added to every box, relative to the scene size, so that conservative box tests
    /// never lose a triangle the line touches.
    pad: f64,
}

/// A crossing of a line with a triangle: distance along the line and the medium bounded.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Crossing {
    /// Signed distance from the line origin, in scene units.
    pub t: f64,
    /// Index of the medium whose mesh was crossed.
    pub medium: u16,
}

/// The part `[t_min, t_max]` of a line, as a BVH query.
struct LineQuery {
    origin: DVec3,
    inv_dir: DVec3,
    t_min: f64,
    t_max: f64,
    pad: f64,
}

impl IntersectsAabb<f64, 3> for LineQuery {
    fn intersects_aabb(&self, aabb: &Aabb<f64, 3>) -> bool {
        let (mut lo, mut hi) = (self.t_min, self.t_max);
        for a in 0..3 {
            let (o, inv) = (self.origin[a], self.inv_dir[a]);
            let (b0, b1) = (aabb.min[a] - self.pad, aabb.max[a] + self.pad);
            if inv.is_infinite() {
                if o < b0 || o > b1 {
                    return false;
                }
                continue;
            }
            let (t0, t1) = ((b0 - o) * inv, (b1 - o) * inv);
            lo = lo.max(t0.min(t1));
            hi = hi.min(t0.max(t1));
            if lo > hi {
                return false;
            }
        }
        true
    }
}

impl MeshSet {
    /// Builds the set from `(medium index, mesh)` pairs.
    pub fn new<'a>(meshes: impl IntoIterator<Item = (usize, &'a crate::scene::Mesh)>) -> Self {
        let mut triangles = Vec::new();
        let mut medium_count = 0;
        let (mut lo, mut hi) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
        for (medium, mesh) in meshes {
            medium_count = medium_count.max(medium + 1);
            for t in &mesh.triangles {
                let vertices = t.map(|i| mesh.positions[i as usize]);
                let tmin = vertices[0].min(vertices[1]).min(vertices[2]);
                let tmax = vertices[0].max(vertices[1]).max(vertices[2]);
                lo = lo.min(tmin);
                hi = hi.max(tmax);
                triangles.push(Triangle {
                    vertices,
                    medium: medium as u16,
                    aabb: Aabb::with_bounds(point(tmin), point(tmax)),
                    node_index: 0,
                });
            }
        }
        let size = if triangles.is_empty() {
            1.0
        } else {
            (hi - lo).max_element().max(f64::MIN_POSITIVE)
        };
        let bvh = if triangles.is_empty() {
            Bvh { nodes: Vec::new() }
        } else {
            Bvh::build(&mut triangles)
        };
        Self {
            triangles,
            bvh,
            medium_count,
            pad: size * 1e-9,
        }
    }

    /// Number of media (one more than the largest medium index given).
    pub fn medium_count(&self) -> usize {
        self.medium_count
    }

    /// Appends to `out` every crossing of the line `origin + t * dir` (`dir` unit length) with
    /// `t` in `[t_min, t_max]`, unsorted.
    pub fn crossings(
        &self,
        origin: DVec3,
        dir: DVec3,
        t_min: f64,
        t_max: f64,
        out: &mut Vec<Crossing>,
    ) {
        if self.triangles.is_empty() {
            return;
        }
        let (u, v) = perpendicular_basis(dir);
        let query = LineQuery {
            origin,
            inv_dir: dir.recip(),
            t_min,
            t_max,
            pad: self.pad,
        };
        for tri in self.bvh.traverse_iterator(&query, &self.triangles) {
            let rel = tri.vertices.map(|p| p - origin);
            let p2 = rel.map(|r| [r.dot(u), r.dot(v)]);
            if let Some(bary) = origin_in_triangle(p2) {
                let t = bary[0] * rel[0].dot(dir)
                    + bary[1] * rel[1].dot(dir)
                    + bary[2] * rel[2].dot(dir);
                if t >= t_min && t <= t_max {
                    out.push(Crossing {
                        t,
                        medium: tri.medium,
                    });
                }
            }
        }
    }

    /// Which media contain `p`, by the parity of crossings along a fixed oblique ray.
    pub fn containing_media(&self, p: DVec3, scratch: &mut Vec<Crossing>) -> Vec<bool> {
        scratch.clear();
        self.crossings(p, CONTAINMENT_DIR.normalize(), 0.0, f64::INFINITY, scratch);
        let mut inside = vec![false; self.medium_count];
        for c in scratch.iter() {
            inside[c.medium as usize] ^= true;
        }
        inside
    }
}

/// An oblique direction unlikely to be aligned with modelled geometry.
const CONTAINMENT_DIR: DVec3 = DVec3::new(
    0.5773502691896258,
    0.5773502691896258 + 1.3e-3,
    0.5773502691896258 - 2.9e-3,
);

fn point(v: DVec3) -> Point3<f64> {
    Point3::new(v.x, v.y, v.z)
}

/// An orthonormal pair perpendicular to unit `dir`; exactly the other two axes when `dir` is an
/// axis, so that axis-aligned lines project vertices without rounding.
pub(crate) fn perpendicular_basis(dir: DVec3) -> (DVec3, DVec3) {
    let zeros = dir.to_array().iter().filter(|c| **c == 0.0).count();
    let u = if zeros == 2 {
        if dir.x != 0.0 {
            DVec3::Y
        } else if dir.y != 0.0 {
            DVec3::Z
        } else {
            DVec3::X
        }
    } else {
        let a = dir.abs();
        let helper = if a.x <= a.y && a.x <= a.z {
            DVec3::X
        } else if a.y <= a.z {
            DVec3::Y
        } else {
            DVec3::Z
        };
        (helper - dir * dir.dot(helper)).normalize()
    };
    (u, dir.cross(u))
}

/// `a x b` for 2D points: the edge function of edge `a -> b` at the origin. Exactly
/// antisymmetric: `edge(b, a) == -edge(a, b)` in floating point.
fn edge(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

/// Whether an edge on which the origin lies exactly belongs to a counter-clockwise triangle
/// (top-left rule): edges going down, or horizontal edges going right.
fn owns_edge(a: [f64; 2], b: [f64; 2]) -> bool {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    dy < 0.0 || (dy == 0.0 && dx > 0.0)
}

/// Barycentric coordinates of the origin in the 2D triangle, if it lies inside under the
/// top-left rule; `None` outside or for a triangle seen edge-on.
fn origin_in_triangle(p: [[f64; 2]; 3]) -> Option<[f64; 3]> {
    let w = [edge(p[1], p[2]), edge(p[2], p[0]), edge(p[0], p[1])];
    let area = w[0] + w[1] + w[2];
    if area == 0.0 || !area.is_finite() {
        return None;
    }
    let ccw = area > 0.0;
    for k in 0..3 {
        let (a, b) = (p[(k + 1) % 3], p[(k + 2) % 3]);
        let wk = if ccw { w[k] } else { -w[k] };
        if wk < 0.0 {
            return None;
        }
        if wk == 0.0 {
            let owned = if ccw {
                owns_edge(a, b)
            } else {
                owns_edge(b, a)
            };
            if !owned {
                return None;
            }
        }
    }
    Some(w.map(|x| x / area))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Mesh;

    fn unit_cube() -> Mesh {
        // 8 corners of [0,1]^3, 12 outward triangles.
        let positions = (0..8)
            .map(|i| DVec3::new((i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64))
            .collect();
        let quads = [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ];
        let triangles = quads
            .iter()
            .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
            .collect();
        Mesh {
            positions,
            normals: Vec::new(),
            triangles,
        }
    }

    #[test]
    fn lines_through_edges_and_vertices_cross_a_closed_cube_twice() {
        let cube = unit_cube();
        let set = MeshSet::new([(0, &cube)]);
        let mut out = Vec::new();
        // Through the diagonal edge of a face's two triangles, through a cube vertex, along a face.
        let lines = [
            (DVec3::new(0.5, 0.5, -1.0), DVec3::Z),
            (DVec3::new(0.25, 0.25, -1.0), DVec3::Z),
            (DVec3::new(-1.0, -1.0, -1.0), DVec3::ONE.normalize()),
            (DVec3::new(0.0, 0.3, -1.0), DVec3::Z),
            (DVec3::new(0.5, -1.0, 0.5), DVec3::Y),
        ];
        for (o, d) in lines {
            out.clear();
            set.crossings(o, d, f64::NEG_INFINITY, f64::INFINITY, &mut out);
            assert!(out.len() % 2 == 0, "odd crossings {out:?} for line {o} {d}");
        }
        // A line through the interior crosses exactly twice.
        out.clear();
        set.crossings(
            DVec3::new(0.5, 0.5, -1.0),
            DVec3::Z,
            f64::NEG_INFINITY,
            f64::INFINITY,
            &mut out,
        );
        assert_eq!(out.len(), 2);
        let mut scratch = Vec::new();
        assert!(set.containing_media(DVec3::splat(0.5), &mut scratch)[0]);
        assert!(!set.containing_media(DVec3::splat(1.5), &mut scratch)[0]);
    }
}
