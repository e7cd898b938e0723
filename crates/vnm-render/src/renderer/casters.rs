//! This object's coloured shadow for the other objects of a scene ([`crate::objects`]): its
//! caster map for each light, drawn from its light and light-exit maps into a layer of the
//! array the objects share; and the other objects' casters this object's frames receive.

use super::*;
use crate::model::caster::CasterSource;

impl Renderer {
    /// Draws this object's caster map for each light of `settings` into layer `layer(k)` of
    /// `maps` (a [`crate::objects`] array of `settings.light_map`² layers), and says where each
    /// lies, with the passes' times (when `settings.timed`). Runs the shadow, light, light-exit
    /// and caster passes of every light; in a frame of one light the next [`Renderer::render`]
    /// of the same light reuses those maps (they are that frame's).
    pub fn render_casters(
        &mut self,
        settings: &RenderSettings,
        maps: &wgpu::Texture,
        layer: impl Fn(usize) -> u32,
    ) -> Result<(Vec<CasterSource>, FrameTimings)> {
        settings.validate(&self.bake)?;
        self.place_for(settings)?;
        let count = settings.lights().count();
        let mut sources = Vec::with_capacity(count);
        let timing = self.timing_for(settings);
        let mut timings = FrameTimings {
            timing,
            ..FrameTimings::default()
        };
        for k in 0..count {
            let Some(lit) = settings.lit_by(k) else {
                break;
            };
            let params = self.params(&lit)?;
            let source = CasterSource {
                placement: params.placement,
                light_from_world: params.frame.light_from_world,
                light: params.lamp,
                side: crate::model::limits::caster_side(lit.light_map),
            };
            let inputs = LightInputs::of(&params, self.bake.media.len());
            let cast = (inputs.clone(), params.media, layer(k), maps.clone());
            // One light that has not changed (nor the media, nor where the map goes): the map
            // in the array and the light maps in the pool are still this frame's.
            let unchanged = count == 1
                && self.reuse_light_maps
                && self.cast.as_ref() == Some(&cast)
                && self.light_inputs.as_ref() == Some(&inputs)
                && self.exit_inputs.as_ref() == Some(&inputs);
            if unchanged {
                sources.push(source);
                continue;
            }
            self.cast = None;
            self.queue
                .write_buffer(&self.frame_buffer, 0, bytemuck::bytes_of(&params.frame));
            self.queue
                .write_buffer(&self.media_buffer, 0, bytemuck::bytes_of(&params.media));
            let size = self.frame_size(&lit, &params);
            let passes: &[FramePass] = if self.opaque.is_empty() && self.shadow_map_ready {
                &[FramePass::Light, FramePass::LightExit, FramePass::Caster]
            } else {
                &[
                    FramePass::Shadow,
                    FramePass::Light,
                    FramePass::LightExit,
                    FramePass::Caster,
                ]
            };
            let times = self.run_graph(passes, size, timing, None)?;
            graph::add_times(&mut timings.passes, times);
            self.shadow_map_ready = true;
            let from = &self.targets.get(Slot::CasterMap)?.texture;
            let mut encoder = self
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("vnm caster map"),
                });
            encoder.copy_texture_to_texture(
                from.as_image_copy(),
                wgpu::TexelCopyTextureInfo {
                    texture: maps,
                    mip_level: 0,
                    origin: wgpu::Origin3d {
                        x: 0,
                        y: 0,
                        z: layer(k),
                    },
                    aspect: wgpu::TextureAspect::All,
                },
                from.size(),
            );
            self.queue.submit([encoder.finish()]);
            // One light: the maps in the pool are the frame's; several: the last light's.
            let inputs = (count == 1).then_some(inputs);
            self.maps_of_this_frame = inputs.is_some();
            self.cast = inputs.is_some().then_some(cast);
            self.light_inputs = inputs.clone();
            self.exit_inputs = inputs;
            self.coverage_level = None;
            debug_assert_eq!(source.side, size.caster);
            sources.push(source);
        }
        Ok((sources, timings))
    }

    /// The other objects' casters this object's frames receive from now on (`uniforms.count`
    /// per light, their maps in `maps`); a count of 0 removes them.
    pub fn set_casters(
        &mut self,
        uniforms: &crate::model::gpu_data::CasterUniforms,
        maps: &wgpu::Texture,
    ) {
        self.scene.casters_mut().set(&self.queue, uniforms, maps);
    }

    /// The sizes of a frame of `settings`: the light tint the caster map's when other objects'
    /// casters are bound, one texel otherwise.
    pub(super) fn frame_size(&self, settings: &RenderSettings, params: &FrameParams) -> FrameSize {
        let mut size = FrameSize::of(settings, params);
        if self.scene.casters().count() > 0 {
            size.tint = size.caster;
        }
        size
    }
}
