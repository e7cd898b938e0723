//! First hits of rays with the exterior triangles (the surface the light and camera passes
//! rasterise), over a BVH from the `bvh` crate; for the reference.

use bvh::aabb::{Aabb, Bounded};
use bvh::bounding_hierarchy::BHShape;
use bvh::bvh::Bvh;
use glam::DVec3;
use nalgebra::{Point3, Vector3};

struct Triangle {
    vertices: [DVec3; 3],
    normals: [DVec3; 3],
    medium: u32,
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

/// A ray's first crossing of the exterior surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Distance along the (unit) ray.
    pub t: f64,
    /// World position.
    pub point: DVec3,
    /// Interpolated unit shading normal.
    pub normal: DVec3,
    /// Medium of the triangle.
    pub medium: u32,
}

/// The exterior triangles of a bake with a BVH.
pub struct SurfaceTracer {
    triangles: Vec<Triangle>,
    bvh: Option<Bvh<f64, 3>>,
}

fn point(p: DVec3) -> Point3<f64> {
    Point3::new(p.x, p.y, p.z)
}

impl SurfaceTracer {
    /// The exterior triangles of `bake` (vertex normals as the GPU uses them).
    pub fn new(bake: &vnm_bake::Bake) -> crate::Result<Self> {
        let (vertices, indices) = crate::scene_gpu::mesh_arrays(bake)?;
        let mut triangles: Vec<Triangle> = indices
            .chunks_exact(3)
            .map(|t| {
                let v = [0, 1, 2]
                    .map(|k| glam::Vec3::from(vertices[t[k] as usize].position).as_dvec3());
                let n =
                    [0, 1, 2].map(|k| glam::Vec3::from(vertices[t[k] as usize].normal).as_dvec3());
                let (lo, hi) = (v[0].min(v[1]).min(v[2]), v[0].max(v[1]).max(v[2]));
                let pad = (hi - lo).max_element() * 1e-9 + 1e-12;
                Triangle {
                    vertices: v,
                    normals: n,
                    medium: vertices[t[0] as usize].medium,
                    aabb: Aabb::with_bounds(point(lo - pad), point(hi + pad)),
                    node_index: 0,
                }
            })
            .collect();
        let bvh = (!triangles.is_empty()).then(|| Bvh::build(&mut triangles));
        Ok(Self { triangles, bvh })
    }

    /// The nearest crossing of `origin + t dir` (`dir` unit) with `t > 0`.
    pub fn first_hit(&self, origin: DVec3, dir: DVec3) -> Option<Hit> {
        let bvh = self.bvh.as_ref()?;
        let ray = bvh::ray::Ray::new(point(origin), Vector3::new(dir.x, dir.y, dir.z));
        let mut best: Option<(f64, f64, f64, &Triangle)> = None;
        for tri in bvh.traverse(&ray, &self.triangles) {
            if let Some((t, u, v)) = intersect(origin, dir, &tri.vertices) {
                if best.is_none_or(|b| t < b.0) {
                    best = Some((t, u, v, tri));
                }
            }
        }
        best.map(|(t, u, v, tri)| {
            let n = tri.normals[0] * (1.0 - u - v) + tri.normals[1] * u + tri.normals[2] * v;
            Hit {
                t,
                point: origin + dir * t,
                normal: n.try_normalize().unwrap_or(DVec3::Y),
                medium: tri.medium,
            }
        })
    }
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
