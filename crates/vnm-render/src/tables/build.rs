//! Builds a light bake's tau table: rows searched on the GPU or the CPU, pairs traced exactly
//! on the GPU or the CPU, lengths quantized as the bake's LUT.

use std::sync::OnceLock;
use std::time::{Duration, Instant};

use glam::Vec3;

use crate::error::{RenderError, Result};
use crate::model::choices::Processor;
use crate::tables::cpu_search::candidate_rows;
use crate::tables::reuse::{PairSources, ReuseCounts};
use crate::tables::tau_table::{check_table_size, TableBuild, TableInputs, TauTable};

/// Builds the table: candidate rows from `vnm`, lengths from `tracer` (rayon), or from `gpu`
/// where given (its flagged pairs on the CPU). On the CPU, pairs that `previous` (an earlier
/// table of the same bake, traced on the CPU) holds, and pairs whose reverse the table holds,
/// are copied instead of traced (`tables::reuse`): the same entries bit for bit.
/// Refuses a table over `max_bytes` with a message naming the settings to lower.
pub fn build_table(
    bake: &vnm_bake::Bake,
    (tracer, previous): (&vnm_bake::PairTracer, Option<&TauTable>),
    gpu: Option<(&crate::trace::gpu_tracer::GpuPairTracer, &wgpu::Queue)>,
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
    let mut reuse = ReuseCounts::default();
    match gpu {
        Some((gpu, queue)) if channels > 0 => {
            flagged_pairs = trace_on_gpu(tracer, gpu, queue, &pairs, &mut entries)?
        }
        _ if channels > 0 => {
            reuse = trace_new_pairs(tracer, (&offsets, &ids, &pairs), previous, &mut entries)
        }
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
            carried_pairs: reuse.carried,
            mirrored_pairs: reuse.mirrored,
            search,
            trace: traced.elapsed(),
            readback: Duration::ZERO,
        },
    })
}

/// Traces on the CPU the pairs of `rows` (offsets, ids and the pairs they list) that neither
/// `previous` nor their reverse gives, and fills `entries` with every pair's.
fn trace_new_pairs(
    tracer: &vnm_bake::PairTracer,
    (offsets, ids, pairs): (&[u32], &[u32], &[[u32; 2]]),
    previous: Option<&TauTable>,
    entries: &mut [u16],
) -> ReuseCounts {
    let channels = tracer.channels();
    // Entries carry over only between tables traced alike, quantized alike.
    let previous = previous
        .filter(|p| !p.build.gpu_trace && p.channels == channels && p.scale == tracer.scale());
    let plan = PairSources::plan(offsets, ids, previous);
    let traced_pairs: Vec<[u32; 2]> = plan.to_trace().iter().map(|k| pairs[*k]).collect();
    let mut traced = vec![0u16; traced_pairs.len() * channels];
    tracer.trace(&traced_pairs, &mut traced);
    let counts = plan.fill(channels, &traced, previous, entries);
    tracing::debug!(
        "tau table: {} pairs traced, {} carried over from the previous table, {} mirrored",
        counts.traced,
        counts.carried,
        counts.mirrored
    );
    counts
}

/// Traces `pairs` with the GPU tracer (the same segments and quantization as
/// [`vnm_bake::PairTracer`]); pairs it flags, and equal ids, go to the CPU tracer. Returns the
/// number of flagged pairs.
fn trace_on_gpu(
    tracer: &vnm_bake::PairTracer,
    gpu: &crate::trace::gpu_tracer::GpuPairTracer,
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
/// `status(k)`, [`crate::model::gpu_data::TRACE_OK`] when exact) of `pairs` into `entries`; pairs it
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
        if status(k) != crate::model::gpu_data::TRACE_OK {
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

/// Builds the table on the GPU: the pair search ([`crate::tables::gpu_search`]) in `light_map` (the
/// VNM light map as rendered), the pairs expanded into segments and traced by `gpu` where given
/// (flagged pairs on the CPU), else by `tracer` (with `previous` as [`build_table`] takes it);
/// the ids and lengths read back and quantized as [`build_table`] does. `None` when the search
/// must run on the CPU instead (a buffer past one storage binding; logged). Refuses a table
/// over `max_bytes` as [`build_table`] does.
#[allow(clippy::too_many_arguments)]
pub fn build_table_on_gpu(
    bake: &vnm_bake::Bake,
    (tracer, previous): (&vnm_bake::PairTracer, Option<&TauTable>),
    search: &crate::tables::gpu_search::TableSearch,
    gpu: Option<&crate::trace::gpu_tracer::GpuPairTracer>,
    (device, queue): (&wgpu::Device, &wgpu::Queue),
    light_map: &wgpu::Texture,
    inputs: &TableInputs,
    max_bytes: u64,
) -> Result<Option<TauTable>> {
    use crate::tables::gpu_search::SearchOutcome;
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
    let mut reuse = ReuseCounts::default();
    let gpu = gpu.filter(|_| channels > 0);
    if let Some(gpu) = gpu {
        let chunk = GPU_TRACE_CHUNK.min(pairs.len().max(1));
        let segments = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("table segments"),
            size: chunk as u64 * crate::trace::gpu_tracer::GpuPairTracer::PAIR_BYTES,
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
            crate::gpu::util::wait(device)?;
            let traced = Instant::now();
            trace += traced - started;
            let words = crate::tables::gpu_search::map_words(device, &map)?;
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
        reuse = trace_new_pairs(tracer, (&offsets, &ids, &pairs), previous, &mut entries);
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
            carried_pairs: reuse.carried,
            mirrored_pairs: reuse.mirrored,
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
    let mut search = crate::tables::gpu_search::TableSearch::new(device, &inner_points(&tracer))?;
    search.set_row_bound(row_bound);
    match search.search(queue, light_map, bake, inputs, 0, u64::MAX)? {
        crate::tables::gpu_search::SearchOutcome::Rows(rows) => {
            let ids = rows.read_ids(queue)?;
            Ok((rows.offsets, ids, rows.flagged_rows))
        }
        crate::tables::gpu_search::SearchOutcome::UseCpu(why) => Err(RenderError::Unsupported(
            format!("the GPU search cannot take this table: {why}"),
        )),
    }
}

/// The pair tracer's segment endpoint of every surface voxel, as the GPU tracer reads it (f32).
fn inner_points(tracer: &vnm_bake::PairTracer) -> Vec<Vec3> {
    (0..tracer.surface_count() as u32)
        .map(|i| tracer.segment(i, i).0.as_vec3())
        .collect()
}

/// The light map a table is built from: on the GPU (searched there) or read back.
pub(crate) enum LightMap {
    /// The texels, row-major from the top ([`candidate_rows`]).
    Texels(Vec<u32>),
    /// The texture as rendered, or a copy ([`crate::tables::gpu_search`]).
    Texture(wgpu::Texture),
}

/// How a table is built: its size limit (refused past it) and where its pairs are traced.
#[derive(Clone, Copy, Debug)]
pub(crate) struct BuildOptions {
    /// The most bytes the table may take (`build_table`'s refusal).
    pub(crate) max_bytes: u64,
    /// Where the pairs are traced (on the GPU only where the GPU tracer supports the scene).
    pub(crate) trace: Processor,
}

/// The pair tracers of a light bake: the CPU one (the twin and the fallback), the GPU one
/// where it supports the scene (at most 16 media; open meshes by the CPU's winding lattices),
/// made by the first build that traces on the GPU, and the GPU pair search.
pub(crate) struct Tracers {
    cpu: vnm_bake::PairTracer,
    /// `None` inside: the scene is not supported or the tracer could not be made (logged).
    gpu: OnceLock<Option<crate::trace::gpu_tracer::GpuPairTracer>>,
    search: Option<crate::tables::gpu_search::TableSearch>,
    device: wgpu::Device,
}

impl Tracers {
    /// Builds the CPU tracer (the meshes' BVH and, for open meshes, their winding lattices, which
    /// a GPU tracer shares) and the GPU search.
    pub(crate) fn new(device: &wgpu::Device, bake: &vnm_bake::Bake) -> Result<Self> {
        let clock = Instant::now();
        let cpu =
            vnm_bake::PairTracer::new(bake).map_err(|e| RenderError::InvalidBake(e.to_string()))?;
        tracing::debug!("CPU pair tracer built in {:?}", clock.elapsed());
        let search = match crate::tables::gpu_search::TableSearch::new(device, &inner_points(&cpu))
        {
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
    fn gpu(
        &self,
        queue: &wgpu::Queue,
        bake: &vnm_bake::Bake,
    ) -> Option<&crate::trace::gpu_tracer::GpuPairTracer> {
        self.gpu
            .get_or_init(|| {
                let lattices = self.cpu.winding_lattices();
                match crate::trace::gpu_tracer::GpuPairTracer::with_pair_tracer(
                    &self.device,
                    queue,
                    bake,
                    &self.cpu,
                ) {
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

    /// The CPU tracer (the twin, the fallback, and the meshes' first hits).
    pub(crate) fn cpu(&self) -> &vnm_bake::PairTracer {
        &self.cpu
    }

    /// Exact per-channel lengths of `segments` into `lengths` (`channels` a segment, world
    /// units): on the GPU when `trace` asks for it and the GPU tracer supports the scene (in f32;
    /// the segments it flags as uncertain are traced again on the CPU), else on the CPU (f64).
    pub(crate) fn segment_lengths(
        &self,
        queue: &wgpu::Queue,
        bake: &vnm_bake::Bake,
        segments: &[[glam::DVec3; 2]],
        trace: Processor,
        lengths: &mut [f64],
    ) -> Result<()> {
        let channels = self.cpu.channels();
        let gpu = match trace {
            Processor::Gpu => self.gpu(queue, bake).filter(|g| g.channels() == channels),
            Processor::Cpu => None,
        };
        let Some(gpu) = gpu.filter(|_| channels > 0 && !segments.is_empty()) else {
            self.cpu.segment_lengths(segments, lengths);
            return Ok(());
        };
        let pairs: Vec<(Vec3, Vec3)> = segments
            .iter()
            .map(|[a, b]| (a.as_vec3(), b.as_vec3()))
            .collect();
        let traced = gpu.trace(queue, &pairs)?;
        let mut redo = Vec::new();
        for (i, status) in traced.status.iter().enumerate() {
            if *status == crate::model::gpu_data::TRACE_OK {
                for (out, l) in lengths[i * channels..(i + 1) * channels]
                    .iter_mut()
                    .zip(traced.pair(i))
                {
                    *out = f64::from(*l);
                }
            } else {
                redo.push(i);
            }
        }
        if !redo.is_empty() {
            let again: Vec<[glam::DVec3; 2]> = redo.iter().map(|i| segments[*i]).collect();
            let mut exact = vec![0.0; again.len() * channels];
            self.cpu.segment_lengths(&again, &mut exact);
            for (n, i) in redo.iter().enumerate() {
                lengths[i * channels..(i + 1) * channels]
                    .copy_from_slice(&exact[n * channels..(n + 1) * channels]);
            }
        }
        Ok(())
    }

    /// The table for `inputs` from `light_map`: searched on the GPU when it is there and the
    /// search can take it, else on the CPU (the light map read back); traced on the GPU when
    /// `trace` asks for it and the GPU tracer supports the scene, else on the CPU, where the
    /// pairs of `previous` (the table before, for another light) are carried over.
    pub(crate) fn build(
        &self,
        (queue, bake): (&wgpu::Queue, &vnm_bake::Bake),
        light_map: &LightMap,
        inputs: &TableInputs,
        previous: Option<&TauTable>,
        options: BuildOptions,
    ) -> Result<TauTable> {
        let BuildOptions { max_bytes, trace } = options;
        let gpu = if trace == Processor::Gpu {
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
                        bake,
                        (&self.cpu, previous),
                        search,
                        gpu,
                        device,
                        texture,
                        inputs,
                        max_bytes,
                    )? {
                        return Ok(table);
                    }
                }
                let clock = Instant::now();
                let vnm = crate::gpu::readback::read_u32_texture(&self.device, queue, texture)?;
                tracing::debug!("light map read back in {:?}", clock.elapsed());
                std::borrow::Cow::Owned(vnm)
            }
        };
        build_table(
            bake,
            (&self.cpu, previous),
            gpu.map(|g| (g, queue)),
            &vnm,
            inputs,
            max_bytes,
        )
    }
}
