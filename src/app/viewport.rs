//! The 3D view: the renderer's frame, tone-mapped by the display pass into an app-owned
//! Rgba8UnormSrgb texture registered with egui-wgpu, re-rendered only when its settings or size
//! change (or every frame when asked to).

use std::time::{Duration, Instant};

use vnm_render::{
    CompareImage, DisplaySettings, FrameTimings, Method, RenderSettings, Renderer, DISPLAY_FORMAT,
};

use super::controls::Compare;

/// egui samples its textures as sRGB-encoded values, so it gets a non-sRGB view of the display
/// pass's Rgba8UnormSrgb output (same bytes, no decode).
const EGUI_VIEW_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// The texture egui shows.
struct ViewTexture {
    /// The display pass's target (encodes sRGB on write).
    view: wgpu::TextureView,
    /// What egui samples (keeps the view texture alive for egui's bind group).
    _egui_view: wgpu::TextureView,
    id: egui::TextureId,
    size: (u32, u32),
}

/// What the latest frame was made from.
#[derive(Clone, PartialEq)]
struct Drawn {
    settings: RenderSettings,
    display: DisplaySettings,
    compare: Compare,
    reference_version: u64,
}

/// A rendered frame.
pub(crate) struct FrameReport {
    /// Pass timings of the renderer (empty when only the display pass ran).
    pub(crate) timings: FrameTimings,
    /// CPU-side time of the whole update.
    pub(crate) elapsed: Duration,
    /// Whether the renderer ran (not only the display pass).
    pub(crate) rendered: bool,
}

/// The view's GPU state.
pub(crate) struct Viewport {
    texture: Option<ViewTexture>,
    raymarch: Option<CompareImage>,
    drawn: Option<Drawn>,
}

impl Viewport {
    /// An empty view (the display pass itself belongs to the renderer).
    pub(crate) fn new() -> Self {
        Self {
            texture: None,
            raymarch: None,
            drawn: None,
        }
    }

    /// Forgets the latest frame (a new scene was loaded).
    pub(crate) fn reset(&mut self) {
        self.drawn = None;
        self.raymarch = None;
    }

    /// The egui texture of the view, once something was drawn.
    pub(crate) fn texture_id(&self) -> Option<egui::TextureId> {
        self.drawn.as_ref().and(self.texture.as_ref().map(|t| t.id))
    }

    fn ensure_texture(&mut self, rs: &egui_wgpu::RenderState, width: u32, height: u32) {
        if self
            .texture
            .as_ref()
            .is_some_and(|t| t.size == (width, height))
        {
            return;
        }
        let texture = rs.device.create_texture(&vnm_render::texture_2d(
            "vnm view",
            (width, height),
            DISPLAY_FORMAT,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            &[EGUI_VIEW_FORMAT],
        ));
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        let egui_view = texture.create_view(&wgpu::TextureViewDescriptor {
            format: Some(EGUI_VIEW_FORMAT),
            ..Default::default()
        });
        let mut egui_renderer = rs.renderer.write();
        let id = match &self.texture {
            Some(old) => {
                egui_renderer.update_egui_texture_from_wgpu_texture(
                    &rs.device,
                    &egui_view,
                    wgpu::FilterMode::Linear,
                    old.id,
                );
                old.id
            }
            None => egui_renderer.register_native_texture(
                &rs.device,
                &egui_view,
                wgpu::FilterMode::Linear,
            ),
        };
        self.texture = Some(ViewTexture {
            view,
            _egui_view: egui_view,
            id,
            size: (width, height),
        });
        self.drawn = None;
    }

    /// Draws `settings` (its width and height are the texture's) if anything changed since the
    /// latest frame, or always with `force`. `reference` is the CPU reference image with a
    /// version that changes whenever a new one arrives.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn update(
        &mut self,
        rs: &egui_wgpu::RenderState,
        renderer: &mut Renderer,
        settings: &RenderSettings,
        display: &DisplaySettings,
        compare: Compare,
        reference: Option<(&CompareImage, u64)>,
        force: bool,
    ) -> anyhow::Result<Option<FrameReport>> {
        let clock = Instant::now();
        self.ensure_texture(rs, settings.width, settings.height);
        let next = Drawn {
            settings: settings.clone(),
            display: *display,
            compare,
            reference_version: reference.map_or(0, |r| r.1),
        };
        let render = force
            || self.drawn.as_ref().is_none_or(|d| {
                d.settings != next.settings
                    || d.compare != next.compare
                    || d.reference_version != next.reference_version
            });
        if !render && self.drawn.as_ref() == Some(&next) {
            return Ok(None);
        }
        // Mark it drawn first: a failing frame is reported once, not every frame.
        self.drawn = Some(next);
        let mut timings = FrameTimings::default();
        if render {
            if compare == Compare::Raymarch {
                let mut raymarch = settings.clone();
                raymarch.method = Method::Raymarch;
                raymarch.timed = false;
                renderer.render(&raymarch)?;
                self.raymarch = Some(CompareImage::copy_radiance(renderer, self.raymarch.take())?);
            }
            timings = renderer.render(settings)?;
        }
        let compare_image = match compare {
            Compare::Off => None,
            Compare::Raymarch => self.raymarch.as_ref(),
            Compare::Reference => reference.map(|r| r.0),
        };
        let Some(target) = &self.texture else {
            anyhow::bail!("the view texture was not created");
        };
        renderer.display(display, compare_image, &target.view)?;
        Ok(Some(FrameReport {
            timings,
            elapsed: clock.elapsed(),
            rendered: render,
        }))
    }
}
