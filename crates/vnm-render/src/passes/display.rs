//! The display pass: the latest frame of a [`Renderer`] (linear HDR radiance) or one of its debug
//! views, tone-mapped into an Rgba8UnormSrgb texture that a UI shows (shaders/display.wgsl).
//!
//! Radiance is reflection + transmission ([`crate::model::frame_data::FrameData::shaded`]) through
//! [`crate::model::tonemap::tone_map`] (exposure, then the chosen curve, Khronos PBR Neutral by default)
//! over [`crate::model::tonemap::BACKGROUND`], exactly as [`crate::model::tonemap::to_srgb8`] writes PNGs. The
//! difference view compares the transmission term alone (what the comparison images hold). The
//! debug views are the irradiance map, the Voxel Number Map and the camera's surface ids in false
//! colour, a heat map of the kernel's mean tau and a signed difference against a comparison
//! image ([`CompareImage`]).
//!
//! The colour maps used on the GPU have CPU twins here ([`heat_colour`], [`diverging_colour`])
//! so that a legend drawn by the UI matches the image.

use crate::error::{RenderError, Result};
use crate::graph::{Pass, PassContext};
use crate::model::display::{DisplayMode, DisplaySettings};
use crate::model::gpu_data::DisplayUniforms;
use crate::program::bindings::{BindGroupDecl, BindingKind};
use crate::program::pipelines::{Pipeline, PipelineKey};
use crate::program::slots::TargetDesc;
use crate::program::slots::{FrameSize, Slot};
use crate::scene_gpu::SceneGpu;

/// Format of the display output.
pub const DISPLAY_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// A linear radiance image (Rgba32Float, alpha = coverage) to compare the frame against.
pub struct CompareImage {
    pub(crate) texture: wgpu::Texture,
    view: wgpu::TextureView,
}

impl CompareImage {
    pub(crate) fn create(device: &wgpu::Device, width: u32, height: u32) -> wgpu::Texture {
        device.create_texture(&crate::gpu::util::texture_2d(
            "vnm compare",
            (width.max(1), height.max(1)),
            wgpu::TextureFormat::Rgba32Float,
            wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            &[],
        ))
    }

    pub(crate) fn from_texture(texture: wgpu::Texture) -> Self {
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        Self { texture, view }
    }

    /// Uploads `pixels` (`width * height`, top row first), e.g. the CPU reference.
    pub fn upload(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        width: u32,
        height: u32,
        pixels: &[[f32; 4]],
    ) -> Result<Self> {
        if width == 0 || height == 0 || pixels.len() != width as usize * height as usize {
            return Err(RenderError::InvalidSettings(format!(
                "comparison image of {} pixels is not {width}x{height}",
                pixels.len()
            )));
        }
        let texture = Self::create(device, width, height);
        queue.write_texture(
            texture.as_image_copy(),
            bytemuck::cast_slice(pixels),
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(width * 16),
                rows_per_image: Some(height),
            },
            texture.size(),
        );
        Ok(Self::from_texture(texture))
    }

    /// Width and height.
    pub fn size(&self) -> (u32, u32) {
        (self.texture.width(), self.texture.height())
    }
}

/// The display pass of the graph: reads the latest frame's radiance, tau, surface ids and light
/// maps (kept in the renderer's target pool) and draws into a view outside the graph. Run by
/// [`Renderer::display`].
pub(crate) struct DisplayPass {
    bindings: BindGroupDecl,
    layout: wgpu::BindGroupLayout,
    reads: Vec<Slot>,
    uniforms: wgpu::Buffer,
    placeholder: CompareImage,
    /// The comparison image of the next run (the placeholder when `None`).
    compare: Option<wgpu::TextureView>,
    /// The terms of the next run's frame.
    terms: FrameTerms,
    /// The next run draws a layer of a scene of several objects into this depth target.
    layer: Option<DisplayLayer>,
}

/// A frame drawn as one layer of a scene of several objects ([`crate::ObjectsRenderer::display`]):
/// into its window of the scene's target, under one depth target that keeps each pixel's
/// nearest surface (depth `0.5 * distance * depth_scale`, clamped; the background `0.75`, the
/// cleared depth 1), as the CPU composition picks it.
#[derive(Clone, Debug)]
pub(crate) struct DisplayLayer {
    /// The base layer (the first object's frame: every pixel, cleared first) or another
    /// object's (its own pixels only).
    pub(crate) base: bool,
    /// Where the frame's window starts in the target, pixels.
    pub(crate) origin: (u32, u32),
    /// Depth per unit of distance from the camera: the same for every layer of a scene.
    pub(crate) depth_scale: f32,
    /// The depth target (Depth32Float, the target's size).
    pub(crate) depth: wgpu::TextureView,
}

/// Format of a layer's depth target.
pub(crate) const LAYER_DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// The latest frame's terms besides the transmission, each `None` for a frame without (the
/// black placeholder is bound instead).
#[derive(Clone, Default)]
pub(crate) struct FrameTerms {
    /// The reflect target.
    pub(crate) reflection: Option<wgpu::TextureView>,
    /// The environment term.
    pub(crate) environment: Option<wgpu::TextureView>,
    /// The ground (the plane and the opaque surfaces).
    pub(crate) ground: Option<wgpu::TextureView>,
    /// The see-through term and its weight.
    pub(crate) see_through: Option<wgpu::TextureView>,
}

impl DisplayPass {
    pub(crate) fn new(device: &wgpu::Device, queue: &wgpu::Queue) -> Result<Self> {
        let bindings = crate::program::bindings::display_group();
        let reads = bindings.read_slots();
        let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("vnm display"),
            size: std::mem::size_of::<DisplayUniforms>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Ok(Self {
            layout: bindings.create_layout(device),
            bindings,
            reads,
            uniforms,
            placeholder: CompareImage::upload(device, queue, 1, 1, &[[0.0; 4]])?,
            compare: None,
            terms: FrameTerms::default(),
            layer: None,
        })
    }

    /// Sets what the next run shows; `frame` is the latest frame's settings (`params` its
    /// parameters), `terms` the targets it had and `layer` where it goes in a scene of several
    /// objects (the light maps' views and the difference show the radiance there).
    pub(crate) fn prepare(
        &mut self,
        queue: &wgpu::Queue,
        (frame, params): (
            &crate::model::params::RenderSettings,
            &crate::model::params::FrameParams,
        ),
        settings: &DisplaySettings,
        compare: Option<&CompareImage>,
        terms: FrameTerms,
        layer: Option<DisplayLayer>,
    ) {
        let mut mode = settings.mode;
        let per_scene = matches!(
            mode,
            DisplayMode::IrradianceMap | DisplayMode::Vnm | DisplayMode::Difference
        );
        if (mode == DisplayMode::Difference && compare.is_none()) || (layer.is_some() && per_scene)
        {
            mode = DisplayMode::Radiance;
        }
        use crate::model::gpu_data::{LAYER_BASE, LAYER_NONE, LAYER_OBJECT};
        let (cw, ch) = compare.unwrap_or(&self.placeholder).size();
        let bg = crate::model::tonemap::BACKGROUND.map(|c| srgb_decode(c as f32 / 255.0));
        let uniforms = DisplayUniforms {
            mode: mode.index(),
            light_map_size: frame.light_map,
            view_size: glam::UVec2::new(frame.width, frame.height),
            compare_size: glam::UVec2::new(cw, ch),
            exposure: settings.exposure,
            difference_scale: settings.difference_scale,
            background: glam::Vec3::from(bg),
            tau_max: settings.tau_max,
            tone_map: settings.tone_map.index(),
            env_background: u32::from(frame.background && terms.environment.is_some()),
            origin: layer
                .as_ref()
                .map_or(glam::UVec2::ZERO, |l| glam::UVec2::from(l.origin)),
            camera_position: params.frame.camera_position,
            layer: match &layer {
                None => LAYER_NONE,
                Some(l) if l.base => LAYER_BASE,
                Some(_) => LAYER_OBJECT,
            },
            depth_scale: layer.as_ref().map_or(0.0, |l| l.depth_scale),
            _pad1: 0,
            _pad2: 0,
            _pad3: 0,
        };
        queue.write_buffer(&self.uniforms, 0, bytemuck::bytes_of(&uniforms));
        self.compare = compare.map(|c| c.view.clone());
        self.terms = terms;
        self.layer = layer;
    }
}

impl Pass<SceneGpu> for DisplayPass {
    fn name(&self) -> &'static str {
        "display"
    }

    fn reads(&self) -> &[Slot] {
        &self.reads
    }

    fn writes(&self, _size: FrameSize) -> Vec<(Slot, TargetDesc)> {
        // Draws into the caller's view (`PassContext::external`), not a graph target.
        Vec::new()
    }

    fn pipeline_key(&self) -> PipelineKey {
        match self.layer {
            None => PipelineKey {
                shader: "display.wgsl",
                entries: &["vs_display", "fs_display"],
                color_formats: vec![DISPLAY_FORMAT],
                depth_format: None,
            },
            Some(_) => PipelineKey {
                shader: "display.wgsl",
                entries: &["vs_display", "fs_display_layer"],
                color_formats: vec![DISPLAY_FORMAT],
                depth_format: Some(LAYER_DEPTH_FORMAT),
            },
        }
    }

    fn create_pipeline(&self, device: &wgpu::Device, key: &PipelineKey) -> Result<Pipeline> {
        crate::program::pipelines::render_pipeline(device, key, &[&self.layout], &[])
    }

    fn record(
        &self,
        ctx: &PassContext<'_, SceneGpu>,
        pipeline: &Pipeline,
        encoder: &mut wgpu::CommandEncoder,
    ) -> Result<()> {
        let pipeline = pipeline.render("display")?;
        let Some(target) = ctx.external else {
            return Err(RenderError::Gpu("display: no view to draw into".into()));
        };
        let compare = self.compare.as_ref().unwrap_or(&self.placeholder.view);
        fn or_placeholder<'a>(
            t: &'a Option<wgpu::TextureView>,
            placeholder: &'a wgpu::TextureView,
        ) -> wgpu::BindingResource<'a> {
            wgpu::BindingResource::TextureView(t.as_ref().unwrap_or(placeholder))
        }
        let term = |t| or_placeholder(t, &self.placeholder.view);
        let resources = ctx.resources(&self.bindings, |b| match (b.kind, b.name) {
            (BindingKind::Uniform(_), _) => Some(self.uniforms.as_entire_binding()),
            (BindingKind::FloatTexture, "compare") => {
                Some(wgpu::BindingResource::TextureView(compare))
            }
            (BindingKind::FloatTexture, "reflection") => Some(term(&self.terms.reflection)),
            (BindingKind::FloatTexture, "environment") => Some(term(&self.terms.environment)),
            (BindingKind::FloatTexture, "ground") => Some(term(&self.terms.ground)),
            (BindingKind::FloatTexture, "see_through") => Some(term(&self.terms.see_through)),
            _ => None,
        })?;
        let group = self
            .bindings
            .create_group(ctx.device, &self.layout, resources);
        // A layer over the base keeps what is there; the base (or a frame alone) clears.
        let over = self.layer.as_ref().is_some_and(|l| !l.base);
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("vnm display"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: target,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: match over {
                        true => wgpu::LoadOp::Load,
                        false => wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    },
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: self.layer.as_ref().map(|l| {
                wgpu::RenderPassDepthStencilAttachment {
                    view: &l.depth,
                    depth_ops: Some(wgpu::Operations {
                        load: match over {
                            true => wgpu::LoadOp::Load,
                            false => wgpu::LoadOp::Clear(1.0),
                        },
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: None,
                }
            }),
            timestamp_writes: ctx.render_timestamps(),
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &group, &[]);
        if let (Some(layer), true) = (&self.layer, over) {
            // The window's own rectangle of the target.
            let (w, h) = (ctx.size.width as f32, ctx.size.height as f32);
            pass.set_viewport(layer.origin.0 as f32, layer.origin.1 as f32, w, h, 0.0, 1.0);
        }
        pass.draw(0..3, 0..1);
        Ok(())
    }
}

/// The inverse of [`crate::model::tonemap::srgb_encode`] for a value in [0, 1].
fn srgb_decode(c: f32) -> f32 {
    if c <= 0.040_45 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}
