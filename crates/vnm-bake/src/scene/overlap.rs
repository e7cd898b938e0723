//! Whether an opaque surface reaches into a medium (a warning of [`super::Scene::validate`]): a
//! vertex of the surface clearly inside the medium (generalized winding number), or an edge of
//! either mesh crossing a triangle of the other (a floor plane through a cube has no vertex
//! inside it, but the cube's edges cross the floor). Touching is not cutting: a cube resting on a
//! floor, its face on the floor's plane, does not count. Sampled, so a big floor stays fast.

use glam::DVec3;

use crate::mesh::Mesh;
use crate::winding::WindingTree;

/// At most this many vertices, and this many edges of each mesh, are tested (evenly strided).
const MAX_SAMPLES: usize = 4096;

/// `|w|` above this is inside: clear of 1/2, so a vertex on the medium's surface (where `w` is
/// 1/2, give or take the tree's error) does not count.
const CLEARLY_INSIDE: f64 = 0.6;

/// Whether `surface` cuts into `medium`; `tree` is the medium's winding tree, built here on
/// first need and kept for the next surface.
pub(super) fn cuts_into(surface: &Mesh, medium: &Mesh, tree: &mut Option<WindingTree>) -> bool {
    let (Some((s_lo, s_hi)), Some((m_lo, m_hi))) = (surface.bounds(), medium.bounds()) else {
        return false;
    };
    let pad = 1e-9 * (s_hi - s_lo).max(m_hi - m_lo).max_element();
    let (lo, hi) = (s_lo.max(m_lo) - pad, s_hi.min(m_hi) + pad);
    if lo.cmpgt(hi).any() {
        return false;
    }
    let in_box = |p: DVec3| p.cmpge(lo).all() && p.cmple(hi).all();
    let vertices: Vec<DVec3> = surface
        .positions
        .iter()
        .copied()
        .filter(|p| in_box(*p))
        .collect();
    if !vertices.is_empty() {
        let tree = tree.get_or_insert_with(|| WindingTree::new(triangles(medium).collect()));
        if strided(&vertices).any(|p| tree.winding_number(*p).abs() > CLEARLY_INSIDE) {
            return true;
        }
    }
    edges_cross(surface, medium, lo, hi) || edges_cross(medium, surface, lo, hi)
}

fn triangles(mesh: &Mesh) -> impl Iterator<Item = [DVec3; 3]> + '_ {
    mesh.triangles
        .iter()
        .map(|t| t.map(|i| mesh.positions[i as usize]))
}

/// At most [`MAX_SAMPLES`] of `items`, evenly spread.
fn strided<T>(items: &[T]) -> impl Iterator<Item = &T> {
    let step = items.len().div_ceil(MAX_SAMPLES).max(1);
    items.iter().step_by(step)
}

/// Whether a sampled edge of `a` (among those meeting the box `lo..hi`) crosses a triangle of
/// `b`. `b`'s triangles in the box are bucketed in a uniform grid over it.
fn edges_cross(a: &Mesh, b: &Mesh, lo: DVec3, hi: DVec3) -> bool {
    let meets = |p: DVec3, q: DVec3| p.min(q).cmple(hi).all() && p.max(q).cmpge(lo).all();
    let targets: Vec<[DVec3; 3]> = triangles(b)
        .filter(|t| {
            let (t_lo, t_hi) = (t[0].min(t[1]).min(t[2]), t[0].max(t[1]).max(t[2]));
            meets(t_lo, t_hi)
        })
        .collect();
    let edges: Vec<(DVec3, DVec3)> = triangles(a)
        .flat_map(|[p, q, r]| [(p, q), (q, r), (r, p)])
        .filter(|(p, q)| meets(*p, *q))
        .collect();
    if targets.is_empty() || edges.is_empty() {
        return false;
    }
    let grid = Buckets::new(&targets, lo, hi);
    let mut seen = vec![usize::MAX; targets.len()];
    let crossed = strided(&edges).enumerate().any(|(k, (p, q))| {
        let mut crossed = false;
        grid.visit(p.min(*q), p.max(*q), |i| {
            if seen[i] != k {
                seen[i] = k;
                crossed = crossed || segment_crosses_triangle(*p, *q, &targets[i]);
            }
        });
        crossed
    });
    crossed
}

/// Triangles bucketed by the cells of an `n`³ grid over a box that their bounds meet.
struct Buckets {
    lo: DVec3,
    cell: DVec3,
    n: usize,
    cells: Vec<Vec<usize>>,
}

impl Buckets {
    fn new(triangles: &[[DVec3; 3]], lo: DVec3, hi: DVec3) -> Self {
        let n = ((triangles.len() as f64 / 2.0).cbrt().ceil() as usize).clamp(1, 32);
        let cell = ((hi - lo) / n as f64).max(DVec3::splat(f64::MIN_POSITIVE));
        let mut grid = Self {
            lo,
            cell,
            n,
            cells: vec![Vec::new(); n * n * n],
        };
        for (i, t) in triangles.iter().enumerate() {
            let (t_lo, t_hi) = (t[0].min(t[1]).min(t[2]), t[0].max(t[1]).max(t[2]));
            let (a, b) = (grid.index(t_lo), grid.index(t_hi));
            for z in a[2]..=b[2] {
                for y in a[1]..=b[1] {
                    for x in a[0]..=b[0] {
                        grid.cells[x + n * (y + n * z)].push(i);
                    }
                }
            }
        }
        grid
    }

    /// The cell holding `p`, clamped to the grid.
    fn index(&self, p: DVec3) -> [usize; 3] {
        let f = ((p - self.lo) / self.cell).floor();
        let top = (self.n - 1) as f64;
        f.to_array().map(|c| c.clamp(0.0, top) as usize)
    }

    /// Calls `f` with every triangle in the cells that the box `lo..hi` meets (a triangle may
    /// come more than once).
    fn visit(&self, lo: DVec3, hi: DVec3, mut f: impl FnMut(usize)) {
        let (a, b) = (self.index(lo), self.index(hi));
        for z in a[2]..=b[2] {
            for y in a[1]..=b[1] {
                for x in a[0]..=b[0] {
                    for i in &self.cells[x + self.n * (y + self.n * z)] {
                        f(*i);
                    }
                }
            }
        }
    }
}

/// Whether the segment `p..q` passes through the inside of triangle `t`, clear of its ends and
/// of the triangle's edges (Möller–Trumbore); a segment in the triangle's plane does not.
fn segment_crosses_triangle(p: DVec3, q: DVec3, t: &[DVec3; 3]) -> bool {
    const MARGIN: f64 = 1e-7;
    let d = q - p;
    let (e1, e2) = (t[1] - t[0], t[2] - t[0]);
    let h = d.cross(e2);
    let det = e1.dot(h);
    let scale = d.length() * e1.length() * e2.length();
    // Parallel, in the triangle's plane, or NaN.
    if det.abs() <= 1e-12 * scale || det.is_nan() {
        return false;
    }
    let s = p - t[0];
    let u = s.dot(h) / det;
    let c = s.cross(e1);
    let v = d.dot(c) / det;
    let along = e2.dot(c) / det;
    u > MARGIN && v > MARGIN && u + v < 1.0 - MARGIN && along > MARGIN && along < 1.0 - MARGIN
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes::cuboid;

    /// A square sheet at height `y` spanning `-r..r` in x and z (two triangles, facing up).
    fn sheet(y: f64, r: f64) -> Mesh {
        Mesh {
            positions: vec![
                DVec3::new(-r, y, -r),
                DVec3::new(r, y, -r),
                DVec3::new(r, y, r),
                DVec3::new(-r, y, r),
            ],
            normals: Vec::new(),
            triangles: vec![[0, 2, 1], [0, 3, 2]],
        }
    }

    #[test]
    fn planes_through_beside_and_under_a_cube() {
        let cube = cuboid(DVec3::splat(-1.0), DVec3::splat(1.0), 1);
        let cuts = |m: &Mesh| cuts_into(m, &cube, &mut None);
        // Through the middle: no vertex inside, the cube's edges cross it.
        assert!(cuts(&sheet(0.0, 5.0)));
        // A small sheet wholly inside: its vertices are.
        assert!(cuts(&sheet(0.3, 0.5)));
        // Touching the bottom face (a cube resting on a floor), and below it.
        assert!(!cuts(&sheet(-1.0, 5.0)));
        assert!(!cuts(&sheet(-1.5, 5.0)));
        // A slab the cube sinks into, and one it rests on.
        let sunk = cuboid(DVec3::new(-3.0, -2.0, -3.0), DVec3::new(3.0, -0.5, 3.0), 1);
        assert!(cuts(&sunk));
        let under = cuboid(DVec3::new(-3.0, -2.0, -3.0), DVec3::new(3.0, -1.0, 3.0), 1);
        assert!(!cuts(&under));
        // A thin rod through the cube, its ends outside.
        let rod = cuboid(
            DVec3::new(-3.0, -0.05, -0.05),
            DVec3::new(3.0, 0.05, 0.05),
            1,
        );
        assert!(cuts(&rod));
    }
}
