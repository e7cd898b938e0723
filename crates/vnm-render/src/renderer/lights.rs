//! The lights of a frame after the first: each renders its own shadow map, light maps,
//! coverage, gather, reflection, light-exit maps and ground, adding its term to the sums of
//! the lights before it (`frame.light_index`, [`crate::gpu::light_sums`]). The camera
//! G-buffer and the environment are the first light's pass's, shared.

use super::*;

/// The targets summed over lights, in the light sums' order.
const SUMMED: [Slot; 3] = [Slot::Radiance, Slot::Reflect, Slot::Ground];

impl Renderer {
    /// Renders `settings`' lights after the first into the frame the first one's passes left
    /// in the targets, their pass times added to `times` under the same names. Afterwards the
    /// light maps in the pool are the last light's: the next frame renders the first's again.
    pub(super) fn render_extra_lights(
        &mut self,
        settings: &RenderSettings,
        size: FrameSize,
        timing: Timing,
        times: &mut graph::PassTimes,
    ) -> Result<()> {
        let count = settings.lights().count();
        if count == 1 {
            return Ok(());
        }
        self.scene
            .light_sums_mut()
            .fit(&self.device, (size.width, size.height));
        let ground = settings.ground || !self.opaque.is_empty();
        for k in 1..count {
            let Some(mut lit) = settings.lit_by(k) else {
                break;
            };
            // The cell table is the first light's.
            if lit.lookup == crate::model::choices::Lookup::Cells {
                lit.lookup = crate::model::choices::Lookup::Smooth;
            }
            let mut params = self.params(&lit)?;
            params.frame.light_index = k as u32;
            self.queue
                .write_buffer(&self.frame_buffer, 0, bytemuck::bytes_of(&params.frame));
            self.copy_into_sums(settings.reflect, ground)?;
            let passes: Vec<FramePass> = [
                (FramePass::Gather, true),
                (FramePass::Shadow, !self.opaque.is_empty()),
                (FramePass::Light, true),
                (FramePass::Coverage, params.frame.tap_coverage != 0),
                (FramePass::Reflect, settings.reflect),
                (FramePass::LightExit, ground),
                (FramePass::Ground, ground),
            ]
            .into_iter()
            .filter_map(|(pass, runs)| runs.then_some(pass))
            .collect();
            for (pass, t) in self.run_graph(&passes, size, timing, None)? {
                match times.iter_mut().find(|(p, _)| *p == pass) {
                    Some((_, sum)) => *sum += t,
                    None => times.push((pass, t)),
                }
            }
        }
        self.light_inputs = None;
        self.exit_inputs = None;
        self.coverage_level = None;
        Ok(())
    }

    /// Copies the summed targets the frame has so far ([`SUMMED`]: the radiance, and the
    /// reflection and the ground where they run) into the light sums.
    fn copy_into_sums(&self, reflect: bool, ground: bool) -> Result<()> {
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("vnm light sums"),
            });
        let sums = self.scene.light_sums();
        for (i, slot) in SUMMED.iter().enumerate() {
            let runs = match slot {
                Slot::Reflect => reflect,
                Slot::Ground => ground,
                _ => true,
            };
            if !runs {
                continue;
            }
            let from = &self.targets.get(*slot)?.texture;
            encoder.copy_texture_to_texture(
                from.as_image_copy(),
                sums.texture(i).as_image_copy(),
                from.size(),
            );
        }
        self.queue.submit([encoder.finish()]);
        Ok(())
    }
}
