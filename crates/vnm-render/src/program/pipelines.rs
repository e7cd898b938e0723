//! Pipelines: what identifies one ([`PipelineKey`]) and how it is built from its shader.

use crate::error::{RenderError, Result};

/// What identifies a pipeline: its shader, entry points and target formats.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub(crate) struct PipelineKey {
    pub(crate) shader: &'static str,
    pub(crate) entries: &'static [&'static str],
    pub(crate) color_formats: Vec<wgpu::TextureFormat>,
    pub(crate) depth_format: Option<wgpu::TextureFormat>,
}

impl PipelineKey {
    /// The key of a compute pipeline: its shader and entry point, no attachments.
    pub(crate) fn compute(shader: &'static str, entries: &'static [&'static str]) -> Self {
        Self {
            shader,
            entries,
            color_formats: Vec::new(),
            depth_format: None,
        }
    }
}

/// A render or compute pipeline.
pub(crate) enum Pipeline {
    Render(wgpu::RenderPipeline),
    Compute(wgpu::ComputePipeline),
}

impl Pipeline {
    /// The render pipeline, or an error naming `pass`.
    pub(crate) fn render(&self, pass: &str) -> Result<&wgpu::RenderPipeline> {
        match self {
            Pipeline::Render(p) => Ok(p),
            Pipeline::Compute(_) => Err(RenderError::Gpu(format!("{pass}: not a render pipeline"))),
        }
    }

    /// The compute pipeline, or an error naming `pass`.
    pub(crate) fn compute(&self, pass: &str) -> Result<&wgpu::ComputePipeline> {
        match self {
            Pipeline::Compute(p) => Ok(p),
            Pipeline::Render(_) => Err(RenderError::Gpu(format!("{pass}: not a compute pipeline"))),
        }
    }
}

/// A render pipeline for `key` (vertex entry `entries[0]`, fragment entry `entries[1]`, one
/// opaque colour target per `key.color_formats`, a `Less` depth test when `key.depth_format`).
pub(crate) fn render_pipeline(
    device: &wgpu::Device,
    key: &PipelineKey,
    layouts: &[&wgpu::BindGroupLayout],
    vertex_buffers: &[Option<wgpu::VertexBufferLayout<'_>>],
) -> Result<Pipeline> {
    let [vertex_entry, fragment_entry] = key.entries else {
        return Err(RenderError::Gpu(format!(
            "{}: a render pipeline needs a vertex and a fragment entry point",
            key.shader
        )));
    };
    let module = crate::program::shaders::create_module(device, key.shader)?;
    let layout = pipeline_layout(device, key, layouts);
    let targets: Vec<_> = key
        .color_formats
        .iter()
        .map(|f| Some(wgpu::ColorTargetState::from(*f)))
        .collect();
    let depth_stencil = key.depth_format.map(|format| wgpu::DepthStencilState {
        format,
        depth_write_enabled: Some(true),
        depth_compare: Some(wgpu::CompareFunction::Less),
        stencil: Default::default(),
        bias: Default::default(),
    });
    Ok(Pipeline::Render(device.create_render_pipeline(
        &wgpu::RenderPipelineDescriptor {
            label: Some(key.shader),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some(vertex_entry),
                compilation_options: Default::default(),
                buffers: vertex_buffers,
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil,
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some(fragment_entry),
                compilation_options: Default::default(),
                targets: &targets,
            }),
            multiview_mask: None,
            cache: None,
        },
    )))
}

/// A compute pipeline for `key` (entry `entries[0]`).
pub(crate) fn compute_pipeline(
    device: &wgpu::Device,
    key: &PipelineKey,
    layouts: &[&wgpu::BindGroupLayout],
) -> Result<Pipeline> {
    let [entry] = key.entries else {
        return Err(RenderError::Gpu(format!(
            "{}: a compute pipeline needs one entry point",
            key.shader
        )));
    };
    let module = crate::program::shaders::create_module(device, key.shader)?;
    let layout = pipeline_layout(device, key, layouts);
    Ok(Pipeline::Compute(device.create_compute_pipeline(
        &wgpu::ComputePipelineDescriptor {
            label: Some(key.shader),
            layout: Some(&layout),
            module: &module,
            entry_point: Some(entry),
            compilation_options: Default::default(),
            cache: None,
        },
    )))
}

fn pipeline_layout(
    device: &wgpu::Device,
    key: &PipelineKey,
    layouts: &[&wgpu::BindGroupLayout],
) -> wgpu::PipelineLayout {
    let layouts: Vec<_> = layouts.iter().map(|l| Some(*l)).collect();
    device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(key.shader),
        bind_group_layouts: &layouts,
        immediate_size: 0,
    })
}
