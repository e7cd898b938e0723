//! The CPU reference for the difference view, computed on demand at low resolution on a
//! background thread ([`vnm_render::cpu::reference_among`]).

use std::sync::mpsc::{self, Receiver, TryRecvError};
use std::time::{Duration, Instant};

use vnm_render::RenderSettings;

/// A finished reference image.
pub(crate) struct ReferenceImage {
    /// The settings it was computed with (its own width and height).
    pub(crate) settings: RenderSettings,
    /// Linear radiance, alpha = coverage, top row first.
    pub(crate) pixels: Vec<[f32; 4]>,
    /// Computation time.
    pub(crate) elapsed: Duration,
}

/// A reference in progress.
pub(crate) struct ReferenceJob {
    started: Instant,
    result: Receiver<anyhow::Result<ReferenceImage>>,
}

/// The size of a reference image with long side `long` and the aspect of `width x height`.
pub(crate) fn reference_size(width: u32, height: u32, long: u32) -> (u32, u32) {
    let (w, h) = (width.max(1) as f32, height.max(1) as f32);
    let s = long.max(8) as f32 / w.max(h);
    (
        ((w * s).round() as u32).max(1),
        ((h * s).round() as u32).max(1),
    )
}

impl ReferenceJob {
    /// Starts the reference of `settings` (already at the reference's size) with `taps` taps,
    /// the object among the scene's `opaque` surfaces.
    pub(crate) fn spawn(
        (bake, opaque): (std::sync::Arc<vnm_bake::Bake>, Vec<vnm_bake::OpaqueSurface>),
        settings: RenderSettings,
        taps: u32,
        ctx: egui::Context,
    ) -> Self {
        let (tx, rx) = mpsc::channel();
        let started = Instant::now();
        let spawned = std::thread::Builder::new()
            .name("vnm reference".into())
            .spawn(move || {
                let result = vnm_render::cpu::reference_among(&bake, &opaque, &settings, taps)
                    .map(|pixels| ReferenceImage {
                        settings,
                        pixels,
                        elapsed: started.elapsed(),
                    })
                    .map_err(anyhow::Error::from);
                let _ = tx.send(result);
                ctx.request_repaint();
            });
        if let Err(e) = spawned {
            tracing::error!("could not start the reference thread: {e}");
        }
        Self {
            started,
            result: rx,
        }
    }

    /// The result once the thread is done.
    pub(crate) fn poll(&self) -> Option<anyhow::Result<ReferenceImage>> {
        match self.result.try_recv() {
            Ok(r) => Some(r),
            Err(TryRecvError::Empty) => None,
            Err(TryRecvError::Disconnected) => {
                Some(Err(anyhow::anyhow!("the reference stopped unexpectedly")))
            }
        }
    }

    /// Time since the start.
    pub(crate) fn elapsed(&self) -> Duration {
        self.started.elapsed()
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn reference_keeps_the_aspect() {
        assert_eq!(super::reference_size(960, 480, 128), (128, 64));
        assert_eq!(super::reference_size(0, 0, 0), (8, 8));
    }
}
