//! Frame statistics: milliseconds per pass (smoothed) and frames per second of rendered frames.

use std::collections::VecDeque;
use std::time::{Duration, Instant};

/// Window over which frames per second are counted (at least three frames).
const FPS_WINDOW: Duration = Duration::from_secs(2);
/// Weight of the newest frame in the smoothed pass times.
const SMOOTHING: f64 = 0.2;

/// Timings of the rendered frames.
#[derive(Default)]
pub(crate) struct Stats {
    /// Smoothed milliseconds per pass, in execution order.
    pub(crate) passes_ms: Vec<(&'static str, f64)>,
    /// Smoothed milliseconds of the whole frame (render, comparison and display, CPU side).
    pub(crate) frame_ms: f64,
    recent: VecDeque<Instant>,
    /// Frames rendered since the scene loaded.
    pub(crate) frames: u64,
    /// Per-pass totals over every frame since the scene loaded (for the `--screenshot` summary).
    totals_ms: Vec<(&'static str, f64)>,
    timed_frames: u64,
    first: Option<Instant>,
    /// The latest frame reused the light maps (the light pass did not run).
    pub(crate) light_reused: bool,
    /// Bytes the renderer holds on the GPU (bake, uniforms, targets), as of the latest frame.
    pub(crate) gpu_bytes: u64,
    /// Of those, the tau table's (the LUT).
    pub(crate) tau_table_bytes: u64,
    /// A light bake: the latest rebuild of its tau table (when the light, light-map size or
    /// kernel radius changed), ms of wall clock on its worker thread.
    pub(crate) tau_table_build_ms: Option<f64>,
    /// A light bake's tau table is being rebuilt (frames meanwhile use the latest one, and the
    /// ray-march for the taps it lacks).
    pub(crate) tau_table_building: bool,
    /// The latest build of the light cell table (`cells` lookup; when the light, light-map size
    /// or kernel radius changed), ms of wall clock on its worker thread.
    pub(crate) cell_table_build_ms: Option<f64>,
    /// The light cell table is being rebuilt (frames meanwhile take the smooth lookup).
    pub(crate) cell_table_building: bool,
    /// The (frame size, light-map side) those bytes were counted for.
    pub(crate) memory_sizes: Option<((u32, u32), u32)>,
}

impl Stats {
    /// Records a rendered frame: its pass times, whether it reused the light maps, and its total
    /// CPU-side time.
    pub(crate) fn record(
        &mut self,
        passes: &[(&'static str, Duration)],
        light_reused: bool,
        frame: Duration,
    ) {
        self.light_reused = light_reused;
        let now = Instant::now();
        self.frames += 1;
        self.first.get_or_insert(now);
        self.recent.push_back(now);
        // Keep at least three frames so that slow frame rates are still measured.
        while self.recent.len() > 3
            && self
                .recent
                .front()
                .is_some_and(|t| now.duration_since(*t) > FPS_WINDOW)
        {
            self.recent.pop_front();
        }
        let ms = |d: &Duration| d.as_secs_f64() * 1e3;
        self.frame_ms = smooth(self.frame_ms, ms(&frame), self.frames == 1);
        if passes.is_empty() {
            return;
        }
        // A frame that reuses the light maps has no light pass: its entry keeps the time of the
        // last frame that ran it (and `light_reused` says so).
        for (name, d) in passes {
            match self.passes_ms.iter_mut().find(|(n, _)| n == name) {
                Some(entry) => entry.1 = smooth(entry.1, ms(d), false),
                None => self.passes_ms.push((*name, ms(d))),
            }
            match self.totals_ms.iter_mut().find(|(n, _)| n == name) {
                Some(entry) => entry.1 += ms(d),
                None => self.totals_ms.push((*name, ms(d))),
            }
        }
        self.timed_frames += 1;
    }

    /// Records what the renderer holds on the GPU (`vnm render --stats` writes the same).
    pub(crate) fn record_memory(
        &mut self,
        resources: &[vnm_render::GpuResource],
        sizes: ((u32, u32), u32),
    ) {
        self.memory_sizes = Some(sizes);
        self.gpu_bytes = resources.iter().map(|r| r.bytes).sum();
        self.tau_table_bytes = resources
            .iter()
            .filter(|r| r.tau_table)
            .map(|r| r.bytes)
            .sum();
    }

    /// Frames per second over the last two seconds or three frames (0 before two frames).
    pub(crate) fn fps(&self) -> f64 {
        match (self.recent.front(), self.recent.back()) {
            (Some(a), Some(b)) if self.recent.len() >= 2 && b > a => {
                (self.recent.len() - 1) as f64 / b.duration_since(*a).as_secs_f64()
            }
            _ => 0.0,
        }
    }

    /// Total milliseconds per pass over every timed frame since the scene loaded, divided by
    /// the number of timed frames (a pass that some frames skip counts 0 for them).
    pub(crate) fn mean_passes_ms(&self) -> Vec<(&'static str, f64)> {
        let n = self.timed_frames.max(1) as f64;
        self.totals_ms.iter().map(|(k, v)| (*k, v / n)).collect()
    }
}

fn smooth(old: f64, new: f64, first: bool) -> f64 {
    if first || old == 0.0 {
        new
    } else {
        old + SMOOTHING * (new - old)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn records_passes_and_counts_frames() {
        let mut s = Stats::default();
        let p = [("light", Duration::from_millis(2))];
        s.record(&p, false, Duration::from_millis(5));
        s.record(&p, false, Duration::from_millis(5));
        assert_eq!(s.frames, 2);
        assert!((s.mean_passes_ms()[0].1 - 2.0).abs() < 1e-9);
        assert!((s.frame_ms - 5.0).abs() < 1e-9);
        // A frame without the light pass keeps its last time.
        s.record(
            &[("gather", Duration::from_millis(3))],
            true,
            Duration::from_millis(4),
        );
        assert_eq!(s.passes_ms.len(), 2);
        assert!((s.passes_ms[0].1 - 2.0).abs() < 1e-9);
        assert!(s.light_reused);
    }
}
