//! What a frame gives: the display pass into a view, the targets as textures, the read-back.

use super::*;

impl Renderer {
    /// Draws the latest frame, or one of its debug views, into `target` (a [`crate::passes::display::DISPLAY_FORMAT`]
    /// view of the frame's output size) through the graph's display pass. `compare` is used by
    /// [`crate::model::display::DisplayMode::Difference`]; without it that view shows plain radiance.
    pub fn display(
        &mut self,
        settings: &DisplaySettings,
        compare: Option<&CompareImage>,
        target: &wgpu::TextureView,
    ) -> Result<()> {
        self.display_into(settings, compare, target, None)
    }

    /// [`Self::display`] of the latest frame as a layer of a scene of several objects
    /// ([`crate::ObjectsRenderer::display`], `crate::passes::display::DisplayLayer`): the base
    /// layer or another object's, into its window at `origin` of `target`, under `depth` (a
    /// [`Self::layer_depth_target`]) at `depth_scale` per unit of distance.
    pub(crate) fn display_layer(
        &mut self,
        settings: &DisplaySettings,
        target: &wgpu::TextureView,
        (base, origin): (bool, (u32, u32)),
        depth_scale: f32,
        depth: &wgpu::TextureView,
    ) -> Result<()> {
        let layer = crate::passes::display::DisplayLayer {
            base,
            origin,
            depth_scale,
            depth: depth.clone(),
        };
        self.display_into(settings, None, target, Some(layer))
    }

    /// A depth target of `size` for [`Self::display_layer`].
    pub(crate) fn layer_depth_target(device: &wgpu::Device, size: (u32, u32)) -> wgpu::TextureView {
        device
            .create_texture(&crate::gpu::util::texture_2d(
                "vnm layer depth",
                (size.0.max(1), size.1.max(1)),
                crate::passes::display::LAYER_DEPTH_FORMAT,
                wgpu::TextureUsages::RENDER_ATTACHMENT,
                &[],
            ))
            .create_view(&wgpu::TextureViewDescriptor::default())
    }

    fn display_into(
        &mut self,
        settings: &DisplaySettings,
        compare: Option<&CompareImage>,
        target: &wgpu::TextureView,
        layer: Option<crate::passes::display::DisplayLayer>,
    ) -> Result<()> {
        let Some((frame, params)) = &self.last else {
            return Err(RenderError::Gpu("nothing has been rendered yet".into()));
        };
        let size = self.frame_size(frame, params);
        let view = |on: bool, slot: Slot| -> Result<Option<wgpu::TextureView>> {
            Ok(if on {
                Some(self.targets.get(slot)?.view.clone())
            } else {
                None
            })
        };
        let terms = crate::passes::display::FrameTerms {
            reflection: view(frame.reflect, Slot::Reflect)?,
            environment: view(frame.environment || frame.background, Slot::Environment)?,
            // The ground pass's output: the plane and the opaque surfaces.
            ground: view(frame.ground || !self.opaque.is_empty(), Slot::Ground)?,
            see_through: view(frame.sees_through(), Slot::SeeThrough)?,
        };
        self.display.prepare(
            &self.queue,
            (frame, params),
            settings,
            compare,
            terms,
            layer,
        );
        self.run_graph(&[FramePass::Display], size, Timing::Off, Some(target))?;
        Ok(())
    }

    /// The linear HDR radiance of the latest frame's transmission term, the gather's output
    /// (Rgba32Float; alpha = coverage); the reflection is kept apart.
    pub fn radiance_texture(&self) -> Result<&wgpu::Texture> {
        Ok(&self.targets.get(Slot::Radiance)?.texture)
    }

    /// The VNM light map of the latest frame (R32Uint: the surface id seen by each light-map
    /// texel, [`crate::model::limits::SENTINEL`] where none).
    pub fn light_vnm_texture(&self) -> Result<&wgpu::Texture> {
        Ok(&self.targets.get(Slot::LightVnm)?.texture)
    }

    /// The kernel's mean tau of the latest frame (Rgba16Float: rgb tau, alpha 1 where a tap hit).
    pub fn tau_texture(&self) -> Result<&wgpu::Texture> {
        Ok(&self.targets.get(Slot::Tau)?.texture)
    }

    /// The settings and parameters of the latest frame.
    pub fn last_frame(&self) -> Option<&(RenderSettings, FrameParams)> {
        self.last.as_ref()
    }

    /// Reads every target of the latest frame back to the CPU. In a frame of several lights
    /// the radiance, reflection and ground are their sums; the light maps, the other AOVs and
    /// the parameters are those of one light (the maps and AOVs the last's, the parameters the
    /// first's), so the CPU twins take frames of one light.
    pub fn read_frame(&self) -> Result<FrameData> {
        self.read_back(true)
    }

    /// [`Renderer::read_frame`] without the maps from the light (the light maps, light-exit
    /// maps, coverage map and shadow map are left empty): what the image and its AOVs need
    /// ([`crate::Aovs::from_frame`], [`FrameData::background`]), a fraction of the read-back.
    pub fn read_camera_frame(&self) -> Result<FrameData> {
        self.read_back(false)
    }

    /// The latest frame's targets, the maps from the light with them when `light_side`.
    fn read_back(&self, light_side: bool) -> Result<FrameData> {
        let Some((settings, params)) = &self.last else {
            return Err(RenderError::Gpu("nothing has been rendered yet".into()));
        };
        read_frame::read_frame(
            (&self.device, &self.queue),
            &self.targets,
            settings,
            params,
            &self.opaque,
            (self.uploaded_view_paths(), &self.traced_tau),
            light_side,
        )
    }
}

impl CompareImage {
    /// Copies the latest radiance of `renderer` (e.g. a `raymarch` frame) on the GPU, reusing
    /// `previous` when its size matches.
    pub fn copy_radiance(renderer: &Renderer, previous: Option<Self>) -> Result<Self> {
        let source = renderer.radiance_texture()?;
        let texture = match previous {
            Some(p) if p.texture.size() == source.size() => p.texture,
            _ => Self::create(renderer.device(), source.width(), source.height()),
        };
        let mut encoder =
            renderer
                .device()
                .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("vnm compare copy"),
                });
        encoder.copy_texture_to_texture(
            source.as_image_copy(),
            texture.as_image_copy(),
            source.size(),
        );
        renderer.queue().submit([encoder.finish()]);
        Ok(Self::from_texture(texture))
    }
}
