//! The one mesh ray tracer of vnm, over compact BVHs ([`line_bvh`]), built once per tracer: every
//! crossing of a line with the meshes (inside/outside tests, the `exact` LUT method, the exact
//! tau of the CPU reference) and the first hit of a ray with the exterior surface, with the
//! shading normal the GPU interpolates (the CPU reference's camera and light rays).
//!
//! Crossings are watertight. A line is projected onto the plane perpendicular to its direction;
//! each triangle becomes a 2D triangle and the line hits it when the origin lies inside. Edge
//! functions are computed so that a shared edge gives exactly opposite values in its two
//! triangles, and points exactly on an edge or a vertex are assigned by a top-left rule, so a
//! line through an edge or a vertex of a closed mesh crosses it exactly once (or, at a
//! silhouette, zero or two times). Parity along a line is therefore exact for closed meshes
//! whatever the alignment of the line with the mesh. Each crossing also carries the triangle it
//! crossed and the side it crossed from ([`Crossing::winding`]), so that signed counts (winding
//! numbers) and per-triangle queries can be built on the same traversal.

mod line_bvh;

use glam::{DVec3, Vec3};

use crate::bake::Bake;
use crate::error::Result;
use crate::inside::{counted_inside, InsideRule};
use crate::mesh::Mesh;
use crate::scene::Scene;
use line_bvh::{Line, LineBvh};

/// One triangle of one medium.
#[derive(Clone, Copy, Debug)]
struct Triangle {
    vertices: [DVec3; 3],
    medium: u16,
    /// Its index among the tracer's triangles ([`Crossing::triangle`]).
    id: u32,
}

/// An exterior triangle with the shading data of its vertices.
#[derive(Clone, Copy, Debug)]
struct ExteriorTriangle {
    /// Index into the tracer's triangles.
    triangle: u32,
    /// Unit shading normals of the three vertices.
    normals: [DVec3; 3],
    /// Medium of the triangle's first vertex (the GPU's flat-interpolated medium).
    medium: u32,
}

/// A crossing of a line with a triangle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Crossing {
    /// Signed distance from the line origin, in scene units.
    pub t: f64,
    /// The triangle crossed: its index among the triangles of every medium, media in order
    /// (the order of [`crate::bake::BakedMesh::triangles`]).
    pub triangle: u32,
    /// Index of the medium whose mesh was crossed.
    pub medium: u16,
    /// `+1` where the line runs along the triangle's normal (it leaves a mesh wound
    /// counter-clockwise seen from outside), `-1` where it runs against it (it enters). Summed
    /// over the crossings past a point of a line, this counts how many times a closed,
    /// outward-wound mesh winds around the point.
    pub winding: i8,
}

/// A ray's first crossing of the exterior surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Distance along the (unit) ray.
    pub t: f64,
    /// World position.
    pub point: DVec3,
    /// Interpolated unit shading normal ([`crate::bake::BakedMesh::shading_vertices`]).
    pub normal: DVec3,
    /// Medium of the triangle (of its first vertex, as the GPU reads it).
    pub medium: u32,
    /// The triangle hit (as in [`Crossing::triangle`]).
    pub triangle: u32,
    /// Where on it: the weights of its second and third vertices (the first's is
    /// `1 - u - v`), as the shading normal is interpolated.
    pub barycentric: [f64; 2],
}

/// The triangles of every medium with a BVH over them for line crossings, and the exterior
/// (rendered) triangles with a second BVH for first hits.
///
/// Built once (from a [`Scene`]'s meshes for the bake, from a [`Bake`] for the renderers) and
/// shared by any number of threads: queries take `&self` and caller-owned scratch space.
pub struct MeshTracer {
    /// Every triangle, in leaf order under its BVH.
    triangles: LineBvh<Triangle>,
    /// Position of each triangle (by id) among `triangles`' items.
    slot: Vec<u32>,
    medium_count: usize,
    exterior: LineBvh<ExteriorTriangle>,
    /// Per medium, how it decides inside/outside ([`crate::inside`]): the signed crossing count
    /// (oriented closed meshes), crossing parity (closed ones with flipped triangles) or a
    /// winding-number tree (open ones).
    rules: Vec<InsideRule>,
}

impl MeshTracer {
    /// A tracer over `(medium index, mesh)` pairs, for crossings only (it has no exterior
    /// surface: [`MeshTracer::first_hit`] finds nothing). Triangle ids follow the pairs' order.
    pub fn new<'a>(meshes: impl IntoIterator<Item = (usize, &'a Mesh)>) -> Self {
        let mut medium_count = 0;
        let mut triangles = Vec::new();
        for (medium, mesh) in meshes {
            medium_count = medium_count.max(medium + 1);
            triangles.extend(
                mesh.triangles
                    .iter()
                    .map(|t| (t.map(|i| mesh.positions[i as usize]), medium as u16)),
            );
        }
        Self::build(triangles, medium_count)
    }

    /// A tracer over `(index, mesh)` pairs whose every triangle is a surface a ray can hit
    /// ([`MeshTracer::first_hit`]; the hit's `medium` is the pair's index), with the meshes'
    /// normals interpolated (the face normal where a mesh has none): the opaque surfaces of a
    /// scene, which the renderers' references cast rays against.
    pub fn from_surfaces<'a>(meshes: impl IntoIterator<Item = (usize, &'a Mesh)>) -> Self {
        let meshes: Vec<(usize, &Mesh)> = meshes.into_iter().collect();
        let mut tracer = Self::new(meshes.iter().copied());
        let mut exterior = Vec::new();
        for (index, mesh) in &meshes {
            for t in &mesh.triangles {
                let v = t.map(|i| mesh.positions[i as usize]);
                let face = (v[1] - v[0]).cross(v[2] - v[0]).normalize_or(DVec3::Y);
                let normals =
                    t.map(|i| mesh.normals.get(i as usize).map_or(face, |n| n.as_dvec3()));
                let (lo, hi) = (v[0].min(v[1]).min(v[2]), v[0].max(v[1]).max(v[2]));
                let pad = (hi - lo).max_element() * 1e-9 + 1e-12;
                let shading = ExteriorTriangle {
                    triangle: exterior.len() as u32,
                    normals,
                    medium: *index as u32,
                };
                exterior.push((shading, lo - pad, hi + pad));
            }
        }
        tracer.exterior = LineBvh::build(&exterior, 0.0);
        tracer
    }

    /// A tracer over the media of `scene`, for crossings only (the bake's, before it knows which
    /// triangles face the exterior).
    pub fn from_scene(scene: &Scene) -> Self {
        Self::new(scene.media.iter().enumerate().map(|(i, m)| (i, &m.mesh)))
    }

    /// A tracer over the meshes of `bake`, exterior surface included: what the renderers need
    /// for exact ray queries. Fails on a mesh whose attributes do not match its triangles (see
    /// [`crate::bake::BakedMesh::shading_vertices`]).
    pub fn from_bake(bake: &Bake) -> Result<Self> {
        let mesh = &bake.mesh;
        let vertices = mesh.shading_vertices()?;
        let position = |i: u32| Vec3::from(mesh.positions[i as usize]).as_dvec3();
        let triangles = mesh
            .triangles
            .iter()
            .zip(&mesh.triangle_medium)
            .map(|(t, m)| (t.map(position), *m as u16))
            .collect();
        let mut tracer = Self::build(triangles, bake.media.len());
        let exterior: Vec<(ExteriorTriangle, DVec3, DVec3)> = mesh
            .exterior_triangles()
            .map(|(id, t)| {
                let v = t.map(position);
                let (lo, hi) = (v[0].min(v[1]).min(v[2]), v[0].max(v[1]).max(v[2]));
                let pad = (hi - lo).max_element() * 1e-9 + 1e-12;
                let shading = ExteriorTriangle {
                    triangle: id as u32,
                    normals: t.map(|i| Vec3::from(vertices[i as usize].normal).as_dvec3()),
                    medium: vertices[t[0] as usize].medium,
                };
                (shading, lo - pad, hi + pad)
            })
            .collect();
        tracer.exterior = LineBvh::build(&exterior, 0.0);
        Ok(tracer)
    }

    /// The tracer over `(vertices, medium)` triangles, without an exterior surface.
    fn build(triangles: Vec<([DVec3; 3], u16)>, medium_count: usize) -> Self {
        let (mut lo, mut hi) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
        let boxed: Vec<(Triangle, DVec3, DVec3)> = triangles
            .into_iter()
            .enumerate()
            .map(|(id, (vertices, medium))| {
                let [a, b, c] = vertices;
                let (tmin, tmax) = (a.min(b).min(c), a.max(b).max(c));
                lo = lo.min(tmin);
                hi = hi.max(tmax);
                let triangle = Triangle {
                    vertices,
                    medium,
                    id: id as u32,
                };
                (triangle, tmin, tmax)
            })
            .collect();
        // Every box is padded by this, relative to the scene size, so that the box tests never
        // lose a triangle the line touches.
        let size = if boxed.is_empty() {
            1.0
        } else {
            (hi - lo).max_element().max(f64::MIN_POSITIVE)
        };
        let rules = (0..medium_count)
            .map(|m| {
                let tris: Vec<[DVec3; 3]> = boxed
                    .iter()
                    .filter(|(t, _, _)| t.medium as usize == m)
                    .map(|(t, _, _)| t.vertices)
                    .collect();
                InsideRule::for_triangles(tris)
            })
            .collect();
        let triangles = LineBvh::build(&boxed, size * 1e-9);
        let mut slot = vec![0u32; boxed.len()];
        for (at, t) in triangles.items().iter().enumerate() {
            slot[t.id as usize] = at as u32;
        }
        Self {
            triangles,
            slot,
            medium_count,
            exterior: LineBvh::build(&[], 0.0),
            rules,
        }
    }

    /// Number of media (one more than the largest medium index given).
    pub fn medium_count(&self) -> usize {
        self.medium_count
    }

    /// Number of triangles (of every medium).
    pub fn triangle_count(&self) -> usize {
        self.slot.len()
    }

    /// The vertices and the medium of triangle `id` (as in [`Crossing::triangle`]).
    pub fn triangle(&self, id: u32) -> ([DVec3; 3], u16) {
        let t = &self.triangles.items()[self.slot[id as usize] as usize];
        (t.vertices, t.medium)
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
        let (u, v) = perpendicular_basis(dir);
        let line = Line::new(origin, dir, t_min, t_max);
        self.triangles.for_each_on(&line, |triangle| {
            let rel = triangle.vertices.map(|p| p - origin);
            let p2 = rel.map(|r| [r.dot(u), r.dot(v)]);
            if let Some((bary, along)) = origin_in_triangle(p2) {
                let t = bary[0] * rel[0].dot(dir)
                    + bary[1] * rel[1].dot(dir)
                    + bary[2] * rel[2].dot(dir);
                if t >= t_min && t <= t_max {
                    out.push(Crossing {
                        t,
                        triangle: triangle.id,
                        medium: triangle.medium,
                        winding: if along { 1 } else { -1 },
                    });
                }
            }
        });
    }

    /// Which media contain `p` by the winding rule: the signed count (or, for a closed mesh
    /// with flipped triangles, the parity) of crossings along a fixed oblique ray for closed
    /// meshes, the generalized winding number for open ones ([`MeshTracer::open_contains`]).
    pub fn containing_media(&self, p: DVec3, scratch: &mut Vec<Crossing>) -> Vec<bool> {
        let counts = self.closed_counts(p, scratch);
        (0..self.medium_count)
            .map(|m| match self.rules[m].tree() {
                Some(tree) => tree.contains(p),
                None => counted_inside(counts[m]),
            })
            .collect()
    }

    /// Which media contain `front` and `back`, two points just either side of triangle `tri`
    /// of medium `own` (closer to it than to any other triangle), as [`Self::containing_media`]
    /// at each. An open `own` medium's winding number is asked once: at `back` it is the value
    /// at `front` less the triangle's own jump (its solid angles at the two points), since the
    /// other triangles' contributions are continuous across it. That halves the exterior-face
    /// test on open scans, which is most of their bake.
    pub(crate) fn containing_media_beside(
        &self,
        own: usize,
        tri: &[DVec3; 3],
        (front, back): (DVec3, DVec3),
        scratch: &mut Vec<Crossing>,
    ) -> (Vec<bool>, Vec<bool>) {
        let (front_counts, back_counts) = (
            self.closed_counts(front, scratch),
            self.closed_counts(back, scratch),
        );
        let mut front_in = Vec::with_capacity(self.medium_count);
        let mut back_in = Vec::with_capacity(self.medium_count);
        for m in 0..self.medium_count {
            let (f, b) = match self.rules[m].tree() {
                Some(tree) if m == own => {
                    let w_front = tree.winding_number(front);
                    let jump = (crate::winding::solid_angle(tri, front)
                        - crate::winding::solid_angle(tri, back))
                        / (4.0 * std::f64::consts::PI);
                    let w_back = w_front - jump;
                    // Near the threshold (an open boundary) the tree decides at `back` itself,
                    // so that the shortcut never changes an answer the tree would give.
                    let w_back = if (w_back.abs() - 0.5).abs() < BESIDE_MARGIN {
                        tree.winding_number(back)
                    } else {
                        w_back
                    };
                    (w_front.abs() > 0.5, w_back.abs() > 0.5)
                }
                Some(tree) => (tree.contains(front), tree.contains(back)),
                None => (
                    counted_inside(front_counts[m]),
                    counted_inside(back_counts[m]),
                ),
            };
            front_in.push(f);
            back_in.push(b);
        }
        (front_in, back_in)
    }

    /// The crossing counts of each closed medium along the containment ray from `p` (zeros,
    /// with no ray cast, when every medium is open: their trees decide).
    fn closed_counts(&self, p: DVec3, scratch: &mut Vec<Crossing>) -> Vec<i32> {
        let mut counts = vec![0i32; self.medium_count];
        if self.all_open() {
            return counts;
        }
        scratch.clear();
        self.crossings(p, CONTAINMENT_DIR.normalize(), 0.0, f64::INFINITY, scratch);
        for c in scratch.iter() {
            self.step(c, &mut counts);
        }
        counts
    }

    /// Updates `counts` (one per medium, 0 before the first crossing of a line) at crossing `c`:
    /// afterwards a closed medium `m` contains the points past `c` iff `counts[m] != 0`.
    pub(crate) fn step(&self, c: &Crossing, counts: &mut [i32]) {
        let m = c.medium as usize;
        self.rules[m].step(&mut counts[m], c.winding);
    }

    /// Whether any medium's mesh is open.
    pub fn has_open(&self) -> bool {
        self.rules.iter().any(|r| r.tree().is_some())
    }

    /// Whether every medium's mesh is open (then crossing counts are never read).
    pub fn all_open(&self) -> bool {
        self.medium_count > 0 && self.rules.iter().all(|r| r.tree().is_some())
    }

    /// Whether medium `m`'s mesh is open (and so decided by its winding number).
    pub fn is_open(&self, m: usize) -> bool {
        self.rules.get(m).is_some_and(|r| r.tree().is_some())
    }

    /// Whether medium `m`'s mesh is closed with flipped triangles, so that its inside is the
    /// crossing parity rather than the signed crossing count (`inside`).
    pub fn is_parity(&self, m: usize) -> bool {
        self.rules
            .get(m)
            .is_some_and(|r| matches!(r, InsideRule::Parity))
    }

    /// `|w(p)| > 1/2` for medium `m` when its mesh is open; `None` for a closed mesh.
    pub fn open_contains(&self, m: usize, p: DVec3) -> Option<bool> {
        self.rules.get(m)?.tree().map(|w| w.contains(p))
    }

    /// A lattice of medium `m`'s winding number over `cells` cubes of edge `step` from
    /// `origin`, when its mesh is open.
    pub fn open_lattice(
        &self,
        m: usize,
        origin: DVec3,
        step: f64,
        cells: [u32; 3],
    ) -> Option<crate::winding::WindingLattice> {
        let tree = self.rules.get(m)?.tree()?;
        Some(crate::winding::WindingLattice::new(
            tree, origin, step, cells,
        ))
    }

    /// The nearest crossing of `origin + t dir` (`dir` unit) with `t > 0` and an exterior
    /// triangle (either side), with the shading normal interpolated as the GPU does; `None`
    /// when the ray misses, or for a tracer built without an exterior surface.
    pub fn first_hit(&self, origin: DVec3, dir: DVec3) -> Option<Hit> {
        let line = Line::new(origin, dir, 0.0, f64::INFINITY);
        let (t, (u, v, tri)) = self.exterior.nearest(line, |tri| {
            let (vertices, _) = self.triangle(tri.triangle);
            intersect(origin, dir, &vertices).map(|(t, u, v)| (t, (u, v, *tri)))
        })?;
        let n = tri.normals[0] * (1.0 - u - v) + tri.normals[1] * u + tri.normals[2] * v;
        Some(Hit {
            t,
            point: origin + dir * t,
            normal: n.try_normalize().unwrap_or(DVec3::Y),
            medium: tri.medium,
            triangle: tri.triangle,
            barycentric: [u, v],
        })
    }
}

/// Within this of the threshold 1/2, [`MeshTracer::containing_media_beside`] asks the winding
/// tree at the second point instead of deriving it from the first (the derivation is off by
/// the other triangles' change over the two points' distance, and the tree by up to 0.0082).
const BESIDE_MARGIN: f64 = 0.1;

/// An oblique direction unlikely to be aligned with modelled geometry.
const CONTAINMENT_DIR: DVec3 = DVec3::new(
    0.5773502691896258,
    0.5773502691896258 + 1.3e-3,
    0.5773502691896258 - 2.9e-3,
);

/// An orthonormal pair perpendicular to unit `dir`; exactly the other two axes when `dir` is an
/// axis, so that axis-aligned lines project vertices without rounding. `(u, v, dir)` is
/// right-handed.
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
/// top-left rule, and whether the triangle is counter-clockwise (in the basis of
/// [`perpendicular_basis`]: its normal points along the line); `None` outside or for a triangle
/// seen edge-on.
fn origin_in_triangle(p: [[f64; 2]; 3]) -> Option<([f64; 3], bool)> {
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
    Some((w.map(|x| x / area), ccw))
}

/// Two-sided Möller–Trumbore: `(t, u, v)` of a hit with `t > 0`.
fn intersect(o: DVec3, d: DVec3, v: &[DVec3; 3]) -> Option<(f64, f64, f64)> {
    let (e1, e2) = (v[1] - v[0], v[2] - v[0]);
    let p = d.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-300 {
        return None;
    }
    let inv = 1.0 / det;
    let s = o - v[0];
    let u = s.dot(p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let w = d.dot(q) * inv;
    if w < 0.0 || u + w > 1.0 {
        return None;
    }
    let t = e2.dot(q) * inv;
    (t > 0.0).then_some((t, u, w))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes::cuboid;

    /// An icosphere with the triangles above `cut` removed (an open mesh).
    fn open_sphere(centre: DVec3, radius: f64, cut: f64) -> crate::mesh::Mesh {
        let mut m = crate::shapes::icosphere(centre, radius, 3);
        let positions = m.positions.clone();
        m.triangles
            .retain(|t| t.iter().map(|i| positions[*i as usize].y).sum::<f64>() / 3.0 < cut);
        m
    }

    /// The one-query shortcut of the exterior-face test gives, for every triangle of two open
    /// media (one inside the other, each with a hole; points near the holes' rims sit near the
    /// threshold) and a closed one, the answers of two full queries.
    #[test]
    fn containing_media_beside_answers_as_two_queries() {
        let outer = open_sphere(DVec3::ZERO, 1.0, 0.8);
        let inner = open_sphere(DVec3::new(0.1, 0.0, 0.0), 0.5, 0.3);
        let closed = cuboid(DVec3::splat(-0.2), DVec3::splat(0.2), 2);
        let meshes = [(0, &outer), (1, &inner), (2, &closed)];
        let set = MeshTracer::new(meshes);
        assert!(set.is_open(0) && set.is_open(1) && !set.is_open(2));
        let mut scratch = Vec::new();
        let mut checked = 0;
        for (medium, mesh) in meshes {
            for t in &mesh.triangles {
                let tri = t.map(|i| mesh.positions[i as usize]);
                let n = (tri[1] - tri[0]).cross(tri[2] - tri[0]).normalize();
                let c = (tri[0] + tri[1] + tri[2]) / 3.0;
                let (front, back) = (c + n * 1e-5, c - n * 1e-5);
                let beside = set.containing_media_beside(medium, &tri, (front, back), &mut scratch);
                let full = (
                    set.containing_media(front, &mut scratch),
                    set.containing_media(back, &mut scratch),
                );
                assert_eq!(beside, full, "medium {medium}, triangle {tri:?}");
                checked += 1;
            }
        }
        assert!(checked > 1000, "{checked} triangles");
    }

    #[test]
    fn lines_through_edges_and_vertices_cross_a_closed_cube_twice() {
        let cube = cuboid(DVec3::ZERO, DVec3::ONE, 1);
        let set = MeshTracer::new([(0, &cube)]);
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
            // A closed mesh is entered as often as it is left.
            assert_eq!(out.iter().map(|c| c.winding as i32).sum::<i32>(), 0);
        }
        // A line through the interior crosses exactly twice: in through the bottom, out through
        // the top, each on a triangle of the face it passes.
        out.clear();
        set.crossings(
            DVec3::new(0.5, 0.5, -1.0),
            DVec3::Z,
            f64::NEG_INFINITY,
            f64::INFINITY,
            &mut out,
        );
        out.sort_by(|a, b| a.t.total_cmp(&b.t));
        assert_eq!(out.len(), 2);
        assert_eq!((out[0].winding, out[1].winding), (-1, 1));
        for (c, z) in out.iter().zip([0.0, 1.0]) {
            assert_eq!(c.t, 1.0 + z);
            let (v, medium) = set.triangle(c.triangle);
            assert!(v.iter().all(|p| p.z == z), "{c:?} crossed {v:?}");
            assert_eq!(medium, 0);
        }
        let mut scratch = Vec::new();
        assert!(set.containing_media(DVec3::splat(0.5), &mut scratch)[0]);
        assert!(!set.containing_media(DVec3::splat(1.5), &mut scratch)[0]);
        // No exterior surface without a bake.
        assert_eq!(set.first_hit(DVec3::new(0.5, 0.5, -1.0), DVec3::Z), None);
    }
}
