//! The gather pass: one compute kernel for every method (shaders/gather.wgsl). Reads the camera
//! G-buffer, the light maps, the LUT chunks and the label volume; writes linear HDR radiance
//! (rgb, alpha = coverage) in Rgba32Float, the kernel's mean tau (for the debug views), and two
//! AOVs: the centre tap's tau and the kernel-weighted transmittance.

use crate::error::{RenderError, Result};
use crate::graph::{FrameSize, Pass, PassContext, Pipeline, PipelineKey, Slot, TargetDesc};
use crate::LUT_BINDINGS;

/// Format of the radiance output.
pub(crate) const RADIANCE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;
/// Format of the mean-tau output (rgb: tau per channel, alpha: 1 where a tap hit).
pub(crate) const TAU_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// Format of the AOV outputs: centre-tap tau and kernel transmittance (rgb, alpha: hit).
pub(crate) const AOV_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;

/// Storage outputs of the gather, in binding order from 6.
const OUTPUTS: [(Slot, wgpu::TextureFormat); 4] = [
    (Slot::Radiance, RADIANCE_FORMAT),
    (Slot::Tau, TAU_FORMAT),
    (Slot::CentreTau, AOV_FORMAT),
    (Slot::Transmittance, AOV_FORMAT),
];

const INPUTS: [Slot; 6] = [
    Slot::CameraPosition,
    Slot::CameraNormal,
    Slot::CameraId,
    Slot::LightIrradiance,
    Slot::LightVnm,
    Slot::LightPosition,
];

/// The gather pass with its bind group layouts.
pub(crate) struct GatherPass {
    shared_layout: wgpu::BindGroupLayout,
    scene_layout: wgpu::BindGroupLayout,
    targets_layout: wgpu::BindGroupLayout,
}

fn texture_entry(
    binding: u32,
    sample_type: wgpu::TextureSampleType,
    dim: wgpu::TextureViewDimension,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Texture {
            sample_type,
            view_dimension: dim,
            multisampled: false,
        },
        count: None,
    }
}

impl GatherPass {
    pub(crate) fn new(device: &wgpu::Device, shared_layout: &wgpu::BindGroupLayout) -> Self {
        let mut scene_entries: Vec<_> = (0..LUT_BINDINGS as u32)
            .map(|binding| wgpu::BindGroupLayoutEntry {
                binding,
                visibility: wgpu::ShaderStages::COMPUTE,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Storage { read_only: true },
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            })
            .collect();
        scene_entries.push(texture_entry(
            LUT_BINDINGS as u32,
            wgpu::TextureSampleType::Uint,
            wgpu::TextureViewDimension::D3,
        ));
        scene_entries.push(texture_entry(
            LUT_BINDINGS as u32 + 1,
            wgpu::TextureSampleType::Float { filterable: false },
            wgpu::TextureViewDimension::D2,
        ));
        let scene_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("vnm gather scene"),
            entries: &scene_entries,
        });
        let float = wgpu::TextureSampleType::Float { filterable: false };
        let uint = wgpu::TextureSampleType::Uint;
        let d2 = wgpu::TextureViewDimension::D2;
        let mut target_entries: Vec<_> = [float, float, uint, float, uint, float]
            .iter()
            .enumerate()
            .map(|(i, t)| texture_entry(i as u32, *t, d2))
            .collect();
        for (i, (_, format)) in OUTPUTS.iter().enumerate() {
            target_entries.push(wgpu::BindGroupLayoutEntry {
                binding: (INPUTS.len() + i) as u32,
                visibility: wgpu::ShaderStages::COMPUTE,
                ty: wgpu::BindingType::StorageTexture {
                    access: wgpu::StorageTextureAccess::WriteOnly,
                    format: *format,
                    view_dimension: d2,
                },
                count: None,
            });
        }
        let targets_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("vnm gather targets"),
            entries: &target_entries,
        });
        Self {
            shared_layout: shared_layout.clone(),
            scene_layout,
            targets_layout,
        }
    }
}

impl Pass for GatherPass {
    fn name(&self) -> &'static str {
        "gather"
    }

    fn reads(&self) -> &'static [Slot] {
        &INPUTS
    }

    fn writes(&self, size: FrameSize) -> Vec<(Slot, TargetDesc)> {
        let storage = |format| TargetDesc {
            width: size.width,
            height: size.height,
            format,
            usage: wgpu::TextureUsages::STORAGE_BINDING
                | wgpu::TextureUsages::TEXTURE_BINDING
                | wgpu::TextureUsages::COPY_SRC,
        };
        OUTPUTS
            .iter()
            .map(|(slot, format)| (*slot, storage(*format)))
            .collect()
    }

    fn pipeline_key(&self) -> PipelineKey {
        PipelineKey {
            shader: "gather.wgsl",
            entries: &["cs_gather"],
            color_formats: vec![RADIANCE_FORMAT],
            depth_format: None,
        }
    }

    fn create_pipeline(&self, device: &wgpu::Device, key: &PipelineKey) -> Result<Pipeline> {
        let source = crate::shaders::resolve(key.shader)?;
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(key.shader),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("gather"),
            bind_group_layouts: &[
                Some(&self.shared_layout),
                Some(&self.scene_layout),
                Some(&self.targets_layout),
            ],
            immediate_size: 0,
        });
        Ok(Pipeline::Compute(device.create_compute_pipeline(
            &wgpu::ComputePipelineDescriptor {
                label: Some("gather"),
                layout: Some(&layout),
                module: &module,
                entry_point: Some(key.entries[0]),
                compilation_options: Default::default(),
                cache: None,
            },
        )))
    }

    fn record(
        &self,
        ctx: &PassContext<'_>,
        pipeline: &Pipeline,
        encoder: &mut wgpu::CommandEncoder,
    ) -> Result<()> {
        let Pipeline::Compute(pipeline) = pipeline else {
            return Err(RenderError::Gpu("gather: not a compute pipeline".into()));
        };
        let mut scene_entries: Vec<_> = ctx
            .scene
            .lut_chunks
            .iter()
            .enumerate()
            .map(|(i, b)| wgpu::BindGroupEntry {
                binding: i as u32,
                resource: b.as_entire_binding(),
            })
            .collect();
        scene_entries.push(wgpu::BindGroupEntry {
            binding: LUT_BINDINGS as u32,
            resource: wgpu::BindingResource::TextureView(&ctx.scene.labels),
        });
        scene_entries.push(wgpu::BindGroupEntry {
            binding: LUT_BINDINGS as u32 + 1,
            resource: wgpu::BindingResource::TextureView(&ctx.scene.surface_point_texture),
        });
        let scene_group = ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("gather scene"),
            layout: &self.scene_layout,
            entries: &scene_entries,
        });
        let mut views = Vec::with_capacity(INPUTS.len() + OUTPUTS.len());
        for slot in INPUTS.iter().chain(OUTPUTS.iter().map(|(slot, _)| slot)) {
            views.push(&ctx.targets.get(*slot)?.view);
        }
        let target_entries: Vec<_> = views
            .iter()
            .enumerate()
            .map(|(i, v)| wgpu::BindGroupEntry {
                binding: i as u32,
                resource: wgpu::BindingResource::TextureView(v),
            })
            .collect();
        let target_group = ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("gather targets"),
            layout: &self.targets_layout,
            entries: &target_entries,
        });
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("gather"),
            timestamp_writes: ctx.compute_timestamps(),
        });
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, ctx.shared, &[]);
        pass.set_bind_group(1, &scene_group, &[]);
        pass.set_bind_group(2, &target_group, &[]);
        pass.dispatch_workgroups(ctx.size.width.div_ceil(8), ctx.size.height.div_ceil(8), 1);
        Ok(())
    }
}
