//! `trace` frames: the light and camera maps read back after their passes, every gather tap's
//! tau traced on the CPU ([`crate::cpu::traced_taps`]), uploaded for the gather.

use std::time::{Duration, Instant};

use super::*;

impl Renderer {
    /// Traces the taps of the frame of `params` from the maps in the pool and uploads them; the
    /// wall-clock time of the read-back, the trace and the upload.
    pub(super) fn trace_taps(&mut self, params: &FrameParams) -> Result<Duration> {
        let start = Instant::now();
        let tracer = self.mesh_tracer()?;
        let vec4 = |slot| read_frame::read_vec4(&self.device, &self.queue, &self.targets, slot);
        let camera_position = vec4(Slot::CameraPosition)?;
        let light_irradiance = vec4(Slot::LightIrradiance)?;
        let light_position = vec4(Slot::LightPosition)?;
        let light_vnm =
            read_frame::read_u32(&self.device, &self.queue, &self.targets, Slot::LightVnm)?;
        let maps = crate::cpu::TapMaps {
            camera_position: &camera_position,
            light_map: params.frame.light_map_size.x,
            light_vnm: &light_vnm,
            light_irradiance: &light_irradiance,
            light_position: &light_position,
        };
        let taus = crate::cpu::traced_taps(&self.bake, &tracer, params, &maps);
        self.gather.upload_traced(&self.device, &taus)?;
        self.traced_tau = taus;
        Ok(start.elapsed())
    }
}
