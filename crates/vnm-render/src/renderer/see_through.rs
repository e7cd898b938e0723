//! The camera's paths through the media for a see-through frame: traced on the CPU when what
//! they depend on changes ([`crate::view_paths::ViewPathKey`]), uploaded for the see-through
//! pass, and kept for the read-back and the twins.

use std::sync::Arc;
use std::time::{Duration, Instant};

use super::*;
use crate::view_paths::{ViewPathKey, ViewPathTracer, ViewPaths};

/// The latest paths and the tracer that made them.
#[derive(Default)]
pub(super) struct ViewPathState {
    /// The mesh tracer over the bake's media, built by the first see-through or `trace` frame.
    tracer: Option<Arc<vnm_bake::MeshTracer>>,
    /// The paths of the latest see-through frame, and as uploaded.
    paths: Option<ViewPaths>,
    uploaded: Vec<crate::model::gpu_data::GpuViewPath>,
    /// A tracer over the opaque surfaces as placed for `opaque_version`.
    opaque: Option<(u64, Option<vnm_bake::MeshTracer>)>,
    /// Traces made so far.
    traces: u64,
}

impl Renderer {
    /// Traces and uploads the paths of a frame of `settings` unless the latest ones are for
    /// the same camera, size, placement and ior; the trace's wall-clock time when it ran.
    pub(super) fn prepare_view_paths(
        &mut self,
        settings: &RenderSettings,
        params: &FrameParams,
    ) -> Result<Option<Duration>> {
        let key = ViewPathKey::of(settings, params, self.opaque_version);
        if self.view_paths.paths.as_ref().is_some_and(|p| p.key == key) {
            return Ok(None);
        }
        let start = Instant::now();
        let tracer = self.mesh_tracer()?;
        // Forgotten first: a refused upload leaves no paths that match.
        self.view_paths.paths = None;
        if self.view_paths.opaque.as_ref().map(|o| o.0) != Some(self.opaque_version) {
            let opaque = crate::view_paths::opaque_tracer(&self.opaque);
            self.view_paths.opaque = Some((self.opaque_version, opaque));
        }
        let opaque = self.view_paths.opaque.as_ref().and_then(|o| o.1.as_ref());
        let paths = ViewPathTracer::new(&tracer, &self.bake)?
            .with_opaque(opaque, &self.opaque)
            .trace_image(&key);
        let uploaded = paths.to_gpu();
        self.see_through.upload_paths(&self.device, &uploaded)?;
        self.view_paths.paths = Some(paths);
        self.view_paths.uploaded = uploaded;
        self.view_paths.traces += 1;
        Ok(Some(start.elapsed()))
    }

    /// The mesh tracer over the bake's media (the see-through paths' and `trace`'s), built
    /// by the first frame that needs it.
    pub(super) fn mesh_tracer(&mut self) -> Result<Arc<vnm_bake::MeshTracer>> {
        if let Some(t) = &self.view_paths.tracer {
            return Ok(t.clone());
        }
        let t = Arc::new(
            vnm_bake::MeshTracer::from_bake(&self.bake)
                .map_err(|e| RenderError::InvalidBake(e.to_string()))?,
        );
        self.view_paths.tracer = Some(t.clone());
        Ok(t)
    }

    /// The latest see-through frame's paths as the GPU holds them (empty before one).
    pub(super) fn uploaded_view_paths(&self) -> &[crate::model::gpu_data::GpuViewPath] {
        if self.view_paths.paths.is_some() {
            &self.view_paths.uploaded
        } else {
            &[]
        }
    }

    /// The camera's paths of the latest see-through frame (`None` before one).
    pub fn view_paths(&self) -> Option<&ViewPaths> {
        self.view_paths.paths.as_ref()
    }

    /// How many times this renderer has traced the camera's paths: a frame that changes only
    /// sigma_t, the scatter or the light traces none.
    pub fn view_path_traces(&self) -> u64 {
        self.view_paths.traces
    }
}
