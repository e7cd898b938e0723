//! The eframe app: wires the side panel, the 3D view, background loading, the CPU reference,
//! screenshots and the scripted `--set` hook together. The central panel with the 3D view is
//! drawn by [`view`].

mod view;

use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use vnm_render::{CompareImage, RenderSettings};

use super::controls::{Compare, Controls};
use super::loader::{self, LoadJob, Loaded};
use super::orbit::OrbitCamera;
use super::panel::{self, PanelInput, ReferenceStatus, SceneInfo};
use super::progressive::{FrameState, Progressive};
use super::reference_job::{reference_size, ReferenceJob};
use super::screenshot::{self, PendingShot, PixelRect};
use super::script::{self, Assignment};
use super::stats::Stats;
use super::viewport::Viewport;

/// Initial render scale on a software (CPU) adapter.
const CPU_RENDER_SCALE: f32 = 0.5;

/// How the app was started.
pub(crate) struct Config {
    /// The scene to open first.
    pub(crate) scene: PathBuf,
    /// Bake options for scenes that need a bake.
    pub(crate) bake_options: vnm_bake::BakeOptions,
    /// `--screenshot`: save the window here after `frames` frames and exit.
    pub(crate) screenshot: Option<PathBuf>,
    /// Frames before the screenshot.
    pub(crate) frames: u32,
    /// `--set` changes.
    pub(crate) script: Vec<Assignment>,
    /// Frame before which they apply.
    pub(crate) script_frame: u32,
    /// Render every frame (`--continuous`; a `--screenshot` run forces frames only while
    /// [`Viewer::scripted_frames_due`]).
    pub(crate) continuous: bool,
    /// `--orbit`: degrees the camera turns before each of the first `frames` frames.
    pub(crate) orbit: Option<f32>,
    /// The environment of `--env`, read and prefiltered before the window opened.
    pub(crate) env: Option<(PathBuf, vnm_render::PrefilteredEnv)>,
    /// The error a `--screenshot` run ends with, if any.
    pub(crate) outcome: Arc<Mutex<Option<anyhow::Error>>>,
}

/// The loaded scene.
struct Scene {
    /// Its translucent objects' renderers: one for most scenes, rendered as it always was; a
    /// scene of several renders them all ([`vnm_render::ObjectsRenderer`]).
    objects: vnm_render::ObjectsRenderer,
    info: SceneInfo,
}

impl Scene {
    /// The first translucent object's renderer (the only one of most scenes).
    fn renderer(&self) -> &vnm_render::Renderer {
        self.objects
            .renderer(0)
            .expect("a scene has a translucent object")
    }

    /// Whether `what` holds of any object's renderer (a table building, a build finished).
    fn any(&self, what: impl Fn(&vnm_render::Renderer) -> bool) -> bool {
        (0..self.objects.len()).any(|k| self.objects.renderer(k).is_some_and(&what))
    }
}

/// The CPU reference and what it was computed with.
struct Reference {
    image: CompareImage,
    settings: RenderSettings,
    elapsed: Duration,
    version: u64,
}

/// The app.
pub(crate) struct Viewer {
    rs: egui_wgpu::RenderState,
    adapter: String,
    config: Config,
    viewport: Viewport,
    scene: Option<Scene>,
    loading: Option<LoadJob>,
    controls: Option<Controls>,
    camera: OrbitCamera,
    stats: Stats,
    errors: Vec<String>,
    path_text: String,
    bake_res: u32,
    reference: Option<Reference>,
    reference_job: Option<ReferenceJob>,
    reference_version: u64,
    /// A reference was started for this scene (so a failed one is not retried every frame).
    reference_tried: bool,
    shot: Option<(PendingShot, bool)>,
    last_shot: Option<String>,
    script_done: bool,
    view_px: PixelRect,
    panel_px: PixelRect,
    frame_size: (u32, u32),
    /// The latest environment loaded (`None` file: the studio), prefiltered.
    env: Option<(Option<PathBuf>, vnm_render::PrefilteredEnv)>,
    /// Which environment the scene's renderer holds (`None`: none uploaded yet).
    env_uploaded: Option<Option<PathBuf>>,
    /// Previews while anything moves, the full-quality frame once still.
    progressive: Progressive,
    /// Camera turns of `--orbit` done so far.
    orbit_steps: u32,
}

fn px_rect(r: egui::Rect, ppp: f32) -> PixelRect {
    [
        (r.min.x * ppp).round().max(0.0) as u32,
        (r.min.y * ppp).round().max(0.0) as u32,
        (r.max.x * ppp).round().max(0.0) as u32,
        (r.max.y * ppp).round().max(0.0) as u32,
    ]
}

impl Viewer {
    /// Creates the app on eframe's wgpu device and starts loading the first scene.
    pub(crate) fn new(cc: &eframe::CreationContext<'_>, config: Config) -> anyhow::Result<Self> {
        let rs = cc.wgpu_render_state.clone().ok_or_else(|| {
            anyhow::anyhow!(
                "eframe started without a wgpu device (the app needs the wgpu renderer)"
            )
        })?;
        let info = rs.adapter.get_info();
        let adapter = format!("{} ({:?}, {:?})", info.name, info.backend, info.device_type);
        super::view_blit::install(&rs);
        let viewport = Viewport::new();
        let mut app = Self {
            adapter,
            viewport,
            scene: None,
            loading: None,
            controls: None,
            camera: OrbitCamera::default(),
            stats: Stats::default(),
            errors: Vec::new(),
            path_text: config.scene.display().to_string(),
            bake_res: config.bake_options.res,
            reference: None,
            reference_job: None,
            reference_version: 0,
            reference_tried: false,
            shot: None,
            last_shot: None,
            script_done: config.script.is_empty(),
            view_px: [0; 4],
            panel_px: [0; 4],
            frame_size: (0, 0),
            env: config.env.clone().map(|(p, e)| (Some(p), e)),
            env_uploaded: None,
            progressive: Progressive::default(),
            orbit_steps: 0,
            rs,
            config,
        };
        let first = app.config.scene.clone();
        app.open(&cc.egui_ctx, first);
        Ok(app)
    }

    fn error(&mut self, message: String) {
        tracing::error!("{message}");
        if self.errors.last() != Some(&message) {
            self.errors.push(message);
        }
        if self.errors.len() > 8 {
            self.errors.remove(0);
        }
    }

    /// Ends a `--screenshot` run with an error.
    fn fail(&mut self, ctx: &egui::Context, message: String) {
        if self.config.screenshot.is_some() {
            if let Ok(mut o) = self.config.outcome.lock() {
                o.get_or_insert_with(|| anyhow::anyhow!("{message}"));
            }
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
        }
        self.error(message);
    }

    fn open(&mut self, ctx: &egui::Context, path: PathBuf) {
        if let Err(e) = loader::check_path(&path) {
            self.fail(ctx, format!("{e:#}"));
            return;
        }
        let options = vnm_bake::BakeOptions {
            res: self.bake_res,
            ..self.config.bake_options.clone()
        };
        self.loading = Some(LoadJob::spawn(
            path,
            options,
            self.rs.device.clone(),
            self.rs.queue.clone(),
            ctx.clone(),
        ));
    }

    fn finish_load(&mut self, loaded: Loaded) {
        let Some(first) = loaded.objects.renderer(0) else {
            return;
        };
        let bake = first.bake();
        let info = SceneInfo {
            path: loaded.path.clone(),
            bake: Arc::clone(bake),
            lut_bindings: first.lut_bindings(),
            load_time: loaded.elapsed,
            note: loaded.objects.is_opaque_only().then(|| {
                format!(
                    "note: {} has no translucent object: showing its opaque surfaces only",
                    loaded.path.display()
                )
            }),
            opaque: {
                let o = first.opaque();
                o.names
                    .iter()
                    .cloned()
                    .zip(o.triangle_counts.iter().copied())
                    .collect()
            },
        };
        if let Some(note) = &info.note {
            tracing::info!("{note}");
        }
        let bakes: Vec<&vnm_bake::Bake> = (0..loaded.objects.len())
            .filter_map(|k| loaded.objects.renderer(k).map(|r| r.bake().as_ref()))
            .collect();
        let first = self.controls.is_none();
        let mut controls = Controls::for_bakes(&bakes, self.controls.as_ref());
        if !info.opaque.is_empty() {
            // The scene brings its own surroundings: the ground plane would lie over them.
            controls.ground = false;
        }
        // A scene file's lights are its lights: the first in the panel, the rest as given.
        let lights: Vec<_> = loaded
            .lights
            .iter()
            .map(crate::lights::from_scene)
            .collect();
        if let Some((first, rest)) = lights.split_first() {
            controls.take_light((first.light, first.strength));
            controls.other_lights = rest.iter().map(|l| (l.light, l.strength)).collect();
        } else {
            controls.other_lights.clear();
        }
        controls.scene_cameras = loaded
            .cameras
            .iter()
            .map(|c| (c.name.clone(), crate::lights::camera_pose(c)))
            .collect();
        controls.placements = loaded
            .objects
            .names()
            .map(|name| crate::app::controls::Placement {
                name: name.to_owned(),
                translucent: true,
                offset: [0.0; 3],
                turn: [0.0; 3],
            })
            .collect::<Vec<_>>()
            .into_iter()
            .chain(
                info.opaque
                    .iter()
                    .map(|(name, _)| crate::app::controls::Placement {
                        name: name.clone(),
                        translucent: false,
                        offset: [0.0; 3],
                        turn: [0.0; 3],
                    }),
            )
            .collect();
        if first && self.rs.adapter.get_info().device_type == wgpu::DeviceType::Cpu {
            // A software adapter shades every pixel on the CPU: start at half resolution.
            controls.render_scale = CPU_RENDER_SCALE;
        }
        if first {
            if let Some((path, _)) = &self.config.env {
                controls.env_file = Some(path.clone());
                controls.env_text = path.display().to_string();
            }
        }
        self.controls = Some(controls);
        self.env_uploaded = None;
        self.path_text = loaded.path.display().to_string();
        self.scene = Some(Scene {
            objects: loaded.objects,
            info,
        });
        self.viewport.reset();
        self.progressive.reset();
        self.stats = Stats::default();
        self.reference = None;
        self.reference_job = None;
        self.reference_tried = false;
    }

    fn poll_jobs(&mut self, ctx: &egui::Context) {
        if let Some(result) = self.loading.as_ref().and_then(LoadJob::poll) {
            let path = self.loading.take().map(|j| j.path).unwrap_or_default();
            match result {
                Ok(loaded) => self.finish_load(loaded),
                Err(e) => {
                    let message = format!("{e:#}");
                    let shown = path.display().to_string();
                    if message.contains(&shown) {
                        self.fail(ctx, message);
                    } else {
                        self.fail(ctx, format!("{shown}: {message}"));
                    }
                }
            }
        }
        if let Some(result) = self.reference_job.as_ref().and_then(ReferenceJob::poll) {
            self.reference_job = None;
            let uploaded = result.and_then(|r| {
                let image = CompareImage::upload(
                    &self.rs.device,
                    &self.rs.queue,
                    r.settings.width,
                    r.settings.height,
                    &r.pixels,
                )?;
                Ok((image, r))
            });
            match uploaded {
                Ok((image, r)) => {
                    self.reference_version += 1;
                    self.reference = Some(Reference {
                        image,
                        settings: r.settings,
                        elapsed: r.elapsed,
                        version: self.reference_version,
                    });
                }
                Err(e) => self.error(format!("reference: {e:#}")),
            }
        }
        if let Some(result) = self.shot.as_ref().and_then(|s| s.0.poll()) {
            let Some((shot, exit)) = self.shot.take() else {
                return;
            };
            match result {
                Ok((w, h)) => {
                    self.last_shot = Some(format!("saved {} ({w}×{h})", shot.path.display()));
                    if exit {
                        self.print_summary(&shot.path);
                        ctx.send_viewport_cmd(egui::ViewportCommand::Close);
                    }
                }
                Err(e) => self.fail(ctx, format!("screenshot: {e:#}")),
            }
        }
    }

    /// The one-line JSON summary of a `--screenshot` run (stdout).
    fn print_summary(&self, path: &std::path::Path) {
        let controls = self.controls.as_ref();
        let summary = serde_json::json!({
            "screenshot": path.display().to_string(),
            "view": self.view_px,
            "panel": self.panel_px,
            "frame_size": [self.frame_size.0, self.frame_size.1],
            "frames": self.stats.frames,
            "fps": self.stats.fps(),
            "frame_ms": self.stats.frame_ms,
            "pass_ms": self.stats.mean_passes_ms().into_iter()
                .map(|(k, v)| (k.to_string(), serde_json::json!(v)))
                .collect::<serde_json::Map<_, _>>(),
            "method": controls.map(|c| c.method.name()),
            "state": self.progressive.state().map(FrameState::label),
            "tau_table_build_ms": self.stats.tau_table_build_ms,
            "cell_table_build_ms": self.stats.cell_table_build_ms,
            "adapter": self.adapter,
        });
        let mut summary = summary;
        if let (Some(deg), Some(map)) = (self.config.orbit, summary.as_object_mut()) {
            let motion = self.progressive.motion();
            map.insert("orbit_deg".into(), serde_json::json!(deg));
            map.insert(
                "moving_frames".into(),
                serde_json::json!(motion.moving_frames),
            );
            map.insert("fps_moving".into(), serde_json::json!(motion.fps_moving()));
            map.insert(
                "converge_ms".into(),
                serde_json::json!(motion.converge_ms()),
            );
        }
        println!("{summary}");
    }

    fn handle_drops(&mut self, ctx: &egui::Context) {
        let dropped = ctx.input(|i| i.raw.dropped_files.first().map(|f| f.path().to_path_buf()));
        if let Some(path) = dropped {
            self.open(ctx, path);
        }
    }

    /// Whether the loaded scene's first frame is complete: rendered, with its tables built.
    fn first_frame_complete(&self) -> bool {
        self.stats.frames > 0 && !self.stats.tau_table_building && !self.stats.cell_table_building
    }

    /// Whether a `--screenshot` run still forces frames: until its `--frames` are rendered.
    /// Afterwards frames render as in the interactive viewer (on a change such as a `--set` or
    /// an `--orbit` step, or to install a finished table), so that waiting for a table does not
    /// render frames that share its cores.
    pub(super) fn scripted_frames_due(&self) -> bool {
        self.config.screenshot.is_some() && self.stats.frames < self.config.frames as u64
    }

    fn apply_script(&mut self, ctx: &egui::Context) {
        if self.script_done || self.stats.frames + 1 < self.config.script_frame as u64 {
            return;
        }
        // A change after the first frame waits for its tables, as a user would: it then
        // measures its own rebuild.
        if self.config.script_frame > 1 && !self.first_frame_complete() {
            return;
        }
        let Some(controls) = self.controls.as_mut() else {
            return;
        };
        self.script_done = true;
        let mut failures = Vec::new();
        for a in &self.config.script {
            if let Err(e) = script::apply(a, controls, &mut self.camera) {
                failures.push(format!("--set {}={}: {e}", a.key, a.value));
            }
        }
        for f in failures {
            self.fail(ctx, f);
        }
    }

    /// `--orbit DEG`: turns the camera by DEG before each of `--frames` frames, then lets it
    /// stop. The turn starts once the loaded scene's first frame is complete (its tables
    /// built), as a user's drag would, so that the motion measures frames and not the scene's
    /// first table builds.
    fn orbit_step(&mut self) {
        let Some(deg) = self.config.orbit else {
            return;
        };
        if self.scene.is_none() || self.orbit_steps >= self.config.frames {
            return;
        }
        if self.orbit_steps == 0 && !self.first_frame_complete() {
            return;
        }
        self.camera.azimuth_deg = (self.camera.azimuth_deg + deg).rem_euclid(360.0);
        self.orbit_steps += 1;
    }

    fn start_reference(&mut self, ctx: &egui::Context) {
        let (Some(scene), Some(controls)) = (&self.scene, &self.controls) else {
            return;
        };
        if scene.objects.len() > 1 {
            self.error(
                "reference: the CPU reference renders one translucent object; this scene has \
                 several"
                    .into(),
            );
            return;
        }
        let settings = self.reference_settings(scene, controls);
        self.reference_job = Some(ReferenceJob::spawn(
            (
                scene.renderer().bake().clone(),
                scene.renderer().opaque_surfaces().to_vec(),
            ),
            settings,
            controls.reference_taps,
            ctx.clone(),
        ));
    }

    fn reference_settings(&self, scene: &Scene, controls: &Controls) -> RenderSettings {
        let (w, h) = reference_size(
            self.frame_size.0,
            self.frame_size.1,
            controls.reference_size,
        );
        let mut s = controls.render_settings(scene.renderer().bake(), &self.camera, w, h);
        s.timed = false;
        s
    }

    fn reference_status(&self) -> ReferenceStatus {
        if let Some(job) = &self.reference_job {
            return ReferenceStatus::Running(job.elapsed());
        }
        match (&self.reference, &self.scene, &self.controls) {
            (Some(r), Some(scene), Some(c)) => {
                let mut now = self.reference_settings(scene, c);
                now.method = r.settings.method;
                now.taps = r.settings.taps;
                ReferenceStatus::Ready {
                    stale: now != r.settings,
                    elapsed: r.elapsed,
                    size: r.image.size(),
                }
            }
            _ => ReferenceStatus::None,
        }
    }

    fn side_panel(&mut self, ui: &mut egui::Ui) -> panel::PanelActions {
        let reference = self.reference_status();
        let loading = self
            .loading
            .as_ref()
            .map(|j| (j.path.as_path(), j.stage(), j.elapsed(), j.fraction()));
        let input = PanelInput {
            scene: self.scene.as_ref().map(|s| &s.info),
            loading,
            stats: &self.stats,
            adapter: &self.adapter,
            reference,
            last_shot: self.last_shot.as_deref(),
            max_light_map: self.rs.device.limits().max_texture_dimension_2d,
            frame_size: self.frame_size,
            frame_state: self
                .progressive
                .state()
                .map(|s| (s, self.progressive.preview_size())),
        };
        let response = egui::Panel::left("controls")
            .resizable(true)
            .default_size(330.0)
            .show(ui, |ui| {
                panel::show(
                    ui,
                    self.controls.as_mut(),
                    &mut self.path_text,
                    &mut self.bake_res,
                    &input,
                )
            });
        self.panel_px = px_rect(response.response.rect, ui.ctx().pixels_per_point());
        response.inner
    }

    fn handle_actions(&mut self, ctx: &egui::Context, actions: panel::PanelActions) {
        if let Some(path) = actions.open {
            self.open(ctx, path);
        }
        if actions.reset_camera {
            self.camera = OrbitCamera::default();
        }
        // Choosing the CPU comparison computes a reference when there is none yet.
        let wants_reference = self
            .controls
            .as_ref()
            .is_some_and(|c| c.compare == Compare::Reference)
            && self.reference.is_none()
            && self.reference_job.is_none()
            && !self.reference_tried;
        if actions.compute_reference || wants_reference {
            self.reference_tried = true;
            self.start_reference(ctx);
        }
        if self.shot.is_none() && (actions.shot_window || actions.shot_view) {
            let (what, crop) = if actions.shot_view {
                ("view", Some(self.view_px))
            } else {
                ("window", None)
            };
            let path = screenshot::default_path(what);
            self.shot = Some((PendingShot::request(ctx, path, crop), false));
        }
    }

    fn scripted_screenshot(&mut self, ctx: &egui::Context) {
        let Some(path) = self.config.screenshot.clone() else {
            return;
        };
        // The screenshot is of a final frame: the motion (`--orbit`, `--set`) is done, the
        // full-quality frame is in, and a light bake's tau table of its light (built on a
        // worker) too.
        let orbit_done = self.config.orbit.is_none() || self.orbit_steps >= self.config.frames;
        if self.shot.is_none()
            && self.stats.frames >= self.config.frames as u64
            && orbit_done
            && self.script_done
            && self.progressive.state() == Some(FrameState::Final)
            && !self.stats.tau_table_building
            && !self.stats.cell_table_building
        {
            self.shot = Some((PendingShot::request(ctx, path, None), true));
        }
    }
}

impl eframe::App for Viewer {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        self.poll_jobs(&ctx);
        self.handle_drops(&ctx);
        self.apply_script(&ctx);
        self.orbit_step();
        let actions = self.side_panel(ui);
        // No fill: the 3D view covers the panel (on a software adapter every covered pixel
        // drawn twice costs frame time).
        egui::CentralPanel::default()
            .frame(egui::Frame::central_panel(ui.style()).fill(egui::Color32::TRANSPARENT))
            .show(ui, |ui| self.central(ui));
        self.handle_actions(&ctx, actions);
        self.scripted_screenshot(&ctx);
        if self.loading.is_some() || self.reference_job.is_some() || self.shot.is_some() {
            ctx.request_repaint_after(Duration::from_millis(100));
        } else if self.config.screenshot.is_some() {
            // A `--screenshot` run looks again until its shot is taken (a frame that renders
            // nothing new costs only the window).
            ctx.request_repaint_after(Duration::from_millis(250));
        }
    }
}
