//! Voxel labels (DESIGN §3.2) and the exterior region.
//!
//! A closed medium's inside is decided per voxel centre by the watertight crossings along three
//! axis-aligned lines (one per axis) through the centre, each read by the medium's rule
//! ([`crate::inside`]: the signed crossing count, or the parity for a mesh with flipped
//! triangles), and a voxel is inside when at least two of the three agree (for a closed mesh all
//! three do). An open mesh (a scan with holes, a vessel with an open rim) is decided by its
//! generalized winding number instead ([`crate::winding`]): `|w| > 1/2` at the centre.

use std::collections::VecDeque;
use std::sync::atomic::{AtomicU8, Ordering};

use glam::DVec3;
use rayon::prelude::*;

use crate::grid::Grid;
use crate::inside::counted_inside;
use crate::trace::{Crossing, MeshTracer};

/// Label of each voxel (`0` empty, `k` = 1 + medium index), in linear voxel order.
pub(crate) fn label_voxels(grid: &Grid, meshes: &MeshTracer) -> Vec<u8> {
    let voxels = grid.voxel_count();
    let media = meshes.medium_count();
    let votes = inside_votes(grid, meshes, 0.5, grid.dims);
    (0..voxels)
        .into_par_iter()
        .map(|v| {
            let centre = grid.centre(grid.coords(v));
            (0..media)
                .rev()
                .find(|m| {
                    meshes
                        .open_contains(*m, centre)
                        .unwrap_or_else(|| votes[m * voxels + v].load(Ordering::Relaxed) >= 2)
                })
                .map_or(0, |m| m as u8 + 1)
        })
        .collect()
}

/// Per medium, at every point `grid.origin + (v + phase) * voxel_size` of a lattice of `dims`
/// points (`phase` 0.5 and the grid's dims: the voxel centres; 0 and one more: the corners),
/// how many of the three axis-aligned lines through the point say it is inside by the
/// medium's rule (its crossings before the point, [`crate::inside`]). Indexed
/// `m * points + x + dims[0] * (y + dims[1] * z)`; a closed medium contains a point with two
/// votes or more (all three for a closed mesh). Open media are not decided here.
pub(crate) fn inside_votes(
    grid: &Grid,
    meshes: &MeshTracer,
    phase: f64,
    dims: [u32; 3],
) -> Vec<AtomicU8> {
    let points = dims.iter().map(|d| *d as usize).product::<usize>();
    let media = meshes.medium_count();
    let votes: Vec<AtomicU8> = (0..points * media).map(|_| AtomicU8::new(0)).collect();
    let linear = |v: [u32; 3]| {
        v[0] as usize + dims[0] as usize * (v[1] as usize + dims[1] as usize * v[2] as usize)
    };
    for axis in 0..3 {
        let (b, c) = ((axis + 1) % 3, (axis + 2) % 3);
        let (nb, nc, na) = (dims[b], dims[c], dims[axis]);
        let rows: Vec<(u32, u32)> = (0..nc)
            .flat_map(|ic| (0..nb).map(move |ib| (ib, ic)))
            .collect();
        rows.par_iter().for_each_init(
            || (Vec::<Crossing>::new(), vec![0i32; media]),
            |(hits, inside), &(ib, ic)| {
                let mut v = [0u32; 3];
                v[b] = ib;
                v[c] = ic;
                let mut origin = grid.origin()
                    + (DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64) + phase) * grid.voxel_size;
                origin[axis] = grid.origin[axis] - grid.voxel_size;
                let mut dir = DVec3::ZERO;
                dir[axis] = 1.0;
                hits.clear();
                let t_end = (na as f64 + 2.0) * grid.voxel_size;
                meshes.crossings(origin, dir, 0.0, t_end, hits);
                hits.sort_by(|x, y| x.t.total_cmp(&y.t));
                inside.iter_mut().for_each(|f| *f = 0);
                let mut next = 0;
                for ia in 0..na {
                    v[axis] = ia;
                    let t_point = (ia as f64 + 1.0 + phase) * grid.voxel_size;
                    while next < hits.len() && hits[next].t < t_point {
                        meshes.step(&hits[next], inside);
                        next += 1;
                    }
                    let point = linear(v);
                    for (m, count) in inside.iter().enumerate() {
                        if counted_inside(*count) {
                            votes[m * points + point].fetch_add(1, Ordering::Relaxed);
                        }
                    }
                }
            },
        );
    }
    votes
}

/// Voxels of empty space connected (6-neighbourhood) to the grid boundary. Void media count as
/// empty space here, so a void that opens onto the outside is exterior and an enclosed one is not.
pub(crate) fn exterior_voxels(grid: &Grid, labels: &[u8], is_void: &[bool]) -> Vec<bool> {
    let empty = |l: u8| l == 0 || is_void[l as usize - 1];
    let mut exterior = vec![false; labels.len()];
    let mut queue = VecDeque::new();
    let [nx, ny, nz] = grid.dims;
    for (i, l) in labels.iter().enumerate() {
        let [x, y, z] = grid.coords(i);
        let boundary = x == 0 || y == 0 || z == 0 || x == nx - 1 || y == ny - 1 || z == nz - 1;
        if boundary && empty(*l) {
            exterior[i] = true;
            queue.push_back(i);
        }
    }
    while let Some(i) = queue.pop_front() {
        let v = grid.coords(i);
        for (axis, delta) in [(0, -1i64), (0, 1), (1, -1), (1, 1), (2, -1), (2, 1)] {
            let c = v[axis] as i64 + delta;
            if c < 0 || c >= grid.dims[axis] as i64 {
                continue;
            }
            let mut n = v;
            n[axis] = c as u32;
            let j = grid.linear(n);
            if !exterior[j] && empty(labels[j]) {
                exterior[j] = true;
                queue.push_back(j);
            }
        }
    }
    exterior
}
