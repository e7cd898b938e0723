//! The 3D view: the renderer's frame, tone-mapped by the display pass into an app-owned
//! Rgba8UnormSrgb texture that [`view_blit`] draws into the window, re-rendered only when its
//! settings or size change (or every frame when asked to).

use std::time::{Duration, Instant};

use vnm_render::{
    CompareImage, DisplaySettings, FrameTimings, Method, RenderSettings, Renderer, DISPLAY_FORMAT,
};

use super::controls::Compare;
use super::view_blit::{self, BlitSource};

/// The texture the window shows.
struct ViewTexture {
    /// The display pass's target (encodes sRGB on write).
    view: wgpu::TextureView,
    /// The same texture bound for the blit, in the window's encoding.
    blit: BlitSource,
    size: (u32, u32),
}

/// What the latest frame was made from.
#[derive(Clone, PartialEq)]
struct Drawn {
    settings: RenderSettings,
    display: DisplaySettings,
    compare: Compare,
    reference_version: u64,
    /// The other objects' settings of a scene of several (empty for one).
    others: Vec<RenderSettings>,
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

    /// The paint callback that draws the latest frame over `rect`, once something was drawn.
    pub(crate) fn paint_callback(&self, rect: egui::Rect) -> Option<egui::PaintCallback> {
        let texture = self.drawn.as_ref().and(self.texture.as_ref())?;
        Some(texture.blit.paint_callback(rect))
    }

    fn ensure_texture(
        &mut self,
        rs: &egui_wgpu::RenderState,
        width: u32,
        height: u32,
    ) -> anyhow::Result<()> {
        if self
            .texture
            .as_ref()
            .is_some_and(|t| t.size == (width, height))
        {
            return Ok(());
        }
        let read_format = view_blit::read_format(rs);
        let texture = rs.device.create_texture(&vnm_render::texture_2d(
            "vnm view",
            (width, height),
            DISPLAY_FORMAT,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            &[read_format],
        ));
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        let read_view = texture.create_view(&wgpu::TextureViewDescriptor {
            format: Some(read_format),
            ..Default::default()
        });
        let blit = BlitSource::new(rs, &read_view)
            .ok_or_else(|| anyhow::anyhow!("the view's blit pipeline was not installed"))?;
        self.texture = Some(ViewTexture {
            view,
            blit,
            size: (width, height),
        });
        self.drawn = None;
        Ok(())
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
        self.ensure_texture(rs, settings.width, settings.height)?;
        let next = Drawn {
            settings: settings.clone(),
            display: *display,
            compare,
            reference_version: reference.map_or(0, |r| r.1),
            others: Vec::new(),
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

    /// [`Self::update`] of a scene of several translucent objects (`settings[k]` object `k`'s),
    /// or of opaque surfaces only: rendered when the settings changed, and composed by the
    /// display pass on the GPU ([`vnm_render::ObjectsRenderer::display`]: each frame a layer
    /// under one depth target). The light maps' views and the comparisons show the radiance.
    pub(crate) fn update_objects(
        &mut self,
        rs: &egui_wgpu::RenderState,
        objects: &mut vnm_render::ObjectsRenderer,
        settings: &[RenderSettings],
        display: &DisplaySettings,
        force: bool,
    ) -> anyhow::Result<Option<FrameReport>> {
        let clock = Instant::now();
        let Some((first, others)) = settings.split_first() else {
            return Ok(None);
        };
        self.ensure_texture(rs, first.width, first.height)?;
        let next = Drawn {
            settings: first.clone(),
            display: *display,
            compare: Compare::Off,
            reference_version: 0,
            others: others.to_vec(),
        };
        let render = force
            || self
                .drawn
                .as_ref()
                .is_none_or(|d| d.settings != next.settings || d.others != next.others);
        if !render && self.drawn.as_ref() == Some(&next) {
            return Ok(None);
        }
        self.drawn = Some(next);
        let timings = match render {
            true => objects.render(settings)?,
            false => FrameTimings::default(),
        };
        let Some(target) = &self.texture else {
            anyhow::bail!("the view texture was not created");
        };
        objects.display(display, &target.view, (first.width, first.height))?;
        // The frame's time is the GPU's too: the preview's size adapts to it, and the display
        // pass returns before the GPU has drawn (one object's frame waits in its timed passes).
        rs.device.poll(wgpu::PollType::wait_indefinitely())?;
        Ok(Some(FrameReport {
            timings,
            elapsed: clock.elapsed(),
            rendered: render,
        }))
    }
}
