//! The light-space tau table of a `--lut light` bake: for every surface voxel (a row), the
//! per-channel lengths to each surface voxel s_in that the gather kernel can reach under the
//! current light, found from the VNM light map and traced exactly from the meshes.
//!
//! Row `r` lists the surface ids seen in the light-map texels within `tap radius + margin` (in
//! light space, margin `sqrt(3)` voxels by default) of voxel `r`'s centre: a gather pixel x_out
//! reads row `r` when `r` is x_out's own surface voxel or a corner of the smooth lookup's
//! dual-grid stencil, so x_out lies within `sqrt(3)` voxels of that centre and its taps within
//! the tap radius of x_out. (A pixel whose surface id came from a neighbouring voxel can reach
//! past it: such taps are the counted fallbacks.)
//!
//! Layout on the GPU (`scene_gpu::PackedTable`, u32 words in the LUT's storage bindings): from word 0 a
//! directory of two words per row, the row's first block and the id of that block's first s_in
//! divided by 32, and two closing words (the block count); from word `blocks_base` the blocks,
//! two words each: a mask of which of 32 consecutive s_in ids the row holds, and the pair index
//! of the block's first; from word `entries_base` the 16-bit entries (`channels` per pair, the
//! bake's `lut.scale` per step, two per word, low half first). The gather finds pair (row, s_in)
//! with two reads and a bit count, no search (`table_tau` in shaders/lut.wgsl; on the bottle a
//! row's ids span 10-18 times their number, so the blocks take about as many words as the ids
//! would: 37 and 118 words per row at 60³ and 120³ against 58 and 104 ids). On
//! the CPU the rows keep their sorted ids ([`TauTable::find`]).

use std::time::Duration;

use glam::Mat4;

use crate::error::{Amount, RenderError, Result};
use crate::scene_gpu::{PackedTable, TAU_TABLE_REMEDIES};

/// What a table is built from; a table stays valid while these stay the same (sigma_t, ior,
/// irradiance and the camera are not among them).
#[derive(Clone, Debug, PartialEq)]
pub struct TableInputs {
    /// World to light clip space (the light direction and the fitted light camera).
    pub light_from_world: Mat4,
    /// Light-map side, texels.
    pub light_map: u32,
    /// Kernel radius in light NDC at clip `w` = 1.
    pub tap_radius_ndc: f32,
    /// Margin around each row's footprint, voxels ([`DEFAULT_MARGIN_VOXELS`]).
    pub margin_voxels: f32,
    /// The least clip `w` of the object (1 under a directional light's orthographic camera): a
    /// perspective light's footprints are as wide as the kernel and margin there, the widest
    /// they are anywhere on it.
    pub near_w: f32,
}

/// The default margin of a row's footprint beyond the kernel radius: `sqrt(3)` voxels, the
/// farthest a pixel that reads the row (through its own voxel or the smooth stencil) lies from
/// the row's voxel centre.
pub const DEFAULT_MARGIN_VOXELS: f32 = 1.732_050_8;

/// A built light-space tau table.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TauTable {
    /// Row `r`'s pairs are `offsets[r]..offsets[r + 1]`.
    pub offsets: Vec<u32>,
    /// s_in of every pair, sorted within each row.
    pub ids: Vec<u32>,
    /// `channels` 16-bit entries per pair.
    pub entries: Vec<u16>,
    /// Channels per pair.
    pub channels: usize,
    /// World length of one entry step.
    pub scale: f32,
    /// CPU time of the pair search and the tracing (not the pair tracer's construction).
    pub build_time: Duration,
    /// How the table was built and where its time went.
    pub build: TableBuild,
}

/// How a table was built: where its pairs were searched and traced, and the time of each step
/// (wall clock).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TableBuild {
    /// The pair search ran on the GPU ([`crate::tables::gpu_search`]); otherwise on the CPU
    /// ([`crate::tables::cpu_search::candidate_rows`]) from a light map read back.
    pub gpu_search: bool,
    /// The pairs were traced on the GPU ([`crate::trace::gpu_tracer::GpuPairTracer`]).
    pub gpu_trace: bool,
    /// Rows the GPU search left to the CPU (more distinct ids than its bound).
    pub flagged_rows: usize,
    /// Pairs the GPU tracer flagged, traced on the CPU.
    pub flagged_pairs: usize,
    /// Pairs copied from the previous table instead of traced (`tables::reuse`).
    pub carried_pairs: usize,
    /// Pairs copied from their reverse pair in this table instead of traced.
    pub mirrored_pairs: usize,
    /// The search: on the GPU its two passes and the counts' read-back; on the CPU the light
    /// map's read-back and [`crate::tables::cpu_search::candidate_rows`].
    pub search: Duration,
    /// The tracing (GPU passes until done, or the CPU tracer) and the quantization.
    pub trace: Duration,
    /// Reading the traced lengths and the ids back (GPU search only; with a CPU search the
    /// lengths' read-back is in `trace`).
    pub readback: Duration,
}

/// Ids per block of the GPU layout (one mask word).
const BLOCK_IDS: u32 = 32;

#[cfg(test)]
impl PackedTable {
    /// Pair index of (row, s_in) read from the packed words as `table_tau` in shaders/lut.wgsl
    /// reads them (for the tests: it must agree with [`TauTable::find`]).
    fn find(&self, row: u32, s_in: u32) -> Option<usize> {
        let w = &self.words;
        let (start, first) = (w[2 * row as usize], w[2 * row as usize + 1]);
        let end = w[2 * row as usize + 2];
        let block = s_in / BLOCK_IDS;
        if block < first || block - first >= end - start {
            return None;
        }
        let at = (self.blocks_base + 2 * (start + block - first)) as usize;
        let (mask, base) = (w[at], w[at + 1]);
        let bit = s_in % BLOCK_IDS;
        if (mask >> bit) & 1 == 0 {
            return None;
        }
        Some((base + (mask & ((1u32 << bit) - 1)).count_ones()) as usize)
    }
}

impl TauTable {
    /// Number of (row, s_in) pairs.
    pub fn pair_count(&self) -> usize {
        self.ids.len()
    }

    /// Length in channel `c` of the chord between row `row`'s endpoint and `s_in`'s; `None` when
    /// the pair is not in the table (the gather then falls back to the ray-march).
    pub fn length(&self, row: u32, s_in: u32, c: usize) -> Option<f32> {
        let e = self.find(row, s_in)?;
        Some(self.entries[e * self.channels + c] as f32 * self.scale)
    }

    /// Index of pair (row, s_in).
    pub fn find(&self, row: u32, s_in: u32) -> Option<usize> {
        let (lo, hi) = (
            *self.offsets.get(row as usize)? as usize,
            *self.offsets.get(row as usize + 1)? as usize,
        );
        self.ids[lo..hi].binary_search(&s_in).ok().map(|k| lo + k)
    }

    /// Bytes of the packed table on the GPU.
    pub fn byte_len(&self) -> u64 {
        let directory = 2 * self.offsets.len();
        4 * (directory + 2 * self.block_count() + self.entries.len().div_ceil(2)) as u64
    }

    /// The rows, each as its sorted ids.
    fn rows(&self) -> impl Iterator<Item = &[u32]> + '_ {
        self.offsets
            .windows(2)
            .map(|w| &self.ids[w[0] as usize..w[1] as usize])
    }

    /// Blocks of the GPU layout: per row, those from its first id's to its last id's.
    fn block_count(&self) -> usize {
        self.rows()
            .map(|ids| match (ids.first(), ids.last()) {
                (Some(lo), Some(hi)) => (hi / BLOCK_IDS - lo / BLOCK_IDS + 1) as usize,
                _ => 0,
            })
            .sum()
    }

    pub(crate) fn pack(&self) -> PackedTable {
        let rows = self.offsets.len().saturating_sub(1);
        let blocks_base = 2 * (rows as u32 + 1);
        let blocks = self.block_count();
        let entries_base = blocks_base + 2 * blocks as u32;
        let mut words = vec![0u32; entries_base as usize];
        words.reserve(self.entries.len().div_ceil(2));
        let mut next_block = 0u32;
        for (r, ids) in self.rows().enumerate() {
            let first = ids.first().map_or(0, |lo| lo / BLOCK_IDS);
            words[2 * r] = next_block;
            words[2 * r + 1] = first;
            for (k, id) in ids.iter().enumerate() {
                let at = (blocks_base + 2 * (next_block + id / BLOCK_IDS - first)) as usize;
                if words[at] == 0 {
                    // The block's first id: its pair index.
                    words[at + 1] = self.offsets[r] + k as u32;
                }
                words[at] |= 1 << (id % BLOCK_IDS);
            }
            if let Some(hi) = ids.last() {
                next_block += hi / BLOCK_IDS - first + 1;
            }
        }
        words[2 * rows] = next_block;
        words.extend(
            self.entries
                .chunks(2)
                .map(|p| p[0] as u32 | (p.get(1).copied().unwrap_or(0) as u32) << 16),
        );
        PackedTable {
            words,
            blocks_base,
            entries_base,
        }
    }
}

/// The error of a table past 2^32 pairs.
pub(crate) fn too_many_pairs() -> RenderError {
    RenderError::too_large(
        "the light-space tau table",
        Amount::Count(1 << 32, "pairs or more"),
        Amount::Count(u64::from(u32::MAX), "pairs"),
        TAU_TABLE_REMEDIES,
    )
}

/// Refuses a table of `rows` rows and `pairs` pairs of `channels` entries over `max_bytes`,
/// with a message naming the settings to lower.
pub(crate) fn check_table_size(
    rows: usize,
    pairs: usize,
    channels: usize,
    max_bytes: u64,
) -> Result<()> {
    let table_bytes = 4 * (rows + 1 + pairs) as u64 + (pairs * channels) as u64 * 2;
    if table_bytes > max_bytes {
        return Err(RenderError::too_large(
            format!("the light-space tau table ({pairs} pairs)"),
            Amount::Bytes(table_bytes),
            Amount::Bytes(max_bytes),
            TAU_TABLE_REMEDIES,
        ));
    }
    Ok(())
}

impl TableInputs {
    /// The inputs of a frame with parameters `params`, with a footprint margin of
    /// `margin_voxels`.
    pub fn of(params: &crate::model::params::FrameParams, margin_voxels: f32) -> Self {
        Self {
            light_from_world: params.frame.light_from_world,
            light_map: params.frame.light_map_size.x,
            tap_radius_ndc: params.frame.tap_radius_ndc,
            margin_voxels,
            near_w: match params.light.position {
                None => 1.0,
                Some(_) => {
                    let (centre, radius) = params.object_sphere;
                    let w = params.light.ndc(centre).1;
                    (w - radius).max(1e-3 * w)
                }
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The GPU layout finds exactly the pairs of the sorted rows, and no other: rows empty, in
    /// one block, across blocks, at a block's first and last bit, with gaps of whole blocks.
    #[test]
    fn packed_blocks_find_the_pairs_of_the_sorted_rows() {
        let rows: [&[u32]; 6] = [
            &[3, 4, 9, 31],
            &[],
            &[32, 63, 64, 200, 201, 1000],
            &[0],
            &[],
            &[95, 96, 97, 5000, 5031],
        ];
        let mut table = TauTable {
            channels: 1,
            scale: 1.0,
            ..TauTable::default()
        };
        table.offsets.push(0);
        for ids in rows {
            table.ids.extend_from_slice(ids);
            table.offsets.push(table.ids.len() as u32);
        }
        table.entries = (0..table.ids.len() as u16).collect();
        let packed = table.pack();
        assert_eq!(4 * packed.words.len() as u64, table.byte_len());
        for row in 0..rows.len() as u32 {
            for s_in in 0..5100 {
                assert_eq!(
                    packed.find(row, s_in),
                    table.find(row, s_in),
                    "row {row}, s_in {s_in}"
                );
            }
        }
        // The entries follow the blocks, in pair order.
        let e = packed.entries_base as usize;
        assert_eq!(packed.words[e], 1 << 16);
        assert_eq!(packed.words[e + 1], 2 | 3 << 16);
    }
}
