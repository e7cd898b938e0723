//! Each medium's signed distance at the voxel corners ([`MediumFields`]): what a volume
//! renderer's ray-march samples (trilinearly, between the corners) to find where a medium
//! begins and ends to a fraction of a voxel, which the labels (one medium per voxel, decided at
//! its centre) cannot (docs/DECISIONS.md, "The ray-march samples per-medium distance fields").
//!
//! The sign is the medium's own inside rule ([`crate::inside`]: the same three-line vote as the
//! labels for closed meshes, the winding number for open ones), before any other medium
//! overrides it; the magnitude, within [`FIELD_BAND_VOXELS`] of its triangles, is the distance to
//! the nearest triangle's plane (the distance itself, except outside an edge, which it keeps
//! sharp), and that value beyond.

use glam::DVec3;
use rayon::prelude::*;

use crate::bake::Bake;
use crate::error::Result;
use crate::grid::Grid;
use crate::lut::pairs::PairTracer;
use crate::surface::closest_point_on_triangle;
use crate::trace::MeshTracer;
use crate::voxelize::inside_votes;
use crate::winding::WindingLattice;

/// Distances are computed up to this many voxels from a medium's surface and clamped to it
/// beyond: every corner of a voxel the surface passes through lies within `sqrt(3)` voxels of
/// it, so trilinear interpolation inside such a voxel reads computed corner values.
pub const FIELD_BAND_VOXELS: f32 = 2.0;

/// Per medium, the signed distance to its mesh at every voxel corner, in voxels: negative
/// inside by the medium's own rule (other media not applied), within [`FIELD_BAND_VOXELS`] of
/// its triangles the distance to the nearest one's plane (see `unsigned_band`),
/// `+-FIELD_BAND_VOXELS` beyond.
#[derive(Clone, Debug, PartialEq)]
pub struct MediumFields {
    /// Corners along x, y, z: one more than the grid's voxels.
    pub corner_dims: [u32; 3],
    /// Per medium in painter's order, the corners' distances, x fastest.
    pub distance: Vec<Vec<f32>>,
}

impl MediumFields {
    /// The fields of `bake`'s meshes on its grid (rayon). Fails where [`MeshTracer::from_bake`]
    /// does: a mesh whose attributes do not match its triangles.
    pub fn from_bake(bake: &Bake) -> Result<Self> {
        let meshes = MeshTracer::from_bake(bake)?;
        let triangles: Vec<([DVec3; 3], u16)> = (0..meshes.triangle_count() as u32)
            .map(|id| meshes.triangle(id))
            .collect();
        Ok(Self::new(&bake.grid, &meshes, &triangles, &[]))
    }

    /// [`Self::from_bake`] from the meshes of a pair tracer of `bake`, which holds them already,
    /// and the sign of each open medium from the tracer's winding lattice, whose corners are
    /// the voxel corners: the tree's value there rounded to f32, so a corner's side differs
    /// from [`Self::from_bake`]'s only where `|w|` lies within 3e-8 of 1/2.
    pub fn from_pair_tracer(bake: &Bake, tracer: &PairTracer) -> Self {
        let meshes = tracer.meshes();
        let triangles: Vec<([DVec3; 3], u16)> = (0..meshes.triangle_count() as u32)
            .map(|id| meshes.triangle(id))
            .collect();
        Self::new(&bake.grid, meshes, &triangles, tracer.winding_lattices())
    }

    /// The fields of the media of `meshes` (its `triangles`, with their media) on `grid`; an
    /// open medium with a lattice in `lattices` (on `grid`'s corners) takes its sign from the
    /// lattice's corner values, the others from the winding tree.
    pub(crate) fn new(
        grid: &Grid,
        meshes: &MeshTracer,
        triangles: &[([DVec3; 3], u16)],
        lattices: &[Option<WindingLattice>],
    ) -> Self {
        let corner_dims = grid.dims.map(|d| d + 1);
        let corners = corner_dims.iter().map(|d| *d as usize).product::<usize>();
        let votes = inside_votes(grid, meshes, 0.0, corner_dims);
        let distance = (0..meshes.medium_count())
            .map(|m| {
                let own: Vec<[DVec3; 3]> = triangles
                    .iter()
                    .filter(|(_, medium)| *medium as usize == m)
                    .map(|(t, _)| *t)
                    .collect();
                let mut field = unsigned_band(grid, corner_dims, &own);
                let open = meshes.is_open(m);
                let on_corners = lattices.get(m).and_then(Option::as_ref).filter(|l| {
                    l.corner_dims() == corner_dims.map(|d| d as usize)
                        && l.origin() == grid.origin()
                        && l.step() == grid.voxel_size
                });
                field.par_iter_mut().enumerate().for_each(|(i, d)| {
                    let inside = if let Some(lattice) = on_corners {
                        lattice.corner_values()[i].abs() > 0.5
                    } else if open {
                        let p = corner_point(grid, corner_coords(i, corner_dims));
                        meshes.open_contains(m, p).unwrap_or(false)
                    } else {
                        votes[m * corners + i].load(std::sync::atomic::Ordering::Relaxed) >= 2
                    };
                    if inside {
                        *d = -*d;
                    }
                });
                field
            })
            .collect();
        Self {
            corner_dims,
            distance,
        }
    }
}

/// Coordinates of corner `i` of a lattice of `dims` corners, x fastest.
fn corner_coords(i: usize, dims: [u32; 3]) -> [u32; 3] {
    let (nx, ny) = (dims[0] as usize, dims[1] as usize);
    [
        (i % nx) as u32,
        ((i / nx) % ny) as u32,
        (i / (nx * ny)) as u32,
    ]
}

/// World position of voxel corner `c`.
fn corner_point(grid: &Grid, c: [u32; 3]) -> DVec3 {
    grid.origin() + DVec3::new(c[0] as f64, c[1] as f64, c[2] as f64) * grid.voxel_size
}

/// Two triangles this close (voxels) to a corner are equally near: its nearest point is an edge
/// or a vertex they share.
const TIE_VOXELS: f64 = 1e-7;

/// The distance in voxels from every corner to `triangles`, capped at [`FIELD_BAND_VOXELS`]:
/// the distance to the nearest triangle's plane, the largest of them where several are nearest
/// (a corner whose nearest point is an edge or a vertex), and at least half the distance. On a
/// face it is the distance itself; outside a convex edge it is the larger of the two faces'
/// plane distances instead of the distance to the edge, so that the trilinear zero set keeps the edge sharp instead of
/// rounding it by up to a voxel (docs/DECISIONS.md). Each triangle visits the corners within
/// the band of its bounds, one slice of corners (constant z) per task.
fn unsigned_band(grid: &Grid, dims: [u32; 3], triangles: &[[DVec3; 3]]) -> Vec<f32> {
    let band = f64::from(FIELD_BAND_VOXELS);
    // Corner index range of each triangle's bounds grown by the band, per axis.
    let reach: Vec<[(u32, u32); 3]> = triangles
        .iter()
        .map(|t| {
            let lo = grid.to_grid(t[0].min(t[1]).min(t[2])) - band;
            let hi = grid.to_grid(t[0].max(t[1]).max(t[2])) + band;
            [0, 1, 2].map(|k| {
                let top = f64::from(dims[k] - 1);
                (
                    lo[k].ceil().clamp(0.0, top) as u32,
                    hi[k].floor().clamp(0.0, top) as u32,
                )
            })
        })
        .collect();
    let mut by_slice: Vec<Vec<u32>> = vec![Vec::new(); dims[2] as usize];
    for (t, r) in reach.iter().enumerate() {
        for z in r[2].0..=r[2].1 {
            by_slice[z as usize].push(t as u32);
        }
    }
    let slice = (dims[0] * dims[1]) as usize;
    // Per corner, the nearest triangles' distance and the largest of their plane distances.
    let far = (band, band);
    let mut out = vec![far; slice * dims[2] as usize];
    out.par_chunks_mut(slice)
        .zip(by_slice.par_iter())
        .enumerate()
        .for_each(|(z, (values, ids))| {
            for &t in ids {
                let [a, b, c] = triangles[t as usize];
                let r = reach[t as usize];
                let normal = (b - a).cross(c - a).try_normalize();
                for y in r[1].0..=r[1].1 {
                    for x in r[0].0..=r[0].1 {
                        let p = corner_point(grid, [x, y, z as u32]);
                        let d = p.distance(closest_point_on_triangle(p, a, b, c)) / grid.voxel_size;
                        let plane = normal.map_or(d, |n| (n.dot(p - a) / grid.voxel_size).abs());
                        let (nearest, value) = &mut values[(x + dims[0] * y) as usize];
                        if d < *nearest - TIE_VOXELS {
                            (*nearest, *value) = (d, plane);
                        } else if d <= *nearest + TIE_VOXELS {
                            *value = value.max(plane);
                        }
                    }
                }
            }
        });
    out.into_iter()
        .map(|(d, plane)| {
            if d < band {
                // Never under half the distance (an open mesh's rim, a lone nearest triangle).
                plane.max(0.5 * d) as f32
            } else {
                FIELD_BAND_VOXELS
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sphere's field is its signed distance near the surface (within the tessellation's
    /// sagitta), the clamp's sign beyond.
    #[test]
    fn a_sphere_field_is_its_signed_distance() {
        let sphere = crate::shapes::icosphere(DVec3::ZERO, 0.5, 2);
        let radius = sphere
            .positions
            .iter()
            .map(|p| p.length())
            .fold(0.0, f64::max);
        let grid = Grid::fit(DVec3::splat(-1.0), DVec3::splat(1.0), 20).expect("grid");
        let meshes = MeshTracer::new([(0, &sphere)]);
        let triangles: Vec<([DVec3; 3], u16)> = sphere
            .triangles
            .iter()
            .map(|t| (t.map(|i| sphere.positions[i as usize]), 0))
            .collect();
        let fields = MediumFields::new(&grid, &meshes, &triangles, &[]);
        let outer = &fields.distance[0];
        let mut checked = 0;
        for (i, d) in outer.iter().enumerate() {
            let p = corner_point(&grid, corner_coords(i, fields.corner_dims));
            let exact = ((p.length() - radius) / grid.voxel_size) as f32;
            if exact.abs() < 1.5 {
                // A tessellated sphere: within its chord's sagitta of the round one.
                assert!((d - exact).abs() < 0.1, "corner {p}: {d} against {exact}");
                checked += 1;
            } else {
                assert_eq!(d.signum(), exact.signum(), "corner {p}");
            }
        }
        assert!(checked > 500, "{checked} corners near the surface");
    }
}
