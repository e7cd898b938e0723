//! The CPU twin of shaders/raymarch.wgsl: the `raymarch` baseline's tau through the ray-march's
//! volumes ([`RaymarchVolume`]), in the same f32 arithmetic and order.

use glam::{IVec3, Vec3, Vec4};

use crate::model::gpu_data::{GpuGrid, MediaUniforms};
use crate::model::raymarch_field::{
    RaymarchVolume, FIELD_INSIDE_BELOW_STEPS, FIELD_MEDIA_PER_TEXEL, FIELD_ZERO,
    MIXED_VOXEL_SAMPLES, RAYMARCH_MIXED,
};

fn label_sigma(media: &MediaUniforms, label: u32) -> Vec3 {
    match label {
        0 => Vec3::ZERO,
        l => media.medium[l as usize - 1].sigma_t,
    }
}

/// The cell code of voxel `v` (in the grid).
fn cell_code(volume: &RaymarchVolume, v: IVec3) -> u32 {
    let [nx, ny, _] = volume.dims.map(|d| d as usize);
    u32::from(volume.cells[v.x as usize + nx * (v.y as usize + ny * v.z as usize)])
}

/// `layer_corners`: the eight corners of voxel `cell` in field layer `layer`, in steps, x fastest.
fn layer_corners(volume: &RaymarchVolume, cell: IVec3, layer: u32) -> [Vec4; 8] {
    let [cx, cy, cz] = volume.corner_dims().map(|d| d as usize);
    let zero = Vec4::splat(FIELD_ZERO as f32);
    std::array::from_fn(|k| {
        let x = (cell.x + (k & 1) as i32) as usize;
        let y = (cell.y + (k >> 1 & 1) as i32) as usize;
        let z = (cell.z + (k >> 2) as i32) as usize + layer as usize * cz;
        let t = volume.field[x + cx * (y + cy * z)];
        Vec4::new(t[0] as f32, t[1] as f32, t[2] as f32, t[3] as f32) - zero
    })
}

/// `trilinear`: `c` at `f` in `[0, 1]^3`.
fn trilinear(c: &[Vec4; 8], f: Vec3) -> Vec4 {
    let x00 = c[0] + (c[1] - c[0]) * f.x;
    let x10 = c[2] + (c[3] - c[2]) * f.x;
    let x01 = c[4] + (c[5] - c[4]) * f.x;
    let x11 = c[6] + (c[7] - c[6]) * f.x;
    let y0 = x00 + (x10 - x00) * f.y;
    let y1 = x01 + (x11 - x01) * f.y;
    y0 + (y1 - y0) * f.z
}

/// `layer_sigma`: the last medium of layer `layer` whose distance says inside, if any.
fn layer_sigma(
    volume: &RaymarchVolume,
    media: &MediaUniforms,
    d: Vec4,
    layer: u32,
) -> Option<Vec3> {
    (0..FIELD_MEDIA_PER_TEXEL).rev().find_map(|c| {
        let m = layer as usize * FIELD_MEDIA_PER_TEXEL + c;
        (m < volume.media as usize && d[c] < FIELD_INSIDE_BELOW_STEPS)
            .then(|| media.medium[m].sigma_t)
    })
}

/// `in_cell`: where grid point `q` lies in voxel `cell`.
fn in_cell(cell: IVec3, q: Vec3) -> Vec3 {
    (q - cell.as_vec3()).clamp(Vec3::ZERO, Vec3::ONE)
}

/// `mixed_sigma`: the last medium whose interpolated distance at `q` says inside.
fn mixed_sigma(volume: &RaymarchVolume, media: &MediaUniforms, cell: IVec3, q: Vec3) -> Vec3 {
    let f = in_cell(cell, q);
    (0..volume.layers)
        .rev()
        .find_map(|layer| {
            let d = trilinear(&layer_corners(volume, cell, layer), f);
            layer_sigma(volume, media, d, layer)
        })
        .unwrap_or(Vec3::ZERO)
}

/// sigma_t at grid point `q` (voxel units from the grid's origin, inside the grid), as
/// `field_sigma` in shaders/raymarch.wgsl reads it.
pub fn field_sigma(volume: &RaymarchVolume, media: &MediaUniforms, q: Vec3) -> Vec3 {
    let hi = IVec3::from_array(volume.dims.map(|d| d as i32)) - 1;
    let cell = q.floor().as_ivec3().clamp(IVec3::ZERO, hi);
    match cell_code(volume, cell) {
        RAYMARCH_MIXED => mixed_sigma(volume, media, cell, q),
        code => label_sigma(media, code),
    }
}

/// tau from `a` to `b` through `volume` (mirrors `tau_raymarch` in shaders/raymarch.wgsl):
/// with `steps` = n > 0, n equal steps over the segment clipped to the grid, sigma_t at each
/// midpoint; with 0, a DDA over the voxels, exact in the voxels no surface crosses and
/// [`MIXED_VOXEL_SAMPLES`] midpoint samples of the fields in the others.
pub fn raymarch_tau(
    grid: &GpuGrid,
    volume: &RaymarchVolume,
    steps: u32,
    media: &MediaUniforms,
    a: Vec3,
    b: Vec3,
) -> Vec3 {
    let vs = grid.voxel_size;
    let dims_u = grid.dims.to_array();
    let dims = Vec3::new(dims_u[0] as f32, dims_u[1] as f32, dims_u[2] as f32);
    let g0 = (a - grid.origin) / vs;
    let g1 = (b - grid.origin) / vs;
    let d = g1 - g0;
    let len = d.length();
    if len.is_nan() || len <= 0.0 {
        return Vec3::ZERO;
    }
    let dir = d / len;
    let (mut t0, mut t1) = (0.0f32, len);
    for k in 0..3 {
        if dir[k].abs() < 1e-12 {
            if g0[k] < 0.0 || g0[k] > dims[k] {
                return Vec3::ZERO;
            }
        } else {
            let ta = (0.0 - g0[k]) / dir[k];
            let tb = (dims[k] - g0[k]) / dir[k];
            t0 = t0.max(ta.min(tb));
            t1 = t1.min(ta.max(tb));
        }
    }
    if t0 >= t1 {
        return Vec3::ZERO;
    }
    let hi = IVec3::new(dims_u[0] as i32, dims_u[1] as i32, dims_u[2] as i32) - 1;
    if steps > 0 {
        let dt = (t1 - t0) / steps as f32;
        let mut acc = Vec3::ZERO;
        for i in 0..steps {
            acc += field_sigma(volume, media, g0 + dir * (t0 + (i as f32 + 0.5) * dt));
        }
        return acc * (dt * vs);
    }
    let p = g0 + dir * t0;
    let mut v = p.floor().as_ivec3().clamp(IVec3::ZERO, hi);
    let mut step = IVec3::ZERO;
    let mut t_max = Vec3::splat(3.4e38);
    let mut t_delta = Vec3::splat(3.4e38);
    for k in 0..3 {
        if dir[k].abs() >= 1e-12 {
            if dir[k] > 0.0 {
                step[k] = 1;
                t_max[k] = t0 + ((v[k] + 1) as f32 - p[k]) / dir[k];
            } else {
                step[k] = -1;
                t_max[k] = t0 + (v[k] as f32 - p[k]) / dir[k];
            }
            t_delta[k] = (1.0 / dir[k]).abs();
        }
    }
    let mut tau = Vec3::ZERO;
    let mut t = t0;
    let max_steps = dims_u[0] + dims_u[1] + dims_u[2] + 3;
    for _ in 0..max_steps {
        let t_next = t_max.x.min(t_max.y).min(t_max.z.min(t1));
        let chord = (t_next - t).max(0.0);
        match cell_code(volume, v) {
            RAYMARCH_MIXED => {
                // `mixed_chord` (its one-layer shortcut reads the same corners).
                let dt = chord / MIXED_VOXEL_SAMPLES as f32;
                let mut acc = Vec3::ZERO;
                for j in 0..MIXED_VOXEL_SAMPLES {
                    acc += mixed_sigma(volume, media, v, g0 + dir * (t + (j as f32 + 0.5) * dt));
                }
                tau += acc * (chord / MIXED_VOXEL_SAMPLES as f32 * vs);
            }
            code => tau += label_sigma(media, code) * (chord * vs),
        }
        if t_next >= t1 {
            break;
        }
        let axis = if t_max.x <= t_max.y && t_max.x <= t_max.z {
            0
        } else if t_max.y <= t_max.z {
            1
        } else {
            2
        };
        v[axis] += step[axis];
        t_max[axis] += t_delta[axis];
        if v[axis] < 0 || v[axis] > hi[axis] {
            break;
        }
        t = t_next;
    }
    tau
}
