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
//! Layout on the GPU ([`PackedTable`], u32 words in the LUT's storage bindings): from word 0 a
//! directory of two words per row, the row's first block and the id of that block's first s_in
//! divided by 32, and two closing words (the block count); from word `blocks_base` the blocks,
//! two words each: a mask of which of 32 consecutive s_in ids the row holds, and the pair index
//! of the block's first; from word `entries_base` the 16-bit entries (`channels` per pair, the
//! bake's `lut.scale` per step, two per word, low half first). The gather finds pair (row, s_in)
//! with two reads and a bit count, no search (`table_tau` in shaders/lut.wgsl; on the bottle a
//! row's ids span 10-18 times their number, so the blocks take about as many words as the ids
//! would: 37 and 118 words per row at 60³ and 120³ against 58 and 104 ids). On
//! the CPU the rows keep their sorted ids ([`TauTable::find`]).

use std::sync::{mpsc, Arc, Mutex, OnceLock};
use std::time::{Duration, Instant};

use glam::{Mat4, Vec2, Vec3};

use crate::error::{RenderError, Result};
use crate::SENTINEL;

/// What a table is built from; a table stays valid while these stay the same (sigma_t, ior,
/// irradiance and the camera are not among them).
#[derive(Clone, Debug, PartialEq)]
pub struct TableInputs {
    /// World to light clip space (the light direction and the fitted light camera).
    pub light_from_world: Mat4,
    /// Light-map side, texels.
    pub light_map: u32,
    /// Kernel radius in light NDC.
    pub tap_radius_ndc: f32,
    /// Margin around each row's footprint, voxels ([`DEFAULT_MARGIN_VOXELS`]).
    pub margin_voxels: f32,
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
    /// The pair search ran on the GPU ([`crate::table_search`]); otherwise on the CPU
    /// ([`candidate_rows`]) from a light map read back.
    pub gpu_search: bool,
    /// The pairs were traced on the GPU ([`crate::GpuPairTracer`]).
    pub gpu_trace: bool,
    /// Rows the GPU search left to the CPU (more distinct ids than its bound).
    pub flagged_rows: usize,
    /// Pairs the GPU tracer flagged, traced on the CPU.
    pub flagged_pairs: usize,
    /// The search: on the GPU its two passes and the counts' read-back; on the CPU the light
    /// map's read-back and [`candidate_rows`].
    pub search: Duration,
    /// The tracing (GPU passes until done, or the CPU tracer) and the quantization.
    pub trace: Duration,
    /// Reading the traced lengths and the ids back (GPU search only; with a CPU search the
    /// lengths' read-back is in `trace`).
    pub readback: Duration,
}

/// Ids per block of the GPU layout (one mask word).
const BLOCK_IDS: u32 = 32;

/// The table packed as the GPU reads it (the module's layout).
pub(crate) struct PackedTable {
    pub(crate) words: Vec<u32>,
    pub(crate) blocks_base: u32,
    pub(crate) entries_base: u32,
}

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
    /// the pair is not in the table (the gather then falls back to the label ray-march).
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

/// A row's light-space footprint: the centre of every row in light-map texels (`None` where it
/// is not finite) and the radius in texels, as [`candidate_rows`] and the GPU search
/// ([`crate::table_search`]) both test texels against them.
pub(crate) struct Footprints {
    /// Per row, the voxel centre's light-map coordinates (texels, y down).
    pub(crate) texel: Vec<Option<Vec2>>,
    /// Footprint radius, texels.
    pub(crate) radius: f32,
}

impl Footprints {
    /// The footprints of `bake`'s surface voxels under `inputs`.
    pub(crate) fn new(bake: &vnm_bake::Bake, inputs: &TableInputs) -> Self {
        let size = inputs.light_map as usize;
        let m = inputs.light_from_world;
        // NDC per world unit along light x and y (an orthographic light: the same everywhere).
        let ndc_per_world =
            Vec2::new(m.row(0).truncate().length(), m.row(1).truncate().length()).max_element();
        let vs = bake.grid.voxel_size as f32;
        let radius_ndc = inputs.tap_radius_ndc + inputs.margin_voxels.max(0.0) * vs * ndc_per_world;
        // In texels: NDC spans 2 over `size` texels.
        let radius = radius_ndc * size as f32 / 2.0;
        let [nx, ny, _] = bake.grid.dims.map(|d| d as usize);
        let origin = Vec3::from(bake.grid.origin.map(|o| o as f32));
        let texel = bake
            .surface_voxels
            .iter()
            .map(|voxel| {
                let v = *voxel as usize;
                let cell = Vec3::new(
                    (v % nx) as f32,
                    ((v / nx) % ny) as f32,
                    (v / (nx * ny)) as f32,
                );
                let centre = origin + (cell + Vec3::splat(0.5)) * vs;
                let p = (m * centre.extend(1.0)).truncate();
                let t = crate::view::light_map_coords(p.truncate(), size as u32);
                t.is_finite().then_some(t)
            })
            .collect();
        Self { texel, radius }
    }

    /// Row `r`'s sorted distinct ids (below `bake`'s surface count) of the light map `vnm`
    /// (`size` texels a side) into `row` (cleared first).
    pub(crate) fn row(&self, r: usize, vnm: &[u32], size: usize, row: &mut Vec<u32>) {
        row.clear();
        let s = self.texel.len();
        if let Some(t) = self.texel[r] {
            let radius = self.radius;
            let lo = (t - Vec2::splat(radius)).floor().max(Vec2::ZERO);
            let hi = (t + Vec2::splat(radius))
                .floor()
                .min(Vec2::splat(size as f32 - 1.0));
            let r2 = radius * radius;
            let (x0, y0, x1, y1) = (lo.x as i64, lo.y as i64, hi.x as i64, hi.y as i64);
            for ty in y0..=y1 {
                // Distance from t to the texel's square [ty, ty + 1).
                let dy = (ty as f32 - t.y).max(0.0).max(t.y - (ty + 1) as f32);
                for tx in x0..=x1 {
                    let dx = (tx as f32 - t.x).max(0.0).max(t.x - (tx + 1) as f32);
                    if dx * dx + dy * dy > r2 {
                        continue;
                    }
                    let id = vnm[ty as usize * size + tx as usize];
                    if id != SENTINEL && (id as usize) < s {
                        row.push(id);
                    }
                }
            }
        }
        row.sort_unstable();
        row.dedup();
    }
}

/// The error of a table past 2^32 pairs.
pub(crate) fn too_many_pairs() -> RenderError {
    RenderError::TooLarge(
        "the light-space tau table has more than 2^32 pairs; lower --light-map or the kernel \
         radius"
            .into(),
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
        return Err(RenderError::TooLarge(format!(
            "the light-space tau table would take {:.1} MiB ({} pairs), over this device's {:.1} \
             MiB of storage bindings; lower --light-map or --radius (the kernel radius)",
            table_bytes as f64 / 1048576.0,
            pairs,
            max_bytes as f64 / 1048576.0
        )));
    }
    Ok(())
}

/// For every surface voxel of `bake`, the sorted distinct surface ids of `vnm` (the light map,
/// `light_map` texels a side, row-major from the top) within the row's light-space footprint.
/// The CPU twin of the GPU search ([`crate::table_search`]).
pub fn candidate_rows(
    bake: &vnm_bake::Bake,
    vnm: &[u32],
    inputs: &TableInputs,
) -> Result<(Vec<u32>, Vec<u32>)> {
    let size = inputs.light_map as usize;
    if vnm.len() != size * size {
        return Err(RenderError::Gpu(format!(
            "light map of {} texels, expected {size}x{size}",
            vnm.len()
        )));
    }
    let footprints = Footprints::new(bake, inputs);
    let s = bake.surface_voxels.len();
    let mut offsets = Vec::with_capacity(s + 1);
    let mut ids = Vec::new();
    let mut row = Vec::new();
    offsets.push(0u32);
    for r in 0..s {
        footprints.row(r, vnm, size, &mut row);
        ids.extend_from_slice(&row);
        let end = u32::try_from(ids.len()).map_err(|_| too_many_pairs())?;
        offsets.push(end);
    }
    Ok((offsets, ids))
}

/// Builds the table: candidate rows from `vnm`, lengths from `tracer` (rayon), or from `gpu`
/// where given (its flagged pairs on the CPU). Refuses a table over `max_bytes` with a message
/// naming the settings to lower.
pub fn build_table(
    bake: &vnm_bake::Bake,
    tracer: &vnm_bake::PairTracer,
    gpu: Option<(&crate::GpuPairTracer, &wgpu::Queue)>,
    vnm: &[u32],
    inputs: &TableInputs,
    max_bytes: u64,
) -> Result<TauTable> {
    let clock = Instant::now();
    let (offsets, ids) = candidate_rows(bake, vnm, inputs)?;
    let search = clock.elapsed();
    let channels = tracer.channels();
    check_table_size(offsets.len() - 1, ids.len(), channels, max_bytes)?;
    let mut pairs = Vec::with_capacity(ids.len());
    for r in 0..offsets.len() - 1 {
        let (lo, hi) = (offsets[r] as usize, offsets[r + 1] as usize);
        pairs.extend(ids[lo..hi].iter().map(|s_in| [r as u32, *s_in]));
    }
    let mut entries = vec![0u16; pairs.len() * channels];
    let traced = Instant::now();
    let mut flagged_pairs = 0;
    match gpu {
        Some((gpu, queue)) if channels > 0 => {
            flagged_pairs = trace_on_gpu(tracer, gpu, queue, &pairs, &mut entries)?
        }
        _ if channels > 0 => tracer.trace(&pairs, &mut entries),
        _ => {}
    }
    Ok(TauTable {
        offsets,
        ids,
        entries,
        channels,
        scale: tracer.scale(),
        build_time: clock.elapsed(),
        build: TableBuild {
            gpu_search: false,
            gpu_trace: gpu.is_some() && channels > 0,
            flagged_rows: 0,
            flagged_pairs,
            search,
            trace: traced.elapsed(),
            readback: Duration::ZERO,
        },
    })
}

/// Traces `pairs` with the GPU tracer (the same segments and quantization as
/// [`vnm_bake::PairTracer`]); pairs it flags, and equal ids, go to the CPU tracer. Returns the
/// number of flagged pairs.
fn trace_on_gpu(
    tracer: &vnm_bake::PairTracer,
    gpu: &crate::GpuPairTracer,
    queue: &wgpu::Queue,
    pairs: &[[u32; 2]],
    entries: &mut [u16],
) -> Result<usize> {
    let segments: Vec<(Vec3, Vec3)> = pairs
        .iter()
        .map(|[i, j]| {
            let (a, b) = tracer.segment(*i, *j);
            (a.as_vec3(), b.as_vec3())
        })
        .collect();
    let traced = gpu.trace(queue, &segments)?;
    Ok(quantize_traced(
        tracer,
        pairs,
        |k| traced.status[k],
        |k, c| traced.pair(k)[c],
        entries,
    ))
}

/// Quantizes the GPU tracer's lengths (`length(k, c)`, pair `k`'s in channel `c`, and
/// `status(k)`, [`crate::gpu_data::TRACE_OK`] when exact) of `pairs` into `entries`; pairs it
/// flagged are traced on the CPU. Equal ids give zeros. Returns the number of flagged pairs.
fn quantize_traced(
    tracer: &vnm_bake::PairTracer,
    pairs: &[[u32; 2]],
    status: impl Fn(usize) -> u32,
    length: impl Fn(usize, usize) -> f32,
    entries: &mut [u16],
) -> usize {
    let c = tracer.channels();
    let mut redo = Vec::new();
    let mut lengths = vec![0.0f64; c];
    for (k, [i, j]) in pairs.iter().enumerate() {
        if status(k) != crate::gpu_data::TRACE_OK {
            redo.push(k);
            continue;
        }
        if i == j {
            lengths.iter_mut().for_each(|l| *l = 0.0);
        } else {
            for (n, l) in lengths.iter_mut().enumerate() {
                *l = length(k, n) as f64;
            }
        }
        tracer.quantize(*i, *j, &lengths, &mut entries[k * c..(k + 1) * c]);
    }
    tracing::debug!(
        "tau table: {} of {} pairs re-traced on the CPU (flagged by the GPU)",
        redo.len(),
        pairs.len()
    );
    if !redo.is_empty() {
        let again: Vec<[u32; 2]> = redo.iter().map(|k| pairs[*k]).collect();
        let mut cells = vec![0u16; again.len() * c];
        tracer.trace(&again, &mut cells);
        for (n, k) in redo.iter().enumerate() {
            entries[k * c..(k + 1) * c].copy_from_slice(&cells[n * c..(n + 1) * c]);
        }
    }
    redo.len()
}

/// Pairs per expansion and trace submission of the GPU path.
const GPU_TRACE_CHUNK: usize = 1 << 18;

/// Builds the table on the GPU: the pair search ([`crate::table_search`]) in `light_map` (the
/// VNM light map as rendered), the pairs expanded into segments and traced by `gpu` where given
/// (flagged pairs on the CPU), else by `tracer`; the ids and lengths read back and quantized as
/// [`build_table`] does. `None` when the search must run on the CPU instead (a buffer past one
/// storage binding; logged). Refuses a table over `max_bytes` as [`build_table`] does.
#[allow(clippy::too_many_arguments)]
pub fn build_table_on_gpu(
    bake: &vnm_bake::Bake,
    tracer: &vnm_bake::PairTracer,
    search: &crate::table_search::TableSearch,
    gpu: Option<&crate::GpuPairTracer>,
    (device, queue): (&wgpu::Device, &wgpu::Queue),
    light_map: &wgpu::Texture,
    inputs: &TableInputs,
    max_bytes: u64,
) -> Result<Option<TauTable>> {
    use crate::table_search::SearchOutcome;
    let clock = Instant::now();
    let channels = tracer.channels();
    let rows = match search.search(queue, light_map, bake, inputs, channels, max_bytes)? {
        SearchOutcome::Rows(rows) => rows,
        SearchOutcome::UseCpu(why) => {
            tracing::info!("tau table searched on the CPU: {why}");
            return Ok(None);
        }
    };
    let search_time = clock.elapsed();
    let mut readback = Duration::ZERO;
    let mut trace = Duration::ZERO;
    let read = Instant::now();
    let ids = rows.read_ids(queue)?;
    readback += read.elapsed();
    let offsets = rows.offsets.clone();
    let mut pairs = Vec::with_capacity(ids.len());
    for r in 0..offsets.len() - 1 {
        let (lo, hi) = (offsets[r] as usize, offsets[r + 1] as usize);
        pairs.extend(ids[lo..hi].iter().map(|s_in| [r as u32, *s_in]));
    }
    let mut entries = vec![0u16; pairs.len() * channels];
    let mut flagged_pairs = 0;
    let gpu = gpu.filter(|_| channels > 0);
    if let Some(gpu) = gpu {
        let chunk = GPU_TRACE_CHUNK.min(pairs.len().max(1));
        let segments = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("table segments"),
            size: chunk as u64 * crate::GpuPairTracer::PAIR_BYTES,
            usage: wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        });
        let out_bytes = gpu.out_bytes(chunk as u32);
        let out = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("table trace out"),
            size: out_bytes,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let map = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("table trace read-back"),
            size: out_bytes,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        for (n, chunk_pairs) in pairs.chunks(GPU_TRACE_CHUNK).enumerate() {
            let started = Instant::now();
            let base = (n * GPU_TRACE_CHUNK) as u32;
            let count = chunk_pairs.len() as u32;
            let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
            let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("table trace"),
            });
            search.encode_segments(&mut encoder, &rows, base, count, &segments)?;
            gpu.encode(&mut encoder, &segments, count, &out)?;
            let bytes = gpu.out_bytes(count);
            encoder.copy_buffer_to_buffer(&out, 0, &map, 0, bytes);
            queue.submit([encoder.finish()]);
            if let Some(e) = pollster::block_on(scope.pop()) {
                return Err(RenderError::Gpu(format!("table trace: {e}")));
            }
            crate::graph::wait(device)?;
            let traced = Instant::now();
            trace += traced - started;
            let words = crate::table_search::map_words(device, &map)?;
            let quantizing = Instant::now();
            readback += quantizing - traced;
            let stride = channels + 1;
            let k = n * GPU_TRACE_CHUNK;
            let cells = &mut entries[k * channels..(k + chunk_pairs.len()) * channels];
            flagged_pairs += quantize_traced(
                tracer,
                chunk_pairs,
                |p| words[p * stride + channels],
                |p, c| f32::from_bits(words[p * stride + c]),
                cells,
            );
            trace += quantizing.elapsed();
        }
    } else if channels > 0 {
        let started = Instant::now();
        tracer.trace(&pairs, &mut entries);
        trace = started.elapsed();
    }
    Ok(Some(TauTable {
        offsets,
        ids,
        entries,
        channels,
        scale: tracer.scale(),
        build_time: clock.elapsed(),
        build: TableBuild {
            gpu_search: true,
            gpu_trace: gpu.is_some(),
            flagged_rows: rows.flagged_rows,
            flagged_pairs,
            search: search_time,
            trace,
            readback,
        },
    }))
}

/// The search of a light bake's table on the GPU, for tests and tools: the rows of `bake` under
/// `inputs` in `light_map` with at most `row_bound` distinct ids a row on the GPU (the others
/// searched on the CPU): `(offsets, ids, flagged rows)`, what [`candidate_rows`] gives plus the
/// count of rows the CPU did.
pub fn gpu_candidate_rows(
    (device, queue): (&wgpu::Device, &wgpu::Queue),
    bake: &vnm_bake::Bake,
    light_map: &wgpu::Texture,
    inputs: &TableInputs,
    row_bound: u32,
) -> Result<(Vec<u32>, Vec<u32>, usize)> {
    let tracer =
        vnm_bake::PairTracer::new(bake).map_err(|e| RenderError::InvalidBake(e.to_string()))?;
    let mut search = crate::table_search::TableSearch::new(device, &inner_points(&tracer))?;
    search.set_row_bound(row_bound);
    match search.search(queue, light_map, bake, inputs, 0, u64::MAX)? {
        crate::table_search::SearchOutcome::Rows(rows) => {
            let ids = rows.read_ids(queue)?;
            Ok((rows.offsets, ids, rows.flagged_rows))
        }
        crate::table_search::SearchOutcome::UseCpu(why) => Err(RenderError::TooLarge(why)),
    }
}

/// The pair tracer's segment endpoint of every surface voxel, as the GPU tracer reads it (f32).
fn inner_points(tracer: &vnm_bake::PairTracer) -> Vec<Vec3> {
    (0..tracer.surface_count() as u32)
        .map(|i| tracer.segment(i, i).0.as_vec3())
        .collect()
}

impl TableInputs {
    /// The inputs of a frame with parameters `params`, with a footprint margin of
    /// `margin_voxels`.
    pub fn of(params: &crate::FrameParams, margin_voxels: f32) -> Self {
        Self {
            light_from_world: params.frame.light_from_world,
            light_map: params.frame.light_map_size.x,
            tap_radius_ndc: params.frame.tap_radius_ndc,
            margin_voxels,
        }
    }
}

/// The light map a table is built from: on the GPU (searched there) or read back.
pub(crate) enum LightMap {
    /// The texels, row-major from the top ([`candidate_rows`]).
    Texels(Vec<u32>),
    /// The texture as rendered, or a copy ([`crate::table_search`]).
    Texture(wgpu::Texture),
}

/// How a table is built: its size limit (refused past it) and where its pairs are traced.
#[derive(Clone, Copy, Debug)]
pub(crate) struct BuildOptions {
    /// The most bytes the table may take (`build_table`'s refusal).
    pub(crate) max_bytes: u64,
    /// Trace on the GPU where the GPU tracer supports the scene (else on the CPU).
    pub(crate) gpu_trace: bool,
}

/// The pair tracers of a light bake: the CPU one (the twin and the fallback), the GPU one
/// where it supports the scene (at most 16 media; open meshes by the CPU's winding lattices),
/// made by the first build that traces on the GPU, and the GPU pair search.
struct Tracers {
    cpu: vnm_bake::PairTracer,
    /// `None` inside: the scene is not supported or the tracer could not be made (logged).
    gpu: OnceLock<Option<crate::GpuPairTracer>>,
    search: Option<crate::table_search::TableSearch>,
    device: wgpu::Device,
}

impl Tracers {
    /// Builds the CPU tracer (the meshes' BVH and, for open meshes, their winding lattices, which
    /// a GPU tracer shares) and the GPU search.
    fn new(device: &wgpu::Device, bake: &vnm_bake::Bake) -> Result<Self> {
        let cpu =
            vnm_bake::PairTracer::new(bake).map_err(|e| RenderError::InvalidBake(e.to_string()))?;
        let search = match crate::table_search::TableSearch::new(device, &inner_points(&cpu)) {
            Ok(s) => Some(s),
            Err(e) => {
                tracing::warn!("tau table searched on the CPU: no GPU search ({e})");
                None
            }
        };
        Ok(Self {
            cpu,
            gpu: OnceLock::new(),
            search,
            device: device.clone(),
        })
    }

    /// The GPU tracer, made the first time it is asked for; `None` where it does not support the
    /// scene (the table is then traced on the CPU).
    fn gpu(&self, queue: &wgpu::Queue, bake: &vnm_bake::Bake) -> Option<&crate::GpuPairTracer> {
        self.gpu
            .get_or_init(|| {
                let lattices = self.cpu.winding_lattices();
                match crate::GpuPairTracer::with_lattices(&self.device, queue, bake, lattices) {
                    Ok(t) if t.supports_scene() => {
                        if lattices.iter().any(Option::is_some) {
                            tracing::info!(
                                "tau table traced on the GPU, open meshes on their winding \
                                 lattices (pairs the GPU cannot decide as the CPU does are \
                                 traced on the CPU)"
                            );
                        }
                        Some(t)
                    }
                    Ok(t) => {
                        tracing::info!(
                            "tau table traced on the CPU: {}",
                            t.unsupported_reason().unwrap_or("unsupported scene")
                        );
                        None
                    }
                    Err(e) => {
                        tracing::warn!("tau table traced on the CPU: no GPU tracer ({e})");
                        None
                    }
                }
            })
            .as_ref()
    }

    /// The table for `inputs` from `light_map`: searched on the GPU when it is there and the
    /// search can take it, else on the CPU (the light map read back); traced on the GPU when
    /// `gpu_trace` asks for it and the GPU tracer supports the scene, else on the CPU.
    fn build(
        &self,
        queue: &wgpu::Queue,
        bake: &vnm_bake::Bake,
        light_map: &LightMap,
        inputs: &TableInputs,
        options: BuildOptions,
    ) -> Result<TauTable> {
        let BuildOptions {
            max_bytes,
            gpu_trace,
        } = options;
        let gpu = if gpu_trace {
            self.gpu(queue, bake)
        } else {
            None
        };
        let vnm = match (light_map, &self.search) {
            (LightMap::Texels(vnm), _) => std::borrow::Cow::Borrowed(vnm),
            (LightMap::Texture(texture), search) => {
                if let Some(search) = search {
                    let device = (&self.device, queue);
                    if let Some(table) = build_table_on_gpu(
                        bake, &self.cpu, search, gpu, device, texture, inputs, max_bytes,
                    )? {
                        return Ok(table);
                    }
                }
                let clock = Instant::now();
                let vnm = crate::readback::read_u32_texture(&self.device, queue, texture)?;
                tracing::debug!("light map read back in {:?}", clock.elapsed());
                std::borrow::Cow::Owned(vnm)
            }
        };
        build_table(
            bake,
            &self.cpu,
            gpu.map(|g| (g, queue)),
            &vnm,
            inputs,
            max_bytes,
        )
    }
}

/// The tracers, built by whichever build needs them first (the render thread or a worker).
type SharedTracers = Arc<Mutex<Option<Arc<Tracers>>>>;

fn shared_tracers(
    slot: &SharedTracers,
    device: &wgpu::Device,
    bake: &vnm_bake::Bake,
) -> Result<Arc<Tracers>> {
    let mut slot = slot.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
    if let Some(t) = slot.as_ref() {
        return Ok(t.clone());
    }
    let t = Arc::new(Tracers::new(device, bake)?);
    *slot = Some(t.clone());
    Ok(t)
}

/// A table being built on a worker thread, for `inputs`.
struct TableJob {
    inputs: TableInputs,
    started: Instant,
    result: mpsc::Receiver<Result<TauTable>>,
}

/// A light bake's table as the renderer keeps it: the pair tracers (built at the first table)
/// and the latest table with what it was built from; in asynchronous mode also the build
/// running on a worker thread.
#[derive(Default)]
pub(crate) struct TableState {
    tracers: SharedTracers,
    built_for: Option<TableInputs>,
    table: Option<TauTable>,
    job: Option<TableJob>,
}

impl TableState {
    /// Whether a frame with `inputs` needs a new table.
    pub(crate) fn stale(&self, inputs: &TableInputs) -> bool {
        self.built_for.as_ref() != Some(inputs)
    }

    /// The latest table.
    pub(crate) fn table(&self) -> Option<&TauTable> {
        self.table.as_ref()
    }

    /// Builds the table for `inputs` from `light_map` on this thread (the first call also
    /// builds the pair tracers; flagged pairs go to the CPU).
    pub(crate) fn rebuild(
        &mut self,
        (device, queue): (&wgpu::Device, &wgpu::Queue),
        bake: &vnm_bake::Bake,
        light_map: &LightMap,
        inputs: &TableInputs,
        options: BuildOptions,
    ) -> Result<&TauTable> {
        self.built_for = None;
        self.table = None;
        let tracers = shared_tracers(&self.tracers, device, bake)?;
        let table = tracers.build(queue, bake, light_map, inputs, options)?;
        self.built_for = Some(inputs.clone());
        Ok(self.table.insert(table))
    }

    /// Whether a worker thread is building a table.
    pub(crate) fn building(&self) -> bool {
        self.job.is_some()
    }

    /// Inputs of the table being built, if any.
    pub(crate) fn building_for(&self) -> Option<&TableInputs> {
        self.job.as_ref().map(|j| &j.inputs)
    }

    /// Starts building the table for `inputs` from `light_map` on a worker thread (the tracers
    /// too, the first time; a texture must be the job's own copy, as later frames redraw the
    /// light map). The latest table stays in use meanwhile: its entries stay
    /// exact (a row's lengths do not depend on the light), and taps it lacks fall back to the
    /// label ray-march. Call [`Self::poll`] each frame.
    pub(crate) fn start(
        &mut self,
        (device, queue): (&wgpu::Device, &wgpu::Queue),
        bake: &Arc<vnm_bake::Bake>,
        light_map: LightMap,
        inputs: &TableInputs,
        options: BuildOptions,
    ) -> Result<()> {
        let (send, result) = mpsc::channel();
        let (device, queue, bake) = (device.clone(), queue.clone(), bake.clone());
        let (tracers, job_inputs) = (self.tracers.clone(), inputs.clone());
        std::thread::Builder::new()
            .name("vnm tau table".into())
            .spawn(move || {
                let built = shared_tracers(&tracers, &device, &bake)
                    .and_then(|t| t.build(&queue, &bake, &light_map, &job_inputs, options));
                // The renderer may be gone; then nobody wants the table.
                let _ = send.send(built);
            })
            .map_err(|e| RenderError::Gpu(format!("cannot start the tau-table worker: {e}")))?;
        self.job = Some(TableJob {
            inputs: inputs.clone(),
            started: Instant::now(),
            result,
        });
        Ok(())
    }

    /// Takes the worker's table when it is ready (then `true`: it is the latest table, to be
    /// uploaded). A failed build is returned as the error (and
    /// the job is dropped). The finished table's `build_time` is the wall time since
    /// [`Self::start`].
    pub(crate) fn poll(&mut self) -> Result<bool> {
        let Some(job) = self.job.as_ref() else {
            return Ok(false);
        };
        match job.result.try_recv() {
            Ok(built) => self.finish(Ok(built)),
            Err(mpsc::TryRecvError::Empty) => Ok(false),
            Err(mpsc::TryRecvError::Disconnected) => self.finish(Err(mpsc::RecvError)),
        }
    }

    /// Waits for the worker's table, as [`Self::poll`] takes it.
    pub(crate) fn wait(&mut self) -> Result<bool> {
        let Some(job) = self.job.as_ref() else {
            return Ok(false);
        };
        let received = job.result.recv();
        self.finish(received)
    }

    fn finish(
        &mut self,
        received: std::result::Result<Result<TauTable>, mpsc::RecvError>,
    ) -> Result<bool> {
        let job = self.job.take().expect("a job to finish");
        let mut table = received.map_err(|_| {
            RenderError::Gpu("the tau-table worker stopped without a table".into())
        })??;
        table.build_time = job.started.elapsed();
        self.table = Some(table);
        self.built_for = Some(job.inputs);
        Ok(true)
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
