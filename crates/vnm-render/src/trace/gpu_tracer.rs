//! The pair-trace pass (shaders/trace_pairs.wgsl, compute): for each pair of points, the exact
//! per-channel lengths of the segment between them through the meshes, on the GPU. CPU twin:
//! [`vnm_bake::ExactTracer`] (the tests compare both, tests/gpu/gpu_trace.rs).
//!
//! Group 0 is the tracer's scene ([`crate::program::bindings::mesh_bvh_group`], uploaded once from a
//! [`MeshBvh`]); another pass calling `trace_segment` (shaders/mesh_trace.wgsl) binds the same
//! group ([`GpuPairTracer::bvh_layout`], [`GpuPairTracer::bvh_group`]). Group 1 is one dispatch
//! ([`crate::program::bindings::trace_pairs_group`]):
//!
//! - `pairs: array<vec4<f32>>`: pair `i` is `pairs[2i].xyz -> pairs[2i+1].xyz` (w ignored),
//!   32 bytes a pair ([`GpuPairTracer::PAIR_BYTES`]);
//! - `pair_out: array<u32>`: `stride = channels + 1` words a pair
//!   ([`GpuPairTracer::out_bytes`]): `channels` f32 lengths (bit patterns), world units, then
//!   the status: [`TRACE_OK`](crate::model::gpu_data::TRACE_OK) or the bits
//!   [`TRACE_OVERFLOW`](crate::model::gpu_data::TRACE_OVERFLOW) (more crossings than the shader keeps:
//!   trace this pair on the CPU), [`TRACE_INVALID`](crate::model::gpu_data::TRACE_INVALID) (a
//!   non-finite point), [`TRACE_UNCERTAIN`](crate::model::gpu_data::TRACE_UNCERTAIN) (a grazing
//!   crossing) and [`TRACE_ASK`](crate::model::gpu_data::TRACE_ASK) (an open mesh where the CPU would
//!   ask the exact winding tree, or f32 could decide otherwise), with zero lengths.

use std::sync::mpsc;

use glam::Vec3;
use wgpu::util::DeviceExt;

use crate::error::{RenderError, Result};
use crate::model::gpu_data::{TracePairsUniforms, TRACE_OK};
use crate::program::bindings::BindGroupDecl;
use crate::program::pipelines::PipelineKey;
use crate::trace::mesh_bvh::MeshBvh;

/// Invocations per workgroup of `cs_trace_pairs`.
const GROUP_SIZE: u32 = 64;
/// Most workgroups along one dispatch dimension.
const MAX_GROUPS_X: u32 = 65535;
/// Pairs per submission of [`GpuPairTracer::trace`].
const TRACE_CHUNK: usize = 1 << 18;

/// Per-pair lengths read back by [`GpuPairTracer::trace`].
#[derive(Clone, Debug, PartialEq)]
pub struct PairLengths {
    /// Channels per pair.
    pub channels: usize,
    /// `lengths[i * channels + c]`: length of pair `i`'s segment in channel `c`, world units.
    pub lengths: Vec<f32>,
    /// Per pair, the status bits (`TRACE_*` in [`crate::model::gpu_data`]; 0: exact).
    pub status: Vec<u32>,
}

impl PairLengths {
    /// The lengths of pair `i`.
    pub fn pair(&self, i: usize) -> &[f32] {
        &self.lengths[i * self.channels..(i + 1) * self.channels]
    }

    /// Whether every pair is exact (no status bit set).
    pub fn all_exact(&self) -> bool {
        self.status.iter().all(|s| *s == TRACE_OK)
    }
}

/// Exact per-channel segment lengths through a bake's meshes, on the GPU.
pub struct GpuPairTracer {
    device: wgpu::Device,
    pipeline: wgpu::ComputePipeline,
    bvh_layout: wgpu::BindGroupLayout,
    bvh_group: wgpu::BindGroup,
    pairs: BindGroupDecl,
    pairs_layout: wgpu::BindGroupLayout,
    channels: u32,
    unsupported: Option<String>,
    bytes: u64,
}

impl GpuPairTracer {
    /// Bytes of one pair in the `pairs` buffer.
    pub const PAIR_BYTES: u64 = 32;

    /// Builds the BVH of `bake` and its open meshes' winding lattices ([`MeshBvh::build`]),
    /// uploads them and creates the pipeline. Fails on an inconsistent bake or buffers past the
    /// device's limits; a scene the tracer cannot resolve exactly still builds, with
    /// [`Self::supports_scene`] false.
    pub fn new(device: &wgpu::Device, queue: &wgpu::Queue, bake: &vnm_bake::Bake) -> Result<Self> {
        Self::from_bvh(device, queue, MeshBvh::build(bake)?)
    }

    /// [`Self::new`] from the meshes and the winding lattices of a CPU tracer of the same bake
    /// ([`vnm_bake::PairTracer::winding_lattices`]), so that both decide open meshes alike
    /// and neither is built twice.
    pub fn with_pair_tracer(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        bake: &vnm_bake::Bake,
        tracer: &vnm_bake::PairTracer,
    ) -> Result<Self> {
        Self::from_bvh(device, queue, MeshBvh::with_pair_tracer(bake, tracer)?)
    }

    /// Uploads a BVH built by [`MeshBvh::build`] and creates the pipeline; its
    /// [`MeshBvh::unsupported`] (or lattices past the device's limits) decides
    /// [`Self::supports_scene`].
    pub fn from_bvh(device: &wgpu::Device, queue: &wgpu::Queue, mut bvh: MeshBvh) -> Result<Self> {
        bvh.check_limits(&device.limits())?;
        if bvh.unsupported.is_none() {
            bvh.unsupported = bvh.lattices.exceeds(&device.limits());
        }
        let decl = crate::program::bindings::mesh_bvh_group();
        let bvh_layout = decl.create_layout(device);
        let pairs = crate::program::bindings::trace_pairs_group();
        let pairs_layout = pairs.create_layout(device);
        let storage = |label: &str, bytes: &[u8]| {
            // A binding may not be empty: one zeroed element stands in for none.
            let contents = if bytes.is_empty() {
                &[0u8; 48][..]
            } else {
                bytes
            };
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents,
                usage: wgpu::BufferUsages::STORAGE,
            })
        };
        let uniforms = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("trace uniforms"),
            contents: bytemuck::bytes_of(&bvh.uniforms),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let nodes = storage("trace nodes", bytemuck::cast_slice(&bvh.nodes));
        let triangles = storage("trace triangles", bytemuck::cast_slice(&bvh.triangles));
        let open = &bvh.lattices;
        // Without open meshes (or past the limits, when nothing reads it) one zero texel.
        let (size, texels): ([u32; 3], &[[u32; 2]]) =
            if bvh.unsupported.is_none() && open.size[0] > 0 {
                (open.size, &open.texels)
            } else {
                ([1; 3], &[[0, 0]])
            };
        let lattice = crate::gpu::util::volume_with_data(
            (device, queue),
            "trace lattice",
            wgpu::TextureFormat::Rg32Uint,
            size,
            bytemuck::cast_slice(texels),
        );
        let lattice_view = lattice.create_view(&Default::default());
        let fine = if bvh.unsupported.is_none() {
            &open.fine[..]
        } else {
            &[]
        };
        let fine = storage("trace fine cells", bytemuck::cast_slice(fine));
        let bvh_group = decl.create_group(
            device,
            &bvh_layout,
            vec![
                uniforms.as_entire_binding(),
                nodes.as_entire_binding(),
                triangles.as_entire_binding(),
                wgpu::BindingResource::TextureView(&lattice_view),
                fine.as_entire_binding(),
            ],
        );
        let key = PipelineKey::compute("trace_pairs.wgsl", &["cs_trace_pairs"]);
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let pipeline = crate::program::pipelines::compute_pipeline(
            device,
            &key,
            &[&bvh_layout, &pairs_layout],
        );
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(RenderError::Gpu(format!("trace_pairs.wgsl: {e}")));
        }
        let pipeline = match pipeline? {
            crate::program::pipelines::Pipeline::Compute(p) => p,
            crate::program::pipelines::Pipeline::Render(_) => {
                return Err(RenderError::Gpu(
                    "trace_pairs: not a compute pipeline".into(),
                ))
            }
        };
        let (node_bytes, triangle_bytes) = bvh.bytes();
        let (lattice_bytes, fine_bytes) = bvh.lattices.bytes();
        Ok(Self {
            device: device.clone(),
            pipeline,
            bvh_layout,
            bvh_group,
            pairs,
            pairs_layout,
            channels: bvh.uniforms.channel_count,
            unsupported: bvh.unsupported,
            bytes: node_bytes
                + triangle_bytes
                + lattice_bytes
                + fine_bytes
                + std::mem::size_of_val(&bvh.uniforms) as u64,
        })
    }

    /// Whether the GPU resolves this scene as [`vnm_bake::ExactTracer`] does (the pairs it
    /// cannot decide identically flagged): at most [`crate::model::gpu_data::MAX_TRACE_MEDIA`] media
    /// and open meshes' lattices within the device's limits. Otherwise callers use the CPU
    /// tracer ([`Self::unsupported_reason`] says why).
    pub fn supports_scene(&self) -> bool {
        self.unsupported.is_none()
    }

    /// Why [`Self::supports_scene`] is false, if it is.
    pub fn unsupported_reason(&self) -> Option<&str> {
        self.unsupported.as_deref()
    }

    /// Channels written per pair.
    pub fn channels(&self) -> usize {
        self.channels as usize
    }

    /// Bytes of the tracer's GPU buffers (BVH, triangles, lattices, uniforms).
    pub fn gpu_bytes(&self) -> u64 {
        self.bytes
    }

    /// Bytes of the `out` buffer for `count` pairs.
    pub fn out_bytes(&self, count: u32) -> u64 {
        u64::from(count) * u64::from(self.channels + 1) * 4
    }

    /// Group 0 of a shader that includes mesh_trace.wgsl: its layout.
    pub fn bvh_layout(&self) -> &wgpu::BindGroupLayout {
        &self.bvh_layout
    }

    /// Group 0 of a shader that includes mesh_trace.wgsl: the uploaded scene.
    pub fn bvh_group(&self) -> &wgpu::BindGroup {
        &self.bvh_group
    }

    /// Records the pass: traces `count` pairs of `pairs` (storage, [`Self::PAIR_BYTES`] a pair)
    /// into `out` (storage, [`Self::out_bytes`]). Fails when the scene is not supported (its
    /// results would not be exact) or a buffer is too small.
    pub fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        pairs: &wgpu::Buffer,
        count: u32,
        out: &wgpu::Buffer,
    ) -> Result<()> {
        if let Some(reason) = &self.unsupported {
            return Err(RenderError::InvalidSettings(format!(
                "the GPU mesh tracer does not support this scene: {reason}"
            )));
        }
        if count == 0 {
            return Ok(());
        }
        let need = u64::from(count) * Self::PAIR_BYTES;
        if pairs.size() < need || out.size() < self.out_bytes(count) {
            return Err(RenderError::InvalidSettings(format!(
                "trace of {count} pairs needs {need} bytes of pairs and {} of output; got {} and {}",
                self.out_bytes(count),
                pairs.size(),
                out.size()
            )));
        }
        let info = TracePairsUniforms {
            pair_count: count,
            stride: self.channels + 1,
            _pad0: 0,
            _pad1: 0,
        };
        let info = self
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("trace pairs info"),
                contents: bytemuck::bytes_of(&info),
                usage: wgpu::BufferUsages::UNIFORM,
            });
        let group = self.pairs.create_group(
            &self.device,
            &self.pairs_layout,
            vec![
                info.as_entire_binding(),
                pairs.as_entire_binding(),
                out.as_entire_binding(),
            ],
        );
        let groups = count.div_ceil(GROUP_SIZE);
        let x = groups.min(MAX_GROUPS_X);
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("trace pairs"),
            timestamp_writes: None,
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.bvh_group, &[]);
        pass.set_bind_group(1, &group, &[]);
        pass.dispatch_workgroups(x, groups.div_ceil(x), 1);
        Ok(())
    }

    /// Traces `pairs` and waits for the lengths (tests, tools): [`Self::encode`] in chunks.
    pub fn trace(&self, queue: &wgpu::Queue, pairs: &[(Vec3, Vec3)]) -> Result<PairLengths> {
        let channels = self.channels as usize;
        let mut result = PairLengths {
            channels,
            lengths: Vec::with_capacity(pairs.len() * channels),
            status: Vec::with_capacity(pairs.len()),
        };
        for chunk in pairs.chunks(TRACE_CHUNK) {
            let words = self.trace_chunk(queue, chunk)?;
            for record in words.chunks_exact(channels + 1) {
                result
                    .lengths
                    .extend(record[..channels].iter().map(|w| f32::from_bits(*w)));
                result.status.push(record[channels]);
            }
        }
        Ok(result)
    }

    fn trace_chunk(&self, queue: &wgpu::Queue, pairs: &[(Vec3, Vec3)]) -> Result<Vec<u32>> {
        let count = pairs.len() as u32;
        let data: Vec<[f32; 4]> = pairs
            .iter()
            .flat_map(|(a, b)| [a.extend(1.0).to_array(), b.extend(1.0).to_array()])
            .collect();
        let device = &self.device;
        let input = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("trace pairs"),
            contents: bytemuck::cast_slice(&data),
            usage: wgpu::BufferUsages::STORAGE,
        });
        let bytes = self.out_bytes(count);
        let usage = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC;
        let out = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("trace out"),
            size: bytes,
            usage,
            mapped_at_creation: false,
        });
        let read = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("trace read-back"),
            size: bytes,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("trace pairs"),
        });
        self.encode(&mut encoder, &input, count, &out)?;
        encoder.copy_buffer_to_buffer(&out, 0, &read, 0, bytes);
        queue.submit([encoder.finish()]);
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(RenderError::Gpu(format!("trace pairs: {e}")));
        }
        let (tx, rx) = mpsc::channel();
        read.map_async(wgpu::MapMode::Read, .., move |r| {
            let _ = tx.send(r);
        });
        crate::gpu::util::wait(device)?;
        let failed = |e: &dyn std::fmt::Display| RenderError::Gpu(format!("trace read-back: {e}"));
        rx.recv().map_err(|e| failed(&e))?.map_err(|e| failed(&e))?;
        let words =
            bytemuck::cast_slice::<u8, u32>(&read.get_mapped_range(..).map_err(|e| failed(&e))?)
                .to_vec();
        read.unmap();
        Ok(words)
    }
}

#[cfg(test)]
mod tests {
    use crate::program::bindings::{mesh_bvh_group, trace_pairs_group};

    /// The pass's two groups stay within the default storage buffers of a compute stage.
    #[test]
    fn trace_groups_fit_the_default_storage_limits() {
        let storage = [mesh_bvh_group(), trace_pairs_group()]
            .iter()
            .flat_map(|g| g.bindings.clone())
            .filter(|b| {
                matches!(
                    b.kind,
                    crate::program::bindings::BindingKind::StorageArray(_)
                        | crate::program::bindings::BindingKind::StorageArrayOut(_)
                        | crate::program::bindings::BindingKind::StorageWords
                )
            })
            .count();
        // Nodes, triangles, fine lattice cells; pairs, output (the coarse lattice is a texture).
        assert_eq!(storage, 5);
        assert!(storage as u32 <= wgpu::Limits::default().max_storage_buffers_per_shader_stage);
    }
}
