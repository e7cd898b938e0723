//! Amanatides–Woo traversal of the label grid.

use glam::DVec3;

use crate::grid::Grid;

/// Adds to `lengths[c]` the length of segment `a -> b` inside voxels whose label maps to channel
/// `c` (`label_channel[label]`, `None` for empty and void). Per-voxel lengths are exact; the
/// error is that of the labels (voxel centres decide the medium of a whole voxel).
pub fn dda_lengths(
    grid: &Grid,
    labels: &[u8],
    label_channel: &[Option<u32>],
    a: DVec3,
    b: DVec3,
    lengths: &mut [f64],
) {
    let (g0, g1) = (grid.to_grid(a), grid.to_grid(b));
    let d = g1 - g0;
    let total = d.length();
    if total == 0.0 {
        return;
    }
    let world_per_t = total * grid.voxel_size;
    let dims = grid.dims.map(|v| v as i64);
    let mut v = [0i64; 3];
    let mut step = [0i64; 3];
    let mut t_max = [f64::INFINITY; 3];
    let mut t_delta = [f64::INFINITY; 3];
    for k in 0..3 {
        v[k] = (g0[k].floor() as i64).clamp(0, dims[k] - 1);
        if d[k] > 0.0 {
            step[k] = 1;
            t_max[k] = ((v[k] + 1) as f64 - g0[k]) / d[k];
            t_delta[k] = 1.0 / d[k];
        } else if d[k] < 0.0 {
            step[k] = -1;
            t_max[k] = (v[k] as f64 - g0[k]) / d[k];
            t_delta[k] = -1.0 / d[k];
        }
    }
    let mut t = 0.0;
    loop {
        let axis = if t_max[0] <= t_max[1] && t_max[0] <= t_max[2] {
            0
        } else if t_max[1] <= t_max[2] {
            1
        } else {
            2
        };
        let t_next = t_max[axis].min(1.0);
        let label = labels[grid.linear(v.map(|c| c as u32))] as usize;
        if let Some(c) = label_channel[label] {
            lengths[c as usize] += (t_next - t).max(0.0) * world_per_t;
        }
        if t_next >= 1.0 {
            return;
        }
        t = t_next;
        v[axis] += step[axis];
        if v[axis] < 0 || v[axis] >= dims[axis] {
            return;
        }
        t_max[axis] += t_delta[axis];
    }
}
