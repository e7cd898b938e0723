//! The light-space cell table of [`crate::model::choices::Lookup::Cells`]: for one light, the media's
//! shares along chords between points a fraction of a voxel apart on the light's NDC plane, so
//! that neither end of a tap's path is moved to a voxel's endpoint.
//!
//! Cell `(ix, iy)` covers light NDC `[-1 + ix s, -1 + (ix + 1) s]` in x and likewise in y
//! (`s` = [`CellTable::side_ndc`], [`DEFAULT_CELL_VOXELS`] of a voxel), `grid` cells a side. Each
//! cell has an entry point, where the light ray through its centre first meets the exterior
//! surface, and an exit point, where it last leaves it (exact first hits from either side). A row
//! is a cell with both. Its pairs are the in-cells at offsets `(dx, dy)` in `[-reach, reach]²`
//! (`reach` covers the kernel radius plus one and a half cells), each holding the per-channel
//! shares of the chord from the in-cell's entry to the row's exit: u16, [`SHARE_ONE`] the whole
//! chord, [`INVALID_SHARE`] where the in-cell has no entry.
//!
//! A gather pixel whose x_out lies within a voxel of the exit points of the four cells around
//! its light-space position (x_out then is where those light rays leave the object) blends the
//! four rows bilinearly; each tap reads the pair of its in-cell, found by index arithmetic, when
//! the in-cell's entry lies within a voxel of the tap's x_in. The mean extinction of a pair is
//! `sum_c sigma_c share_c`, so the sliders stay live; tau is that times `|x_in - x_out|`.
//! Every other pixel and tap takes the smooth lookup. GPU: `cells_for_pixel` and `cells_mean_sigma` in
//! shaders/gather.wgsl; CPU twin: [`CellTable::pixel`] and [`CellTable::mean_sigma`].
//!
//! Layout on the GPU (u32 words in the LUT's storage bindings, from the first chunk after the
//! LUT's): words `[0, grid²)` the row of each cell (SENTINEL: none); from `points_base` six
//! f32 per cell (entry xyz, exit xyz; NaN where none); from `shares_base` the shares, `channels`
//! per pair, pairs row by row over the offsets (dy major), two per word, low half first.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use glam::{IVec2, Mat4, Vec2, Vec3};
use rayon::prelude::*;

use crate::error::{Amount, RenderError, Result};
use crate::model::limits::SENTINEL;
use crate::scene_gpu::{PackedCells, CELL_TABLE_REMEDIES};

/// The default cell side, voxels: a quarter voxel (the bottle at 60³: 1.62 % from the reference
/// against 1.81 % at a third and 2.00 % at a half; docs/PERFORMANCE.md).
pub const DEFAULT_CELL_VOXELS: f32 = 0.25;

/// A share of the whole chord.
pub const SHARE_ONE: f32 = 65534.0;

/// The share of an in-cell without an entry point.
pub const INVALID_SHARE: u16 = u16::MAX;

/// The most bytes a cell table may take (it shares the LUT's eight storage bindings).
pub const MAX_TABLE_BYTES: u64 = 512 << 20;

/// The most cells a side (the table's directory alone is `grid²` words).
pub const MAX_GRID: u32 = 4096;

/// What a table is built from; it stays valid while these stay the same (sigma_t, the camera
/// and the light maps' size are not among them).
#[derive(Clone, Debug, PartialEq)]
pub struct CellInputs {
    /// World to light clip space.
    pub light_from_world: Mat4,
    /// Unit direction towards a directional light.
    pub light_dir: Vec3,
    /// A point or spot light's position: the cells' rays start there.
    pub light_position: Option<Vec3>,
    /// World units from the light map's centre to its edge at clip `w` = 1.
    pub half_extent: f32,
    /// Clip `w` of the object's centre (1 under a directional light's orthographic camera):
    /// a perspective light's cells are a cell side wide there.
    pub depth: f32,
    /// Kernel radius in light NDC at clip `w` = 1.
    pub tap_radius_ndc: f32,
    /// Cell side, voxels.
    pub cell_voxels: f32,
}

impl CellInputs {
    /// The inputs of a frame.
    pub fn of(params: &crate::model::params::FrameParams, cell_voxels: f32) -> Self {
        Self {
            light_from_world: params.light.light_from_world,
            light_dir: params.light.dir,
            light_position: params.light.position,
            half_extent: params.light.half_extent,
            depth: params.light.ndc(params.object_sphere.0).1,
            tap_radius_ndc: params.frame.tap_radius_ndc,
            cell_voxels,
        }
    }
}

/// A built cell table (the module's layout).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CellTable {
    /// Cell side in light NDC.
    pub side_ndc: f32,
    /// Cells a side.
    pub grid: u32,
    /// Largest in-cell offset, cells.
    pub reach: u32,
    /// Channels per pair.
    pub channels: usize,
    /// Per cell (`ix + iy * grid`): its row, SENTINEL where it has no entry or no exit.
    pub rows: Vec<u32>,
    /// Per cell: where the light ray through its centre first meets the surface (NaN: never).
    pub entries: Vec<Vec3>,
    /// Per cell: where it last leaves it (NaN: never).
    pub exits: Vec<Vec3>,
    /// `channels` shares per pair, `(2 reach + 1)²` pairs per row.
    pub shares: Vec<u16>,
    /// Wall-clock time of the build.
    pub build_time: Duration,
}

/// The four out-cells of a gather pixel: the cell of the lower-left corner, each one's row and
/// bilinear weight (order: (0, 0), (1, 0), (0, 1), (1, 1)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellPixel {
    /// Cell `(ix, iy)` of the first.
    pub base: IVec2,
    /// Their rows.
    pub rows: [u32; 4],
    /// Their weights.
    pub weights: [f32; 4],
}

const CORNERS: [IVec2; 4] = [
    IVec2::new(0, 0),
    IVec2::new(1, 0),
    IVec2::new(0, 1),
    IVec2::new(1, 1),
];

impl CellTable {
    /// In-cell offsets per row.
    pub fn offsets_per_row(&self) -> usize {
        let side = 2 * self.reach as usize + 1;
        side * side
    }

    /// Number of rows.
    pub fn row_count(&self) -> usize {
        self.shares.len() / (self.offsets_per_row() * self.channels.max(1))
    }

    /// Bytes on the GPU.
    pub fn byte_len(&self) -> u64 {
        packed_bytes(self.rows.len(), self.shares.len())
    }

    /// Cell coordinates (fractional, centres at `k + 1/2`) of light NDC `q`.
    fn cell_coords(&self, q: Vec2) -> Vec2 {
        (q + Vec2::ONE) / self.side_ndc
    }

    fn cell_index(&self, c: IVec2) -> Option<usize> {
        let g = self.grid as i32;
        (c.x >= 0 && c.y >= 0 && c.x < g && c.y < g).then(|| (c.x + c.y * g) as usize)
    }

    /// The out-cells of a pixel at light NDC `p` whose x_out is `x_out`: `None` unless all four
    /// are rows with their exit within `voxel` of x_out. Mirrors `cells_for_pixel`.
    pub fn pixel(&self, p: Vec2, x_out: Vec3, voxel: f32) -> Option<CellPixel> {
        let g = self.cell_coords(p) - Vec2::splat(0.5);
        let base_f = g.floor();
        let f = g - base_f;
        let base = base_f.as_ivec2();
        let mut out = CellPixel {
            base,
            rows: [SENTINEL; 4],
            weights: [0.0; 4],
        };
        for (k, corner) in CORNERS.iter().enumerate() {
            let cell = self.cell_index(base + *corner)?;
            let row = self.rows[cell];
            if row == SENTINEL || !within(self.exits[cell], x_out, voxel) {
                return None;
            }
            let wx = if corner.x == 1 { f.x } else { 1.0 - f.x };
            let wy = if corner.y == 1 { f.y } else { 1.0 - f.y };
            out.rows[k] = row;
            out.weights[k] = wx * wy;
        }
        Some(out)
    }

    /// The mean extinction (rgb) along a tap's path whose x_in is `x_in`, taken at light NDC
    /// `q_in`: the four rows' pairs of its in-cell, blended. `None` where the in-cell has no
    /// entry within `voxel` of x_in, lies beyond `reach` of an out-cell, or a pair is invalid.
    /// Mirrors `cells_mean_sigma`.
    pub fn mean_sigma(
        &self,
        pixel: &CellPixel,
        q_in: Vec2,
        x_in: Vec3,
        voxel: f32,
        channel_sigma: &[glam::Vec4],
    ) -> Option<Vec3> {
        let in_cell = self.cell_coords(q_in).floor().as_ivec2();
        let cell = self.cell_index(in_cell)?;
        if !within(self.entries[cell], x_in, voxel) {
            return None;
        }
        let reach = self.reach as i32;
        let side = 2 * reach + 1;
        let per_row = self.offsets_per_row();
        let mut sigma = Vec3::ZERO;
        for (k, corner) in CORNERS.iter().enumerate() {
            let d = in_cell - (pixel.base + *corner);
            if d.x.abs() > reach || d.y.abs() > reach {
                return None;
            }
            let pair =
                pixel.rows[k] as usize * per_row + ((d.y + reach) * side + d.x + reach) as usize;
            let mut s = Vec3::ZERO;
            let shares = &self.shares[pair * self.channels..(pair + 1) * self.channels];
            for (raw, sigma) in shares.iter().zip(channel_sigma) {
                if *raw == INVALID_SHARE {
                    return None;
                }
                s += sigma.truncate() * (*raw as f32 / SHARE_ONE);
            }
            sigma += pixel.weights[k] * s;
        }
        Some(sigma)
    }

    /// The table packed as the GPU reads it.
    pub(crate) fn pack(&self) -> PackedCells {
        let cells = self.rows.len();
        let mut words = Vec::with_capacity(7 * cells + self.shares.len().div_ceil(2));
        words.extend_from_slice(&self.rows);
        for (entry, exit) in self.entries.iter().zip(&self.exits) {
            words.extend(
                entry
                    .to_array()
                    .iter()
                    .chain(&exit.to_array())
                    .map(|v| v.to_bits()),
            );
        }
        words.extend(
            self.shares
                .chunks(2)
                .map(|p| p[0] as u32 | (p.get(1).copied().unwrap_or(0) as u32) << 16),
        );
        PackedCells {
            words,
            points_base: cells as u32,
            shares_base: 7 * cells as u32,
            grid: self.grid,
            reach: self.reach,
            side_ndc: self.side_ndc,
        }
    }
}

/// Bytes of the packed table of `cells` cells and `shares` shares: a row word and six point
/// words per cell, two shares per word (what [`CellTable::pack`] writes).
fn packed_bytes(cells: usize, shares: usize) -> u64 {
    4 * (7 * cells + shares.div_ceil(2)) as u64
}

/// Whether `a` lies within `voxel` of `b` (false for a NaN point: a light ray that missed).
fn within(a: Vec3, b: Vec3, voxel: f32) -> bool {
    a.distance(b) < voxel
}

/// Rows traced per batch (bounds the temporary lengths to a few MiB).
const ROWS_PER_BATCH: usize = 2048;

/// Builds the cell table of `inputs` from `tracers`' meshes, exactly: the cells' entry and exit
/// points on the CPU, the pairs' lengths where `trace` says (on the GPU where its tracer supports
/// the scene, with the CPU for the segments it flags). Refuses cells that are not positive and
/// finite, more than [`MAX_GRID`] cells a side, or a table over `max_bytes`. Gives up with
/// [`RenderError::Abandoned`] between two batches of rows once `stop` is set.
pub(crate) fn build_cells(
    bake: &vnm_bake::Bake,
    (tracers, queue): (&crate::tables::build::Tracers, &wgpu::Queue),
    trace: crate::model::choices::Processor,
    inputs: &CellInputs,
    max_bytes: u64,
    stop: &AtomicBool,
) -> Result<CellTable> {
    let tracer = tracers.cpu();
    let clock = Instant::now();
    let voxel = bake.grid.voxel_size as f32;
    if !(inputs.cell_voxels.is_finite() && inputs.cell_voxels > 0.0) {
        return Err(RenderError::InvalidSettings(format!(
            "light cells of {} voxels: the side must be positive",
            inputs.cell_voxels
        )));
    }
    // A perspective light's cells and kernel are as wide as asked at the object's centre
    // (nearer the light a cell covers less, farther more; a tap whose in-cell is out of reach
    // takes the smooth lookup).
    let side_ndc = inputs.cell_voxels * voxel / (inputs.half_extent * inputs.depth);
    let grid_f = (2.0 / side_ndc).ceil();
    if grid_f.is_nan() || grid_f > MAX_GRID as f32 {
        return Err(RenderError::too_large(
            format!("light cells of {} voxels", inputs.cell_voxels),
            Amount::Count(grid_f as u64, "cells a side"),
            Amount::Count(u64::from(MAX_GRID), "cells a side"),
            &[],
        ));
    }
    let grid = grid_f as u32;
    let reach = (inputs.tap_radius_ndc / inputs.depth / side_ndc + 1.5).ceil() as u32;
    let channels = tracer.channels();
    let world_from_light = inputs.light_from_world.inverse();
    // Unit vector from `p` towards the light.
    let towards = |p: Vec3| match inputs.light_position {
        None => inputs.light_dir,
        Some(at) => (at - p).normalize_or(Vec3::Y),
    };
    let cell_count = (grid * grid) as usize;
    let hit = |origin: Vec3, towards: glam::DVec3| {
        tracer
            .first_hit(origin.as_dvec3(), towards)
            .map_or(Vec3::NAN, |h| h.point.as_vec3())
    };
    let (entries, exits): (Vec<Vec3>, Vec<Vec3>) = (0..cell_count)
        .into_par_iter()
        .map(|i| {
            let (ix, iy) = ((i as u32 % grid) as f32, (i as u32 / grid) as f32);
            let centre = Vec2::new(ix + 0.5, iy + 0.5) * side_ndc - Vec2::ONE;
            let near = world_from_light.project_point3(centre.extend(0.0));
            let far = world_from_light.project_point3(centre.extend(1.0));
            // The light ray through the cell's centre, from the near and the far plane.
            let dir = towards(near).as_dvec3();
            (hit(near, -dir), hit(far, dir))
        })
        .unzip();
    let mut rows = vec![SENTINEL; cell_count];
    let mut row_cells = Vec::new();
    for i in 0..cell_count {
        if entries[i].is_finite() && exits[i].is_finite() {
            rows[i] = row_cells.len() as u32;
            row_cells.push(i);
        }
    }
    let span = 2 * reach as i32 + 1;
    let per_row = (span * span) as usize;
    let bytes = packed_bytes(cell_count, row_cells.len() * per_row * channels);
    if bytes > max_bytes {
        return Err(RenderError::too_large(
            format!(
                "the light cell table ({} rows of {per_row} pairs)",
                row_cells.len()
            ),
            Amount::Bytes(bytes),
            Amount::Bytes(max_bytes),
            CELL_TABLE_REMEDIES,
        ));
    }
    let inset = (bake.grid.voxel_size * crate::model::limits::PATH_END_INSET_VOXELS) as f32;
    let mut shares = vec![INVALID_SHARE; row_cells.len() * per_row * channels];
    let mut lengths = Vec::new();
    for (batch, out) in row_cells
        .chunks(ROWS_PER_BATCH)
        .zip(shares.chunks_mut(ROWS_PER_BATCH * per_row * channels.max(1)))
    {
        if stop.load(Ordering::Relaxed) {
            return Err(RenderError::Abandoned("the light cell table"));
        }
        // The batch's valid pairs: (pair within the batch, segment).
        let mut pairs = Vec::new();
        let mut segments = Vec::new();
        for (r, &cell) in batch.iter().enumerate() {
            let (ox, oy) = ((cell as u32 % grid) as i32, (cell as u32 / grid) as i32);
            let b = exits[cell] + towards(exits[cell]) * inset;
            for k in 0..per_row as i32 {
                let (dx, dy) = (k % span - reach as i32, k / span - reach as i32);
                let (ix, iy) = (ox + dx, oy + dy);
                if ix < 0 || iy < 0 || ix >= grid as i32 || iy >= grid as i32 {
                    continue;
                }
                let entry = entries[(ix + iy * grid as i32) as usize];
                if entry.is_finite() {
                    let a = entry - towards(entry) * inset;
                    pairs.push(r * per_row + k as usize);
                    segments.push([a.as_dvec3(), b.as_dvec3()]);
                }
            }
        }
        lengths.clear();
        lengths.resize(segments.len() * channels, 0.0f64);
        tracers.segment_lengths(queue, bake, &segments, trace, &mut lengths)?;
        for ((pair, [a, b]), l) in pairs
            .iter()
            .zip(&segments)
            .zip(lengths.chunks(channels.max(1)))
        {
            let chord = a.distance(*b);
            for c in 0..channels {
                let share = if chord > 0.0 { l[c] / chord } else { 0.0 };
                out[pair * channels + c] =
                    (share.clamp(0.0, 1.0) * SHARE_ONE as f64).round() as u16;
            }
        }
    }
    Ok(CellTable {
        side_ndc,
        grid,
        reach,
        channels,
        rows,
        entries,
        exits,
        shares,
        build_time: clock.elapsed(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The packed words, read as `cell_word`, `cell_point` and `cells_mean_sigma` in
    /// shaders/gather.wgsl read them, give back the table: rows, points (NaN included) and
    /// every share, an odd count of them too.
    #[test]
    fn packed_words_hold_the_table() {
        let grid = 3u32;
        let cells = (grid * grid) as usize;
        let rows: Vec<u32> = (0..cells as u32)
            .map(|i| if i % 3 == 0 { SENTINEL } else { i / 2 })
            .collect();
        let point = |i: usize, k: f32| {
            if i % 4 == 1 {
                Vec3::NAN
            } else {
                Vec3::new(i as f32, k, -(i as f32) * 0.5)
            }
        };
        let table = CellTable {
            side_ndc: 2.0 / grid as f32,
            grid,
            reach: 1,
            channels: 3,
            rows,
            entries: (0..cells).map(|i| point(i, 1.0)).collect(),
            exits: (0..cells).map(|i| point(i, 2.0)).collect(),
            shares: (0..9 * 3 * 3 - 2)
                .map(|e| {
                    if e % 7 == 0 {
                        INVALID_SHARE
                    } else {
                        (e * 911 % 65535) as u16
                    }
                })
                .collect(),
            build_time: Duration::ZERO,
        };
        let packed = table.pack();
        assert_eq!(table.byte_len(), 4 * packed.words.len() as u64);
        let w = &packed.words;
        assert_eq!(&w[..cells], &table.rows[..]);
        for c in 0..cells {
            for (k, p) in [table.entries[c], table.exits[c]].iter().enumerate() {
                for i in 0..3 {
                    let at = packed.points_base as usize + 6 * c + 3 * k + i;
                    assert_eq!(w[at], p[i].to_bits(), "cell {c} point {k}");
                }
            }
        }
        for (e, share) in table.shares.iter().enumerate() {
            let word = w[packed.shares_base as usize + e / 2];
            assert_eq!(
                (word >> ((e % 2) * 16)) & 0xffff,
                *share as u32,
                "share {e}"
            );
        }
    }
}
