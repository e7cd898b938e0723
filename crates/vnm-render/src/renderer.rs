//! The renderer: the bake on the GPU, the passes, the target pool and the pipeline cache.

use std::sync::Arc;
use std::time::Duration;

use crate::error::{RenderError, Result};
use crate::gather_pass::GatherPass;
use crate::gpu_data::{FrameUniforms, MediaUniforms};
use crate::graph::{self, FrameSize, Pass, PipelineCache, Slot, TargetPool, Timing};
use crate::params::FrameParams;
pub use crate::params::{Method, RenderSettings};
use crate::readback::FrameData;
use crate::scene_gpu::SceneGpu;
use crate::surface_pass::{surface_layout, SurfacePass};

/// Wall-clock time of each pass of the latest frame (after `device.poll`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FrameTimings {
    /// `(pass name, time)` in execution order; empty when the frame was not timed.
    pub passes: Vec<(&'static str, Duration)>,
    /// How they were measured.
    pub timing: Timing,
}

/// Renders one bake; the CLI and the app both use it.
pub struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    bake: Arc<vnm_bake::Bake>,
    scene: SceneGpu,
    frame_buffer: wgpu::Buffer,
    media_buffer: wgpu::Buffer,
    shared: wgpu::BindGroup,
    light: SurfacePass,
    camera: SurfacePass,
    gather: GatherPass,
    targets: TargetPool,
    pipelines: PipelineCache,
    last: Option<(RenderSettings, FrameParams)>,
    gpu_timestamps: bool,
}

impl Renderer {
    /// Uploads `bake` (mesh, LUT split across storage bindings, voxel-to-surface-id map, labels).
    /// The bake is shared, not copied: the app hands the same `Arc` to its reference jobs.
    pub fn new(
        device: wgpu::Device,
        queue: wgpu::Queue,
        bake: Arc<vnm_bake::Bake>,
    ) -> Result<Self> {
        let scene = SceneGpu::new(&device, &queue, &bake)?;
        let uniform = |label: &str, size: usize| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: size as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        let frame_buffer = uniform("vnm frame", std::mem::size_of::<FrameUniforms>());
        let media_buffer = uniform("vnm media", std::mem::size_of::<MediaUniforms>());
        let entry = |binding| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::VERTEX_FRAGMENT | wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        let shared_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("vnm shared"),
            entries: &[entry(0), entry(1)],
        });
        let shared = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("vnm shared"),
            layout: &shared_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: frame_buffer.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: media_buffer.as_entire_binding(),
                },
            ],
        });
        let surface = surface_layout(&device);
        Ok(Self {
            light: crate::light_pass::light_pass(&shared_layout, &surface),
            camera: crate::camera_pass::camera_pass(&shared_layout, &surface),
            gather: GatherPass::new(&device, &shared_layout),
            device,
            queue,
            bake,
            scene,
            frame_buffer,
            media_buffer,
            shared,
            targets: TargetPool::default(),
            pipelines: PipelineCache::default(),
            last: None,
            gpu_timestamps: false,
        })
    }

    /// Times frames with GPU timestamp queries instead of the wall clock. Refused when the device
    /// lacks `TIMESTAMP_QUERY`; on llvmpipe the readings are wrong (use the wall clock there, as
    /// [`crate::headless_device`] arranges by enabling timestamps only on real GPUs).
    pub fn use_gpu_timestamps(&mut self, on: bool) -> Result<()> {
        if on
            && !self
                .device
                .features()
                .contains(wgpu::Features::TIMESTAMP_QUERY)
        {
            return Err(RenderError::InvalidSettings(
                "this device was created without TIMESTAMP_QUERY".into(),
            ));
        }
        self.gpu_timestamps = on;
        Ok(())
    }

    /// The bake being rendered.
    pub fn bake(&self) -> &Arc<vnm_bake::Bake> {
        &self.bake
    }

    /// The device.
    pub fn device(&self) -> &wgpu::Device {
        &self.device
    }

    /// The queue.
    pub fn queue(&self) -> &wgpu::Queue {
        &self.queue
    }

    /// Number of storage bindings the LUT occupies.
    pub fn lut_bindings(&self) -> u32 {
        self.scene.lut_chunk_count
    }

    /// The parameters `settings` gives on this device (the uniforms the passes will read).
    pub fn params(&self, settings: &RenderSettings) -> Result<FrameParams> {
        let mut params = FrameParams::new(&self.bake, settings)?;
        params.frame.counts[3] = self.scene.lut_words_per_chunk;
        params.frame.lut[0] = self.scene.lut_bits;
        params.frame.lut[1] = self.scene.lut_chunk_count;
        Ok(params)
    }

    /// Renders a frame: light pass, camera pass, gather. Targets follow the settings' sizes.
    pub fn render(&mut self, settings: &RenderSettings) -> Result<FrameTimings> {
        let params = self.params(settings)?;
        let limit = self.device.limits().max_texture_dimension_2d;
        if settings.width.max(settings.height).max(settings.light_map) > limit {
            return Err(RenderError::InvalidSettings(format!(
                "a side of {} texels exceeds this device's limit of {limit}",
                settings.width.max(settings.height).max(settings.light_map)
            )));
        }
        self.queue
            .write_buffer(&self.frame_buffer, 0, bytemuck::bytes_of(&params.frame));
        self.queue
            .write_buffer(&self.media_buffer, 0, bytemuck::bytes_of(&params.media));
        let size = FrameSize {
            width: settings.width,
            height: settings.height,
            light_map: settings.light_map,
        };
        let passes: [&dyn Pass; 3] = [&self.gather, &self.light, &self.camera];
        let timing = match (settings.timed, self.gpu_timestamps) {
            (false, _) => Timing::Off,
            (true, false) => Timing::WallClock,
            (true, true) => Timing::GpuTimestamps,
        };
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let times = graph::execute(
            &self.device,
            &self.queue,
            &self.scene,
            &self.shared,
            &mut self.targets,
            &mut self.pipelines,
            &passes,
            size,
            timing,
        );
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(RenderError::Gpu(e.to_string()));
        }
        let times = times?;
        self.last = Some((settings.clone(), params));
        Ok(FrameTimings {
            passes: times,
            timing,
        })
    }

    /// The linear HDR radiance of the latest frame (Rgba32Float; alpha = coverage).
    pub fn radiance_texture(&self) -> Result<&wgpu::Texture> {
        Ok(&self.targets.get(Slot::Radiance)?.texture)
    }

    /// The kernel's mean tau of the latest frame (Rgba16Float: rgb tau, alpha 1 where a tap hit).
    pub fn tau_texture(&self) -> Result<&wgpu::Texture> {
        Ok(&self.targets.get(Slot::Tau)?.texture)
    }

    /// A target of the latest frame (the display pass reads the light maps and surface ids).
    pub(crate) fn target(&self, slot: Slot) -> Result<&crate::graph::Target> {
        self.targets.get(slot)
    }

    /// The settings and parameters of the latest frame.
    pub fn last_frame(&self) -> Option<&(RenderSettings, FrameParams)> {
        self.last.as_ref()
    }

    /// Reads every target of the latest frame back to the CPU.
    pub fn read_frame(&self) -> Result<FrameData> {
        let Some((settings, params)) = &self.last else {
            return Err(RenderError::Gpu("nothing has been rendered yet".into()));
        };
        crate::readback::read_frame(&self.device, &self.queue, &self.targets, settings, params)
    }
}
