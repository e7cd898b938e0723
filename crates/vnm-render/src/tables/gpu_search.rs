//! The light-space tau table's pair search on the GPU (shaders/table_search.wgsl, compute): for
//! every surface voxel (a row), the sorted distinct surface ids of the VNM light map within the
//! row's light-space footprint, read from the light map where it already is (a texture), never
//! from a CPU copy. CPU twin: [`crate::tables::cpu_search::candidate_rows`], texel by texel and bit for
//! bit (tests/gpu/light_table.rs).
//!
//! 1. The CPU places each row's footprint (its centre in light-map texels, O(S), the same f32
//!    arithmetic as the twin: a GPU fma in the projection would move footprint edges).
//! 2. `cs_count_rows`, one workgroup a row: its 64 invocations share the footprint's texel rows
//!    and insert the ids into a hash set in workgroup memory (twice [`TABLE_ROW_IDS`] slots); a
//!    row past the bound (a test may lower it, [`TableSearch::set_row_bound`]) or too large
//!    for one workgroup is flagged ([`ROW_FLAGGED`]). The S counts come back (4 bytes a row).
//! 3. The CPU sums them into the offsets and refuses a table over the device's budget
//!    (`tau_table::check_table_size`); flagged rows are searched on the CPU from the
//!    light map (read back only then) and their ids uploaded.
//! 4. `cs_write_rows`: the same search again, each id written at its offset plus its rank (the
//!    number of smaller ids in the set): the row sorted.
//! 5. `cs_expand_pairs` (per chunk of the pair tracer): pair `k`'s row by binary search of the
//!    offsets, its segment between the two surface voxels' inner points, as
//!    [`vnm_bake::PairTracer::segment`] gives it, for [`crate::trace::gpu_tracer::GpuPairTracer::encode`].
//!
//! Buffers (group 0, `program::bindings::table_search_group`): `row_texel` (vec2 f32 a row),
//! `row_words` (the counts, then the S + 1 offsets), `row_ids` (u32 a pair), `inner_points`
//! (vec4 f32, w = 1, a surface voxel), `pair_segments` (two vec4 a pair), `search_status` (one
//! counter: rows whose two searches disagreed, always 0 unless the device misbehaves).

use std::sync::mpsc;

use glam::Vec3;
use wgpu::util::DeviceExt;

use crate::error::{Amount, Remedy, RenderError, Result};
use crate::model::gpu_data::{TableSearchUniforms, ROW_FLAGGED, TABLE_ROW_IDS};
use crate::program::bindings::BindGroupDecl;
use crate::program::pipelines::PipelineKey;
use crate::tables::cpu_search::Footprints;
use crate::tables::tau_table::TableInputs;

/// Invocations per workgroup of the three entry points.
const GROUP_SIZE: u32 = 64;
/// Most workgroups along one dispatch dimension.
const MAX_GROUPS_X: u32 = 65535;
/// Row positions at or past this many texels lose integer precision: such a light map or radius
/// is searched on the CPU.
const MAX_TEXELS: f32 = 16_777_216.0;
// The shader's hash set has twice the bound's slots (`HASH_SLOTS` in table_search.wgsl).
const _: () = assert!(2 * TABLE_ROW_IDS == 256);

/// Stands for a row whose centre is not finite: its footprint is empty on the GPU as on the CPU.
const NO_TEXEL: [f32; 2] = [-1.0e30, -1.0e30];

/// The GPU pair search of one bake's surface voxels (pipelines and the voxels' inner points,
/// built once).
pub struct TableSearch {
    device: wgpu::Device,
    decl: BindGroupDecl,
    layout: wgpu::BindGroupLayout,
    count: wgpu::ComputePipeline,
    write: wgpu::ComputePipeline,
    expand: wgpu::ComputePipeline,
    inner_points: wgpu::Buffer,
    surface_count: u32,
    row_bound: u32,
}

/// The rows a [`TableSearch`] found: the offsets on the CPU, the ids on the GPU.
pub struct GpuRows {
    /// Row `r`'s pairs are `offsets[r]..offsets[r + 1]` (S + 1 words).
    pub offsets: Vec<u32>,
    /// Rows searched on the CPU (more distinct ids than the bound).
    pub flagged_rows: usize,
    device: wgpu::Device,
    uniforms: TableSearchUniforms,
    light_map: wgpu::Texture,
    row_texel: wgpu::Buffer,
    row_words: wgpu::Buffer,
    ids: wgpu::Buffer,
    status: wgpu::Buffer,
}

/// What [`TableSearch::search`] gives: the rows, or why the CPU search must do it instead.
pub enum SearchOutcome {
    /// Found on the GPU.
    Rows(Box<GpuRows>),
    /// A buffer would exceed one storage binding, or the footprint's texel coordinates exceed
    /// f32's integers: search on the CPU ([`crate::tables::cpu_search::candidate_rows`]).
    UseCpu(String),
}

impl TableSearch {
    /// Builds the pipelines and uploads the surface voxels' `inner_points` (the pair tracer's
    /// segment endpoints, [`vnm_bake::PairTracer::segment`]).
    pub fn new(device: &wgpu::Device, inner_points: &[Vec3]) -> Result<Self> {
        let decl = crate::program::bindings::table_search_group();
        let layout = decl.create_layout(device);
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let pipeline = |entry: &'static [&'static str]| -> Result<wgpu::ComputePipeline> {
            let key = PipelineKey::compute("table_search.wgsl", entry);
            match crate::program::pipelines::compute_pipeline(device, &key, &[&layout])? {
                crate::program::pipelines::Pipeline::Compute(p) => Ok(p),
                crate::program::pipelines::Pipeline::Render(_) => Err(RenderError::Gpu(
                    "table_search: not a compute pipeline".into(),
                )),
            }
        };
        let count = pipeline(&["cs_count_rows"])?;
        let write = pipeline(&["cs_write_rows"])?;
        let expand = pipeline(&["cs_expand_pairs"])?;
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(RenderError::Gpu(format!("table_search.wgsl: {e}")));
        }
        let points: Vec<[f32; 4]> = inner_points
            .iter()
            .map(|p| p.extend(1.0).to_array())
            .collect();
        let bytes = 16 * points.len().max(1) as u64;
        if bytes > device.limits().max_storage_buffer_binding_size {
            return Err(RenderError::too_large(
                format!("the {} surface voxels' points", points.len()),
                Amount::Bytes(bytes),
                Amount::Bytes(device.limits().max_storage_buffer_binding_size),
                &[Remedy::LowerResolution],
            ));
        }
        let surface_count = u32::try_from(points.len()).map_err(|_| {
            RenderError::too_large(
                "the surface voxels",
                Amount::Count(points.len() as u64, "surface voxels"),
                Amount::Count(u64::from(u32::MAX), "surface voxels"),
                &[Remedy::LowerResolution],
            )
        })?;
        let inner_points = storage_init(device, "table inner points", &points);
        Ok(Self {
            device: device.clone(),
            decl,
            layout,
            count,
            write,
            expand,
            inner_points,
            surface_count,
            row_bound: TABLE_ROW_IDS,
        })
    }

    /// Lowers the most distinct ids a row keeps on the GPU (1 ..= [`TABLE_ROW_IDS`]): rows past
    /// it go to the CPU. For the tests of that path; the default is [`TABLE_ROW_IDS`].
    pub fn set_row_bound(&mut self, bound: u32) {
        self.row_bound = bound.clamp(1, TABLE_ROW_IDS);
    }

    /// Searches the rows of `bake` under `inputs` in `light_map` (the VNM light map, R32Uint,
    /// `inputs.light_map` texels a side): counts, offsets, ids. Refuses a table of `channels`
    /// entries a pair over `max_bytes` as [`crate::tables::build::build_table`] does.
    pub fn search(
        &self,
        queue: &wgpu::Queue,
        light_map: &wgpu::Texture,
        bake: &vnm_bake::Bake,
        inputs: &TableInputs,
        channels: usize,
        max_bytes: u64,
    ) -> Result<SearchOutcome> {
        let size = inputs.light_map;
        if light_map.width() != size
            || light_map.height() != size
            || light_map.format() != wgpu::TextureFormat::R32Uint
        {
            return Err(RenderError::Gpu(format!(
                "light map of {}x{} {:?}, expected {size}x{size} R32Uint",
                light_map.width(),
                light_map.height(),
                light_map.format()
            )));
        }
        let s = bake.surface_voxels.len();
        if s as u32 != self.surface_count {
            return Err(RenderError::InvalidBake(format!(
                "the table search was built for {} surface voxels, the bake has {s}",
                self.surface_count
            )));
        }
        let footprints = Footprints::new(bake, inputs);
        let radius = footprints.radius;
        if !radius.is_finite() || radius < 0.0 {
            return Err(RenderError::InvalidSettings(format!(
                "the tau table's footprint radius is {radius} texels"
            )));
        }
        if radius + size as f32 >= MAX_TEXELS {
            return Ok(SearchOutcome::UseCpu(format!(
                "a footprint of {radius} texels on a {size}-texel light map"
            )));
        }
        let max_binding = self.device.limits().max_storage_buffer_binding_size;
        let row_bytes = 8 * (s as u64 + 1);
        if row_bytes > max_binding {
            return Ok(SearchOutcome::UseCpu(format!(
                "{s} rows exceed one storage binding"
            )));
        }
        let texels: Vec<[f32; 2]> = footprints
            .texel
            .iter()
            .map(|t| t.map_or(NO_TEXEL, |t| t.to_array()))
            .collect();
        let device = &self.device;
        let uniforms = TableSearchUniforms {
            row_count: s as u32,
            light_map: size,
            row_bound: self.row_bound,
            surface_count: s as u32,
            radius,
            radius2: radius * radius,
            pair_base: 0,
            pair_count: 0,
        };
        let row_texel = storage_init(device, "table row texels", &texels);
        let words = vec![0u32; s + 1];
        let row_words = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("table row words"),
            contents: bytemuck::cast_slice(&words),
            usage: wgpu::BufferUsages::STORAGE
                | wgpu::BufferUsages::COPY_SRC
                | wgpu::BufferUsages::COPY_DST,
        });
        let status = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("table search status"),
            contents: &[0u8; 4],
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        });
        let mut rows = GpuRows {
            offsets: Vec::new(),
            flagged_rows: 0,
            device: device.clone(),
            uniforms,
            light_map: light_map.clone(),
            row_texel,
            row_words,
            ids: words_buffer(device, "table row ids (none yet)", 1),
            status,
        };
        // Pass 1: the counts.
        let counts = {
            let placeholder = storage(device, "table segments (none)", 32);
            let group = self.group(&rows, &uniforms, &placeholder);
            let counts = crate::gpu::util::read_back(
                device,
                queue,
                "table row counts",
                4 * s.max(1) as u64,
                |encoder, out| {
                    self.dispatch_rows(encoder, &self.count, &group, s as u32, "table count rows");
                    encoder.copy_buffer_to_buffer(&rows.row_words, 0, out, 0, 4 * s as u64);
                },
            )?;
            bytemuck::pod_collect_to_vec::<u8, u32>(&counts)
        };
        // The offsets, with the flagged rows searched on the CPU.
        let flagged: Vec<usize> = (0..s).filter(|r| counts[*r] == ROW_FLAGGED).collect();
        let mut cpu_rows = Vec::with_capacity(flagged.len());
        if !flagged.is_empty() {
            let vnm = crate::gpu::readback::read_u32_texture(device, queue, light_map)?;
            let mut row = Vec::new();
            for r in &flagged {
                footprints.row(*r, &vnm, size as usize, &mut row);
                cpu_rows.push((*r, row.clone()));
            }
        }
        let mut offsets = Vec::with_capacity(s + 1);
        offsets.push(0u32);
        let mut flagged_rows = cpu_rows.iter().peekable();
        let mut total = 0u64;
        for (r, count) in counts.iter().take(s).enumerate() {
            let n = match flagged_rows.peek() {
                Some((f, row)) if *f == r => {
                    let n = row.len() as u64;
                    flagged_rows.next();
                    n
                }
                _ => u64::from(*count),
            };
            total += n;
            offsets.push(
                u32::try_from(total).map_err(|_| crate::tables::tau_table::too_many_pairs())?,
            );
        }
        let pairs = total as usize;
        crate::tables::tau_table::check_table_size(s, pairs, channels, max_bytes)?;
        if 4 * pairs as u64 > max_binding {
            return Ok(SearchOutcome::UseCpu(format!(
                "{pairs} pairs' ids exceed one storage binding"
            )));
        }
        // Pass 2: the ids.
        queue.write_buffer(&rows.row_words, 0, bytemuck::cast_slice(&offsets));
        rows.ids = words_buffer(device, "table row ids", pairs.max(1));
        for (r, row) in &cpu_rows {
            if !row.is_empty() {
                let at = 4 * u64::from(offsets[*r]);
                queue.write_buffer(&rows.ids, at, bytemuck::cast_slice(row));
            }
        }
        let placeholder = storage(device, "table segments (none)", 32);
        let group = self.group(&rows, &uniforms, &placeholder);
        let status =
            crate::gpu::util::read_back(device, queue, "table search", 4, |encoder, out| {
                self.dispatch_rows(encoder, &self.write, &group, s as u32, "table write rows");
                encoder.copy_buffer_to_buffer(&rows.status, 0, out, 0, 4);
            })?;
        let mismatched = u32::from_le_bytes([status[0], status[1], status[2], status[3]]);
        if mismatched != 0 {
            return Err(RenderError::Gpu(format!(
                "the table search found {mismatched} row(s) differently in its two passes"
            )));
        }
        rows.offsets = offsets;
        rows.flagged_rows = flagged.len();
        Ok(SearchOutcome::Rows(Box::new(rows)))
    }

    /// Records the expansion of pairs `base .. base + count` of `rows` into `segments` (storage,
    /// [`crate::trace::gpu_tracer::GpuPairTracer::PAIR_BYTES`] a pair), the pair tracer's input.
    pub fn encode_segments(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        rows: &GpuRows,
        base: u32,
        count: u32,
        segments: &wgpu::Buffer,
    ) -> Result<()> {
        if count == 0 {
            return Ok(());
        }
        let pairs = rows.pair_count() as u64;
        if u64::from(base) + u64::from(count) > pairs
            || segments.size()
                < u64::from(count) * crate::trace::gpu_tracer::GpuPairTracer::PAIR_BYTES
        {
            return Err(RenderError::InvalidSettings(format!(
                "segments {base}..{} of {pairs} pairs into {} bytes",
                u64::from(base) + u64::from(count),
                segments.size()
            )));
        }
        let uniforms = TableSearchUniforms {
            pair_base: base,
            pair_count: count,
            ..rows.uniforms
        };
        let group = self.group(rows, &uniforms, segments);
        self.dispatch(encoder, &self.expand, &group, count, "table expand pairs");
        Ok(())
    }

    fn group(
        &self,
        rows: &GpuRows,
        uniforms: &TableSearchUniforms,
        segments: &wgpu::Buffer,
    ) -> wgpu::BindGroup {
        let info = self
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("table search info"),
                contents: bytemuck::bytes_of(uniforms),
                usage: wgpu::BufferUsages::UNIFORM,
            });
        let view = rows
            .light_map
            .create_view(&wgpu::TextureViewDescriptor::default());
        self.decl.create_group(
            &self.device,
            &self.layout,
            vec![
                info.as_entire_binding(),
                wgpu::BindingResource::TextureView(&view),
                rows.row_texel.as_entire_binding(),
                rows.row_words.as_entire_binding(),
                rows.ids.as_entire_binding(),
                self.inner_points.as_entire_binding(),
                segments.as_entire_binding(),
                rows.status.as_entire_binding(),
            ],
        )
    }

    /// One invocation per item, [`GROUP_SIZE`] a workgroup.
    fn dispatch(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        pipeline: &wgpu::ComputePipeline,
        group: &wgpu::BindGroup,
        invocations: u32,
        label: &str,
    ) {
        self.dispatch_rows(
            encoder,
            pipeline,
            group,
            invocations.div_ceil(GROUP_SIZE),
            label,
        );
    }

    /// One workgroup per item (a row of the search).
    fn dispatch_rows(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        pipeline: &wgpu::ComputePipeline,
        group: &wgpu::BindGroup,
        groups: u32,
        label: &str,
    ) {
        if groups == 0 {
            return;
        }
        let x = groups.min(MAX_GROUPS_X);
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some(label),
            timestamp_writes: None,
        });
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, group, &[]);
        pass.dispatch_workgroups(x, groups.div_ceil(x), 1);
    }
}

impl GpuRows {
    /// Number of (row, s_in) pairs.
    pub fn pair_count(&self) -> usize {
        self.offsets.last().copied().unwrap_or(0) as usize
    }

    /// Reads the rows' ids back (sorted within each row).
    pub fn read_ids(&self, queue: &wgpu::Queue) -> Result<Vec<u32>> {
        let pairs = self.pair_count();
        if pairs == 0 {
            return Ok(Vec::new());
        }
        let bytes = 4 * pairs as u64;
        let out =
            crate::gpu::util::read_back(&self.device, queue, "table ids", bytes, |e, out| {
                e.copy_buffer_to_buffer(&self.ids, 0, out, 0, bytes);
            })?;
        Ok(bytemuck::pod_collect_to_vec(&out))
    }
}

/// The bits of `a + b` for each pair of non-negative finite f32 values, as the search's sum
/// (`add_positive` in shaders/table_search.wgsl) computes it on `device`: the tests compare it
/// with the CPU's f32 addition.
#[doc(hidden)]
pub fn check_add_positive(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    pairs: &[(f32, f32)],
) -> Result<Vec<u32>> {
    let decl = crate::program::bindings::table_search_group();
    let layout = decl.create_layout(device);
    let key = PipelineKey::compute("table_search.wgsl", &["cs_check_add"]);
    let pipeline = match crate::program::pipelines::compute_pipeline(device, &key, &[&layout])? {
        crate::program::pipelines::Pipeline::Compute(p) => p,
        crate::program::pipelines::Pipeline::Render(_) => {
            return Err(RenderError::Gpu(
                "cs_check_add: not a compute pipeline".into(),
            ))
        }
    };
    let n = pairs.len();
    let points: Vec<[f32; 4]> = pairs.iter().map(|(a, b)| [*a, *b, 0.0, 0.0]).collect();
    let inner_points = storage_init(device, "check inputs", &points);
    let uniforms = TableSearchUniforms {
        row_count: 1,
        light_map: 1,
        row_bound: 1,
        surface_count: 0,
        radius: 0.0,
        radius2: 0.0,
        pair_base: 0,
        pair_count: n as u32,
    };
    let light_map = device.create_texture(&crate::gpu::util::texture_2d(
        "check light map",
        (1, 1),
        wgpu::TextureFormat::R32Uint,
        wgpu::TextureUsages::TEXTURE_BINDING,
        &[],
    ));
    let search = TableSearch {
        device: device.clone(),
        decl,
        layout,
        count: pipeline.clone(),
        write: pipeline.clone(),
        expand: pipeline,
        inner_points,
        surface_count: 0,
        row_bound: 1,
    };
    let rows = GpuRows {
        offsets: vec![0],
        flagged_rows: 0,
        device: device.clone(),
        uniforms,
        light_map,
        row_texel: storage(device, "check texels", 8),
        row_words: words_buffer(device, "check words", 2),
        ids: words_buffer(device, "check sums", n.max(1)),
        status: words_buffer(device, "check status", 1),
    };
    let segments = storage(device, "check segments", 32);
    let group = search.group(&rows, &uniforms, &segments);
    let bytes = 4 * n as u64;
    let out = crate::gpu::util::read_back(device, queue, "check sums", bytes.max(4), |e, out| {
        search.dispatch(e, &search.expand, &group, n as u32, "check add");
        e.copy_buffer_to_buffer(&rows.ids, 0, out, 0, bytes);
    })?;
    Ok(bytemuck::pod_collect_to_vec::<u8, u32>(&out)[..n].to_vec())
}

/// Maps a submitted `MAP_READ` buffer and returns its words (waits for the device).
pub(crate) fn map_words(device: &wgpu::Device, buffer: &wgpu::Buffer) -> Result<Vec<u32>> {
    let (tx, rx) = mpsc::channel();
    buffer.map_async(wgpu::MapMode::Read, .., move |r| {
        let _ = tx.send(r);
    });
    crate::gpu::util::wait(device)?;
    let failed = |e: &dyn std::fmt::Display| RenderError::Gpu(format!("table read-back: {e}"));
    rx.recv().map_err(|e| failed(&e))?.map_err(|e| failed(&e))?;
    let words =
        bytemuck::cast_slice::<u8, u32>(&buffer.get_mapped_range(..).map_err(|e| failed(&e))?)
            .to_vec();
    buffer.unmap();
    Ok(words)
}

/// A read-only storage buffer holding `data` (one zeroed element when empty: a binding may not
/// be empty).
fn storage_init<T: bytemuck::Pod + bytemuck::Zeroable>(
    device: &wgpu::Device,
    label: &str,
    data: &[T],
) -> wgpu::Buffer {
    let zero = [T::zeroed()];
    let data = if data.is_empty() { &zero[..] } else { data };
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents: bytemuck::cast_slice(data),
        usage: wgpu::BufferUsages::STORAGE,
    })
}

/// An uninitialized storage buffer of `bytes`.
fn storage(device: &wgpu::Device, label: &str, bytes: u64) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: bytes,
        usage: wgpu::BufferUsages::STORAGE,
        mapped_at_creation: false,
    })
}

/// A storage buffer of `words` u32 that can be written and copied out.
fn words_buffer(device: &wgpu::Device, label: &str, words: usize) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: 4 * words as u64,
        usage: wgpu::BufferUsages::STORAGE
            | wgpu::BufferUsages::COPY_SRC
            | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}
