//! Draws the 3D view into the window with a pipeline of its own (an egui paint callback): one
//! triangle over the view's rectangle, each pixel one bilinear sample of the frame, no blending.
//! egui's image pipeline samples, tints and blends every pixel; on a software adapter that was
//! about 65 ms of every 1280×800 frame (llvmpipe, two cores), more than the preview itself.

use std::sync::Arc;

/// WGSL of the blit: a triangle covering the viewport egui sets to the callback's rectangle,
/// the frame sampled bilinearly (a frame of the view's size reads its texels exactly; a preview
/// or a lower render scale is magnified smoothly).
const BLIT_WGSL: &str = r#"
@group(0) @binding(0) var frame_texture: texture_2d<f32>;
@group(0) @binding(1) var frame_sampler: sampler;

struct VertexOut {
    @builtin(position) position: vec4<f32>,
    @location(0) uv: vec2<f32>,
}

@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> VertexOut {
    let uv = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    var out: VertexOut;
    out.position = vec4<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, 0.0, 1.0);
    out.uv = uv;
    return out;
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    return vec4<f32>(textureSample(frame_texture, frame_sampler, in.uv).rgb, 1.0);
}
"#;

/// The blit's pipeline, kept in egui-wgpu's callback resources.
struct BlitPipeline {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
}

/// Creates the pipeline for the window's format (once per app).
pub(crate) fn install(rs: &egui_wgpu::RenderState) {
    let device = &rs.device;
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("vnm view blit"),
        source: wgpu::ShaderSource::Wgsl(BLIT_WGSL.into()),
    });
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("vnm view blit"),
        entries: &[
            wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Float { filterable: true },
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled: false,
                },
                count: None,
            },
            wgpu::BindGroupLayoutEntry {
                binding: 1,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                count: None,
            },
        ],
    });
    let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("vnm view blit"),
        mag_filter: wgpu::FilterMode::Linear,
        min_filter: wgpu::FilterMode::Linear,
        ..Default::default()
    });
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("vnm view blit"),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("vnm view blit"),
        layout: Some(&pipeline_layout),
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("vs_main"),
            compilation_options: Default::default(),
            buffers: &[],
        },
        fragment: Some(wgpu::FragmentState {
            module: &module,
            entry_point: Some("fs_main"),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format: rs.target_format,
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: None,
        multisample: wgpu::MultisampleState::default(),
        multiview_mask: None,
        cache: None,
    });
    rs.renderer.write().callback_resources.insert(BlitPipeline {
        pipeline,
        layout,
        sampler,
    });
}

/// The format the blit must read the frame as: the window's own encoding, so that the bytes
/// (already sRGB-encoded by the display pass) reach the window unchanged.
pub(crate) fn read_format(rs: &egui_wgpu::RenderState) -> wgpu::TextureFormat {
    if rs.target_format.is_srgb() {
        wgpu::TextureFormat::Rgba8UnormSrgb
    } else {
        wgpu::TextureFormat::Rgba8Unorm
    }
}

/// A frame texture bound for the blit.
#[derive(Clone)]
pub(crate) struct BlitSource {
    bind_group: Arc<wgpu::BindGroup>,
}

impl BlitSource {
    /// Binds `view` (of [`read_format`]); `None` before [`install`].
    pub(crate) fn new(rs: &egui_wgpu::RenderState, view: &wgpu::TextureView) -> Option<Self> {
        let renderer = rs.renderer.read();
        let blit: &BlitPipeline = renderer.callback_resources.get()?;
        let bind_group = rs.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("vnm view blit"),
            layout: &blit.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(view),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::Sampler(&blit.sampler),
                },
            ],
        });
        Some(Self {
            bind_group: Arc::new(bind_group),
        })
    }

    /// The paint callback that draws the frame over `rect`.
    pub(crate) fn paint_callback(&self, rect: egui::Rect) -> egui::PaintCallback {
        egui_wgpu::Callback::new_paint_callback(rect, self.clone())
    }
}

impl egui_wgpu::CallbackTrait for BlitSource {
    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        render_pass: &mut wgpu::RenderPass<'static>,
        resources: &egui_wgpu::CallbackResources,
    ) {
        let Some(blit) = resources.get::<BlitPipeline>() else {
            return;
        };
        render_pass.set_pipeline(&blit.pipeline);
        render_pass.set_bind_group(0, Some(self.bind_group.as_ref()), &[]);
        render_pass.draw(0..3, 0..1);
    }
}
