//! Progressive frames: while the camera, the light or a slider moves, the view renders a cheap
//! preview (fewer pixels, fewer taps, the nearest lookup); once the settings have held still for
//! [`SETTLE`], it renders the full-quality frame, which is the frame `vnm render` gives at the
//! same settings. Anything that changes the settings starts the cycle again. The preview's pixel
//! count follows its measured cost, so that a preview takes about [`PREVIEW_BUDGET`] whatever
//! the adapter and the scene.

use std::time::{Duration, Instant};

use vnm_render::{Lookup, Method, RenderSettings};

/// How long the settings must hold before the full-quality frame is rendered. Pointer events
/// arrive a few frames apart during a drag, so a shorter wait would start a full frame between
/// two of them.
pub(crate) const SETTLE: Duration = Duration::from_millis(150);

/// What a preview frame may cost (the renderer's part; the window's own drawing comes on top,
/// about 30 ms at 1280×800 on llvmpipe with two cores).
pub(crate) const PREVIEW_BUDGET: Duration = Duration::from_millis(50);

/// The preview's share of the full frame's width and height, by step: each step about halves
/// the pixels. It starts at [`PREVIEW_START_STEP`] and follows its cost.
pub(crate) const PREVIEW_SCALES: [f32; 7] = [1.0, 0.7, 0.5, 0.35, 0.25, 0.18, 0.125];

/// The preview's first step (half the width and height).
pub(crate) const PREVIEW_START_STEP: usize = 2;

/// At most this many gather taps in a preview (the centre and the first ring of four).
pub(crate) const PREVIEW_MAX_TAPS: u32 = 5;

/// What the latest frame of the view is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum FrameState {
    /// Something moved within [`SETTLE`]: a cheap preview.
    Moving,
    /// The settings held still: the full-quality frame (or, with progressive frames off, every
    /// frame).
    Final,
    /// The settings held still, but a light bake's tau table for them is being built: the
    /// preview stays ([`Progressive::hold`]), as a full frame would ray-march most of its taps
    /// on the cores the build needs.
    Waiting,
}

impl FrameState {
    /// The panel's word for it.
    pub(crate) fn label(self) -> &'static str {
        match self {
            FrameState::Moving => "moving: preview",
            FrameState::Final => "final",
            FrameState::Waiting => "still: preview until the tau table is in",
        }
    }
}

/// The cheap version of `full`: `scale` of its width and of its height, at most
/// [`PREVIEW_MAX_TAPS`] taps and the nearest lookup (which needs no cell table, so a light drag
/// never waits for one). The light map, the media and every shading term stay, so the preview
/// looks like the frame it stands for and needs no new light maps or tables.
pub(crate) fn preview_settings(full: &RenderSettings, scale: f32) -> RenderSettings {
    let mut s = full.clone();
    s.width = ((full.width as f32 * scale).round() as u32).max(1);
    s.height = ((full.height as f32 * scale).round() as u32).max(1);
    s.taps = full.taps.min(PREVIEW_MAX_TAPS);
    if s.method == Method::Vnm {
        s.lookup = Lookup::Nearest;
    }
    s
}

/// Decides each frame's state from the full-quality settings it would render, sizes the
/// preview, and times the motion (frames per second while moving, milliseconds from the stop
/// to the final frame).
#[derive(Debug)]
pub(crate) struct Progressive {
    /// The full-quality settings of the latest frame.
    last: Option<RenderSettings>,
    /// When they last changed.
    changed_at: Option<Instant>,
    /// The latest state handed out.
    state: Option<FrameState>,
    /// The latest motion, as measured.
    motion: MotionClock,
    /// The preview's step in [`PREVIEW_SCALES`].
    preview_step: usize,
    /// The size of the latest preview (a preview of another size also paid for its new
    /// targets, so only a preview of the same size measures the step).
    preview_size: Option<(u32, u32)>,
}

impl Default for Progressive {
    fn default() -> Self {
        Self {
            last: None,
            changed_at: None,
            state: None,
            motion: MotionClock::default(),
            preview_step: PREVIEW_START_STEP,
            preview_size: None,
        }
    }
}

/// Frames and times of the latest motion.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct MotionClock {
    /// Preview frames rendered since the motion began.
    pub(crate) moving_frames: u32,
    first_moving: Option<Instant>,
    last_moving: Option<Instant>,
    /// When the settings last changed (the motion's stop, once no change follows).
    stop: Option<Instant>,
    /// When the final frame after the stop was shown.
    final_at: Option<Instant>,
}

impl MotionClock {
    /// Preview frames per second over the motion (`None` before two preview frames).
    pub(crate) fn fps_moving(&self) -> Option<f64> {
        let (a, b) = (self.first_moving?, self.last_moving?);
        let span = b.duration_since(a).as_secs_f64();
        (self.moving_frames >= 2 && span > 0.0).then(|| (self.moving_frames - 1) as f64 / span)
    }

    /// Milliseconds from the last change until the final frame was shown (`None` until it was).
    pub(crate) fn converge_ms(&self) -> Option<f64> {
        let (stop, done) = (self.stop?, self.final_at?);
        Some(done.duration_since(stop).as_secs_f64() * 1e3)
    }
}

impl Progressive {
    /// The state of a frame at `now` whose full-quality settings are `full`, and the settings to
    /// render. With `enabled` false every frame is final.
    pub(crate) fn frame(
        &mut self,
        full: &RenderSettings,
        enabled: bool,
        now: Instant,
    ) -> (FrameState, RenderSettings) {
        if self.last.as_ref() != Some(full) {
            // The first frame of a scene has nothing to move from: it is final at once.
            if self.last.is_some() {
                if self.state != Some(FrameState::Moving) {
                    self.motion = MotionClock::default();
                }
                self.changed_at = Some(now);
                self.motion.stop = Some(now);
                self.motion.final_at = None;
            }
            self.last = Some(full.clone());
        }
        let moving = enabled
            && self
                .changed_at
                .is_some_and(|t| now.duration_since(t) < SETTLE);
        let state = if moving {
            FrameState::Moving
        } else {
            FrameState::Final
        };
        self.state = Some(state);
        let settings = match state {
            FrameState::Moving => preview_settings(full, PREVIEW_SCALES[self.preview_step]),
            FrameState::Final | FrameState::Waiting => full.clone(),
        };
        (state, settings)
    }

    /// Turns a final frame of `full` into a [`FrameState::Waiting`] one: the current preview.
    /// The next [`Self::frame`] is final again if nothing moved, so the full frame renders as
    /// soon as the caller stops holding.
    pub(crate) fn hold(&mut self, full: &RenderSettings) -> (FrameState, RenderSettings) {
        self.state = Some(FrameState::Waiting);
        (
            FrameState::Waiting,
            preview_settings(full, PREVIEW_SCALES[self.preview_step]),
        )
    }

    /// Records that a frame of `state` and `size` was rendered in `cost` and shown at `now`;
    /// `complete` is false while the frame still waits for something (a light bake's table on
    /// its worker). A preview's cost picks the next preview's step: a step smaller above 1.5
    /// times [`PREVIEW_BUDGET`], a step larger below 0.4 times it (a step doubles the pixels),
    /// judged only on a preview of the same size as the one before.
    pub(crate) fn shown(
        &mut self,
        state: FrameState,
        size: (u32, u32),
        complete: bool,
        cost: Duration,
        now: Instant,
    ) {
        match state {
            FrameState::Moving => {
                if self.preview_size == Some(size) {
                    let budget = PREVIEW_BUDGET.as_secs_f64();
                    let cost = cost.as_secs_f64();
                    if cost > 1.5 * budget {
                        self.preview_step = (self.preview_step + 1).min(PREVIEW_SCALES.len() - 1);
                    } else if cost < 0.4 * budget {
                        self.preview_step = self.preview_step.saturating_sub(1);
                    }
                }
                self.preview_size = Some(size);
                let m = &mut self.motion;
                m.moving_frames += 1;
                m.first_moving.get_or_insert(now);
                m.last_moving = Some(now);
            }
            FrameState::Final => {
                if complete && self.motion.stop.is_some() && self.motion.final_at.is_none() {
                    self.motion.final_at = Some(now);
                }
            }
            FrameState::Waiting => {}
        }
    }

    /// How long until a moving view should render its final frame (`None`: not moving).
    pub(crate) fn until_settled(&self, now: Instant) -> Option<Duration> {
        if self.state != Some(FrameState::Moving) {
            return None;
        }
        let t = self.changed_at?;
        Some(SETTLE.saturating_sub(now.duration_since(t)))
    }

    /// The size of the latest preview shown while the view is moving (`None` once final).
    pub(crate) fn preview_size(&self) -> Option<(u32, u32)> {
        self.preview_size
            .filter(|_| self.state == Some(FrameState::Moving))
    }

    /// The latest state handed out.
    pub(crate) fn state(&self) -> Option<FrameState> {
        self.state
    }

    /// The latest motion's measurements.
    pub(crate) fn motion(&self) -> MotionClock {
        self.motion
    }

    /// The preview's share of the full frame's width and height.
    #[cfg(test)]
    fn preview_scale(&self) -> f32 {
        PREVIEW_SCALES[self.preview_step]
    }

    /// Forgets everything (a new scene): its first frame is final.
    pub(crate) fn reset(&mut self) {
        *self = Self::default();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings() -> RenderSettings {
        let options = vnm_bake::BakeOptions {
            res: 8,
            ..Default::default()
        };
        let bake = vnm_bake::bake(&vnm_bake::scenes::cube_cavity(true), &options).expect("bake");
        let mut s = RenderSettings::new(&bake);
        s.width = 101;
        s.height = 60;
        s.lookup = Lookup::Cells;
        s
    }

    #[test]
    fn a_still_view_is_final_and_renders_the_full_settings() {
        let full = settings();
        let mut p = Progressive::default();
        let t0 = Instant::now();
        let (state, s) = p.frame(&full, true, t0);
        assert_eq!(state, FrameState::Final);
        assert_eq!(s, full);
        let (state, s) = p.frame(&full, true, t0 + Duration::from_millis(5));
        assert_eq!(state, FrameState::Final);
        assert_eq!(s, full);
    }

    #[test]
    fn a_change_previews_until_settled_then_renders_the_full_settings() {
        let full = settings();
        let mut p = Progressive::default();
        let t0 = Instant::now();
        p.frame(&full, true, t0);
        let mut moved = full.clone();
        moved.camera_dir = glam::Vec3::new(0.3, 0.2, 1.0).normalize();
        let t1 = t0 + Duration::from_millis(10);
        let (state, s) = p.frame(&moved, true, t1);
        assert_eq!(state, FrameState::Moving);
        assert_eq!((s.width, s.height, s.taps), (51, 30, PREVIEW_MAX_TAPS));
        assert_eq!(PREVIEW_SCALES[PREVIEW_START_STEP], 0.5);
        assert_eq!(s.lookup, Lookup::Nearest);
        assert_eq!(s.camera_dir, moved.camera_dir);
        assert_eq!(p.until_settled(t1), Some(SETTLE));
        p.shown(state, (s.width, s.height), true, PREVIEW_BUDGET, t1);
        // Still moving just before the settle time, final after it: exactly the new settings.
        let (state, _) = p.frame(&moved, true, t1 + SETTLE - Duration::from_millis(1));
        assert_eq!(state, FrameState::Moving);
        let t2 = t1 + SETTLE;
        let (state, s) = p.frame(&moved, true, t2);
        assert_eq!(state, FrameState::Final);
        assert_eq!(s, moved);
        let size = (s.width, s.height);
        p.shown(
            state,
            size,
            true,
            Duration::from_millis(900),
            t2 + Duration::from_millis(40),
        );
        let ms = p.motion().converge_ms().expect("a final frame was shown");
        assert!(
            (ms - (SETTLE.as_secs_f64() * 1e3 + 40.0)).abs() < 1e-6,
            "{ms}"
        );
    }

    /// A still view held while a table builds shows the preview and is not final (no screenshot,
    /// no convergence yet); once the caller stops holding, the same settings give the final
    /// frame and the convergence time runs to it.
    #[test]
    fn a_held_view_shows_the_preview_until_released() {
        let full = settings();
        let mut p = Progressive::default();
        let t0 = Instant::now();
        p.frame(&full, true, t0);
        let mut moved = full.clone();
        moved.light = vnm_render::Light::Directional(glam::Vec3::new(0.5, 0.5, 0.2).normalize());
        let (state, preview) = p.frame(&moved, true, t0 + Duration::from_millis(1));
        assert_eq!(state, FrameState::Moving);
        let t1 = t0 + Duration::from_millis(1) + SETTLE;
        let (state, _) = p.frame(&moved, true, t1);
        assert_eq!(state, FrameState::Final);
        let (state, held) = p.hold(&moved);
        assert_eq!(
            (state, p.state()),
            (FrameState::Waiting, Some(FrameState::Waiting))
        );
        assert_eq!(held, preview);
        assert_eq!(p.until_settled(t1), None);
        p.shown(state, (held.width, held.height), false, PREVIEW_BUDGET, t1);
        assert_eq!(p.motion().converge_ms(), None);
        let t2 = t1 + Duration::from_secs(8);
        let (state, s) = p.frame(&moved, true, t2);
        assert_eq!((state, &s), (FrameState::Final, &moved));
        p.shown(state, (s.width, s.height), true, PREVIEW_BUDGET, t2);
        let ms = p.motion().converge_ms().expect("the final frame was shown");
        assert!(
            (ms - 8000.0 - SETTLE.as_secs_f64() * 1e3).abs() < 1e-6,
            "{ms}"
        );
    }

    #[test]
    fn any_change_restarts_the_cycle_and_the_clock() {
        let full = settings();
        let mut p = Progressive::default();
        let t0 = Instant::now();
        p.frame(&full, true, t0);
        let mut a = full.clone();
        a.sigma_t[0][0] *= 2.0;
        for k in 0..4u64 {
            let t = t0 + Duration::from_millis(100 * (k + 1));
            a.irradiance[0] += 0.1;
            let (state, s) = p.frame(&a, true, t);
            assert_eq!(state, FrameState::Moving);
            p.shown(state, (s.width, s.height), true, PREVIEW_BUDGET, t);
        }
        let m = p.motion();
        assert_eq!(m.moving_frames, 4);
        assert!((m.fps_moving().expect("four frames") - 10.0).abs() < 1e-6);
        assert_eq!(m.converge_ms(), None);
        // Final frames while a table is still building do not end the motion.
        let t = t0 + Duration::from_secs(2);
        let (state, _) = p.frame(&a, true, t);
        assert_eq!(state, FrameState::Final);
        let size = (a.width, a.height);
        p.shown(state, size, false, Duration::from_millis(900), t);
        assert_eq!(p.motion().converge_ms(), None);
        p.shown(
            state,
            size,
            true,
            Duration::from_millis(900),
            t + Duration::from_millis(1),
        );
        assert!(p.motion().converge_ms().is_some());
        // A new motion counts from zero.
        a.irradiance[1] += 0.1;
        let (state, _) = p.frame(&a, true, t + Duration::from_secs(1));
        assert_eq!(state, FrameState::Moving);
        assert_eq!(p.motion().moving_frames, 0);
        assert_eq!(p.motion().converge_ms(), None);
    }

    #[test]
    fn the_preview_follows_its_cost() {
        let mut p = Progressive::default();
        let t = Instant::now();
        let start = PREVIEW_SCALES[PREVIEW_START_STEP];
        let (a, b) = ((50, 40), (70, 56));
        // The first preview of a size only pays for its targets: no step.
        p.shown(FrameState::Moving, a, true, PREVIEW_BUDGET * 4, t);
        assert_eq!(p.preview_scale(), start);
        // Twice the budget: a step smaller; at the budget: stays.
        p.shown(FrameState::Moving, a, true, PREVIEW_BUDGET * 2, t);
        assert_eq!(p.preview_scale(), PREVIEW_SCALES[PREVIEW_START_STEP + 1]);
        p.shown(FrameState::Moving, b, true, PREVIEW_BUDGET * 2, t);
        assert_eq!(p.preview_scale(), PREVIEW_SCALES[PREVIEW_START_STEP + 1]);
        p.shown(FrameState::Moving, b, true, PREVIEW_BUDGET, t);
        assert_eq!(p.preview_scale(), PREVIEW_SCALES[PREVIEW_START_STEP + 1]);
        // Never past the ends; final frames leave it alone.
        for _ in 0..20 {
            p.shown(FrameState::Moving, b, true, PREVIEW_BUDGET * 100, t);
        }
        assert_eq!(p.preview_scale(), PREVIEW_SCALES[PREVIEW_SCALES.len() - 1]);
        p.shown(FrameState::Final, b, true, Duration::from_secs(5), t);
        assert_eq!(p.preview_scale(), PREVIEW_SCALES[PREVIEW_SCALES.len() - 1]);
        for _ in 0..20 {
            p.shown(FrameState::Moving, b, true, Duration::from_millis(1), t);
        }
        assert_eq!(p.preview_scale(), 1.0);
    }

    #[test]
    fn off_renders_every_frame_at_full_quality() {
        let full = settings();
        let mut p = Progressive::default();
        let t0 = Instant::now();
        p.frame(&full, false, t0);
        let mut moved = full.clone();
        moved.zoom = 2.0;
        let (state, s) = p.frame(&moved, false, t0 + Duration::from_millis(1));
        assert_eq!(state, FrameState::Final);
        assert_eq!(s, moved);
    }
}
