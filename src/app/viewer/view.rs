//! The central panel of the [`Viewer`]: the 3D view, its messages and drop target, the camera
//! input, the environment the renderer holds and the frame it renders.

use std::time::{Duration, Instant};

use super::{px_rect, Viewer};
use crate::app::controls::{Compare, MAX_RENDER_SCALE};
use crate::app::orbit::OrbitCamera;
use crate::app::progressive::FrameState;

/// How often the window looks whether a table being built on its worker is done: each look
/// redraws the window (about 28 ms of the two cores on llvmpipe), which the build shares.
const TABLE_POLL: Duration = Duration::from_millis(250);

impl Viewer {
    pub(super) fn central(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        if !self.errors.is_empty() {
            let mut dismiss = false;
            egui::Frame::new()
                .fill(ui.visuals().extreme_bg_color)
                .inner_margin(6.0)
                .show(ui, |ui| {
                    for e in &self.errors {
                        ui.colored_label(ui.visuals().error_fg_color, e);
                    }
                    dismiss = ui.small_button("dismiss").clicked();
                });
            if dismiss {
                self.errors.clear();
            }
        }
        if let Some(job) = &self.loading {
            ui.horizontal(|ui| {
                ui.spinner();
                ui.label(format!(
                    "Loading {} — {}… {:.1} s{}",
                    job.path.display(),
                    job.stage(),
                    job.elapsed().as_secs_f32(),
                    if self.scene.is_some() {
                        " (the current scene stays interactive)"
                    } else {
                        ""
                    }
                ));
            });
        }
        let rect = ui.available_rect_before_wrap();
        let ppp = ctx.pixels_per_point();
        self.view_px = px_rect(rect, ppp);
        let response = ui.allocate_rect(rect, egui::Sense::click_and_drag());
        self.render_view(&ctx, rect, ppp);
        match self.viewport.paint_callback(rect) {
            Some(callback) if self.scene.is_some() => {
                ui.painter().add(callback);
            }
            _ => {
                let text = if self.loading.is_some() {
                    "baking or reading the scene…"
                } else {
                    "open a scene: type a path in the panel or drop a file here"
                };
                ui.painter().text(
                    rect.center(),
                    egui::Align2::CENTER_CENTER,
                    text,
                    egui::FontId::proportional(16.0),
                    ui.visuals().weak_text_color(),
                );
            }
        }
        self.camera_input(&ctx, &response);
        let hovering = ctx.input(|i| !i.raw.hovered_files.is_empty());
        if hovering {
            ui.painter()
                .rect_filled(rect, 0.0, egui::Color32::from_black_alpha(160));
            ui.painter().text(
                rect.center(),
                egui::Align2::CENTER_CENTER,
                "drop to open (.gltf .glb .obj .toml .vnm)",
                egui::FontId::proportional(20.0),
                egui::Color32::WHITE,
            );
        }
    }

    fn camera_input(&mut self, ctx: &egui::Context, response: &egui::Response) {
        if response.dragged() {
            let d = response.drag_delta();
            self.camera.drag(d.x, d.y);
        }
        if response.hovered() {
            let (scroll, pinch) = ctx.input(|i| (i.smooth_scroll_delta.y, i.zoom_delta()));
            if scroll != 0.0 || pinch != 1.0 {
                self.camera.scroll(scroll, pinch);
            }
        }
        if !ctx.egui_wants_keyboard_input() && ctx.input(|i| i.key_pressed(egui::Key::R)) {
            self.camera = OrbitCamera::default();
        }
    }

    /// Gives the renderer the environment the controls ask for: loads and prefilters a new
    /// file (or the studio); a file that cannot be read leaves the previous environment in
    /// place, the controls pointing back at it and the error in the panel.
    fn sync_environment(&mut self, ctx: &egui::Context) {
        let (Some(scene), Some(controls)) = (self.scene.as_mut(), self.controls.as_mut()) else {
            return;
        };
        if !(controls.environment || controls.background || controls.ground) {
            return;
        }
        let wanted = controls.env_file.clone();
        if self.env_uploaded.as_ref() == Some(&wanted) {
            return;
        }
        if self.env.as_ref().map(|(p, _)| p) != Some(&wanted) {
            let map = match &wanted {
                Some(path) => vnm_render::EnvMap::load(path),
                None => Ok(vnm_render::EnvMap::studio()),
            };
            match map {
                Ok(map) => {
                    self.env = Some((wanted.clone(), vnm_render::PrefilteredEnv::new(&map)));
                    controls.env_error = None;
                }
                Err(e) => {
                    let message = e.to_string();
                    controls.env_error = Some(message.clone());
                    // Back to the environment in use (the studio when none was loaded).
                    let previous = self.env.as_ref().map(|(p, _)| p.clone()).unwrap_or(None);
                    controls.env_file = previous.clone();
                    controls.env_text = previous
                        .map(|p| p.display().to_string())
                        .unwrap_or_default();
                    self.fail(ctx, message);
                    return;
                }
            }
        }
        if let Some((path, env)) = &self.env {
            scene.objects.set_environment(env);
            self.env_uploaded = Some(path.clone());
            self.viewport.reset();
        }
    }

    fn render_view(&mut self, ctx: &egui::Context, rect: egui::Rect, ppp: f32) {
        self.sync_environment(ctx);
        let scripted = self.scripted_frames_due();
        let (Some(scene), Some(controls)) = (self.scene.as_mut(), self.controls.as_ref()) else {
            return;
        };
        let limit = self.rs.device.limits().max_texture_dimension_2d;
        let scale = controls.render_scale.clamp(0.1, MAX_RENDER_SCALE) * ppp;
        let w = ((rect.width() * scale).round() as u32).clamp(1, limit);
        let h = ((rect.height() * scale).round() as u32).clamp(1, limit);
        self.frame_size = (w, h);
        let full = controls.render_settings(scene.renderer().bake(), &self.camera, w, h);
        let (mut state, mut settings) =
            self.progressive
                .frame(&full, controls.progressive, Instant::now());
        // While a light bake's tau table is built for these settings, the still view keeps its
        // preview; the frame after the build is done installs the table and renders in full.
        let table_done = scene.any(|r| r.table_job_finished());
        if state == FrameState::Final
            && controls.progressive
            && scene.any(|r| r.tau_table_building())
            && !table_done
        {
            (state, settings) = self.progressive.hold(&full);
        }
        let display = controls.display_settings();
        let reference = match (&self.reference, controls.compare) {
            (Some(r), Compare::Reference) => Some((&r.image, r.version)),
            _ => None,
        };
        // While a table is built on its worker thread (a light bake's tau table, the cell
        // table), frames use what there is (the latest tau table and the ray-march for what it
        // lacks; the smooth lookup until the cell table is in); the frame after a table is done
        // renders again to install it.
        let force = self.config.continuous || controls.continuous || scripted;
        let result = if scene.objects.len() == 1 {
            match scene.objects.renderer_mut(0) {
                Some(renderer) => self.viewport.update(
                    &self.rs,
                    renderer,
                    &settings,
                    &display,
                    controls.compare,
                    reference,
                    force || table_done,
                ),
                None => Ok(None),
            }
        } else {
            // Every object its own media and placement, with the first's preview.
            let every: Vec<vnm_render::RenderSettings> = (0..scene.objects.len())
                .filter_map(|k| {
                    let bake = scene.objects.renderer(k)?.bake();
                    let own = controls.object_settings(k, bake, &self.camera, (w, h));
                    Some(vnm_render::RenderSettings {
                        width: settings.width,
                        height: settings.height,
                        taps: settings.taps,
                        lookup: settings.lookup,
                        ..own
                    })
                })
                .collect();
            self.viewport.update_objects(
                &self.rs,
                &mut scene.objects,
                &every,
                &display,
                force || table_done,
            )
        };
        let (tau_building, cells_building) = (
            scene.any(|r| r.tau_table_building()),
            scene.any(|r| r.cell_table_building()),
        );
        let building = tau_building || cells_building;
        match result {
            Ok(Some(report)) if report.rendered => {
                self.progressive.shown(
                    state,
                    (settings.width, settings.height),
                    !building,
                    report.elapsed,
                    Instant::now(),
                );
                tracing::debug!(
                    "{:?} frame {}x{}: {:.1} ms, passes {:?}",
                    state,
                    settings.width,
                    settings.height,
                    report.elapsed.as_secs_f64() * 1e3,
                    report.timings.passes
                );
                self.stats.record(
                    &report.timings.passes,
                    report.timings.light_reused,
                    report.elapsed,
                );
                // Resources change only with the target sizes or a light bake's new tau table:
                // list them again only then.
                let sizes = (self.frame_size, settings.light_map);
                if let Some(t) = report.timings.tau_table_build {
                    self.stats.tau_table_build_ms = Some(t.as_secs_f64() * 1e3);
                }
                if let Some(t) = report.timings.cell_table_build {
                    self.stats.cell_table_build_ms = Some(t.as_secs_f64() * 1e3);
                }
                if self.stats.memory_sizes != Some(sizes)
                    || report.timings.tau_table_build.is_some()
                    || report.timings.cell_table_build.is_some()
                {
                    self.stats
                        .record_memory(&scene.objects.gpu_resources(), sizes);
                }
            }
            Ok(_) => {}
            Err(e) => {
                let message = format!("render: {e:#}");
                self.fail(ctx, message);
            }
        }
        self.stats.tau_table_building = tau_building;
        self.stats.cell_table_building = cells_building;
        if force {
            ctx.request_repaint();
        } else if let Some(wait) = self.progressive.until_settled(Instant::now()) {
            // Moving: render the final frame once the settings have held still.
            ctx.request_repaint_after(wait);
        } else if building || state == FrameState::Waiting {
            // Look again shortly: the frame after the table is done installs it (and renders
            // the full frame a held preview stood for).
            ctx.request_repaint_after(TABLE_POLL);
        }
    }
}
