//! The side panel: scene loading, one section per non-void medium, light, method, view and debug
//! views, screenshots and statistics. It edits [`Controls`] and returns what the user asked for.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

use egui::{RichText, Slider, Ui};
use vnm_bake::Bake;
use vnm_render::{DisplayMode, Lookup, Method};

use super::controls::{debug_views, Compare, Controls, MAX_DENSITY, MAX_RENDER_SCALE};
use super::stats::Stats;
use crate::bake_stats::{lut_bits, BakeStats};
use crate::method::RenderMethod;

/// What the panel shows about the loaded scene.
pub(crate) struct SceneInfo {
    /// The file.
    pub(crate) path: PathBuf,
    /// Its bake (shared with the renderer).
    pub(crate) bake: Arc<Bake>,
    /// Storage bindings the LUT is split across.
    pub(crate) lut_bindings: u32,
    /// Load time.
    pub(crate) load_time: Duration,
}

/// State of the CPU reference.
pub(crate) enum ReferenceStatus {
    /// None computed.
    None,
    /// Being computed for this long.
    Running(Duration),
    /// Ready.
    Ready {
        /// Whether the settings changed since.
        stale: bool,
        /// Computation time.
        elapsed: Duration,
        /// Its size.
        size: (u32, u32),
    },
}

/// Everything read-only the panel shows.
pub(crate) struct PanelInput<'a> {
    /// The loaded scene.
    pub(crate) scene: Option<&'a SceneInfo>,
    /// A load in progress: file, stage, elapsed.
    pub(crate) loading: Option<(&'a std::path::Path, &'static str, Duration, Option<f32>)>,
    /// Frame statistics.
    pub(crate) stats: &'a Stats,
    /// Adapter name and backend.
    pub(crate) adapter: &'a str,
    /// The CPU reference.
    pub(crate) reference: ReferenceStatus,
    /// The latest screenshot message.
    pub(crate) last_shot: Option<&'a str>,
    /// Largest light map the device allows.
    pub(crate) max_light_map: u32,
    /// Size of the rendered frame, pixels.
    pub(crate) frame_size: (u32, u32),
}

/// What the user asked for this frame.
#[derive(Default)]
pub(crate) struct PanelActions {
    /// Open this file.
    pub(crate) open: Option<PathBuf>,
    /// Reset the camera.
    pub(crate) reset_camera: bool,
    /// Compute the CPU reference now.
    pub(crate) compute_reference: bool,
    /// Save the whole window.
    pub(crate) shot_window: bool,
    /// Save the 3D view only.
    pub(crate) shot_view: bool,
}

/// Draws the panel.
pub(crate) fn show(
    ui: &mut Ui,
    controls: Option<&mut Controls>,
    path_text: &mut String,
    bake_res: &mut u32,
    input: &PanelInput<'_>,
) -> PanelActions {
    let mut actions = PanelActions::default();
    egui::ScrollArea::vertical()
        .auto_shrink([false; 2])
        .show(ui, |ui| {
            ui.heading("vnm");
            scene_section(ui, path_text, bake_res, input, &mut actions);
            match controls {
                Some(c) => {
                    media_section(ui, c);
                    light_section(ui, c);
                    method_section(ui, c, input);
                    view_section(ui, c, input, &mut actions);
                }
                None => {
                    ui.label("No scene loaded yet.");
                }
            }
            capture_section(ui, input, &mut actions);
            stats_section(ui, input);
        });
    actions
}

fn section(ui: &mut Ui, title: &str, add: impl FnOnce(&mut Ui)) {
    egui::CollapsingHeader::new(RichText::new(title).strong())
        .default_open(true)
        .show(ui, add);
}

fn scene_section(
    ui: &mut Ui,
    path_text: &mut String,
    bake_res: &mut u32,
    input: &PanelInput<'_>,
    actions: &mut PanelActions,
) {
    section(ui, "Scene", |ui| {
        ui.horizontal(|ui| {
            let h = ui.spacing().interact_size.y;
            let button = 50.0;
            let w = (ui.available_width() - button - ui.spacing().item_spacing.x).max(60.0);
            let edit = ui.add_sized(
                [w, h],
                egui::TextEdit::singleline(path_text).hint_text(".glb .gltf .obj .toml .vnm"),
            );
            let open = ui
                .add_sized([button, h], egui::Button::new("Open"))
                .clicked();
            let enter = edit.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
            if open || enter {
                actions.open = Some(PathBuf::from(path_text.trim()));
            }
        });
        ui.add(
            Slider::new(bake_res, vnm_bake::MIN_RES..=vnm_bake::MAX_RES.min(128))
                .text("bake voxels"),
        )
        .on_hover_text(
            "Voxels along the longest axis, used when a scene (not a .vnm) is opened; bakes \
             are cached",
        );
        ui.small("or drop a file on the window");
        if let Some((path, stage, elapsed, fraction)) = input.loading {
            ui.horizontal_wrapped(|ui| {
                ui.spinner();
                ui.label(format!(
                    "{}: {stage}… {:.1} s",
                    file_name(path),
                    elapsed.as_secs_f32()
                ));
            });
            if let Some(f) = fraction {
                ui.add(egui::ProgressBar::new(f).text(format!("LUT {:.0} %", f * 100.0)));
            }
        }
        if let Some(s) = input.scene {
            ui.label(format!(
                "{} ({} voxels, {})",
                file_name(&s.path),
                s.bake.res,
                s.bake.method
            ));
        }
    });
}

fn file_name(path: &std::path::Path) -> String {
    path.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| path.display().to_string())
}

fn media_section(ui: &mut Ui, c: &mut Controls) {
    section(ui, "Media", |ui| {
        if c.media.is_empty() {
            ui.label("This scene has no non-void medium.");
        }
        for m in &mut c.media {
            ui.push_id(m.index, |ui| {
                ui.label(RichText::new(&m.name).strong());
                egui::Grid::new("medium").num_columns(2).show(ui, |ui| {
                    ui.label("extinction colour");
                    ui.color_edit_button_rgb(&mut m.colour)
                        .on_hover_text("sigma_t per channel relative to the largest (linear RGB)");
                    ui.end_row();
                    ui.label("density");
                    ui.add(
                        Slider::new(&mut m.density, 0.0..=MAX_DENSITY)
                            .logarithmic(true)
                            .smallest_positive(0.01)
                            .suffix(" /unit"),
                    );
                    ui.end_row();
                    ui.label("index of refraction");
                    ui.add(Slider::new(&mut m.ior, 1.0..=3.0));
                    ui.end_row();
                    ui.label("roughness");
                    ui.add(Slider::new(&mut m.roughness, 0.0..=1.0))
                        .on_hover_text(
                        "surface roughness of the reflection (glTF roughnessFactor; 0 = mirror)",
                    );
                    ui.end_row();
                });
                let s = m.sigma_t();
                ui.small(format!(
                    "σt = ({:.3}, {:.3}, {:.3}) per scene unit",
                    s[0], s[1], s[2]
                ));
                ui.separator();
            });
        }
    });
}

fn light_section(ui: &mut Ui, c: &mut Controls) {
    section(ui, "Light", |ui| {
        egui::Grid::new("light").num_columns(2).show(ui, |ui| {
            ui.label("azimuth");
            ui.add(Slider::new(&mut c.light.azimuth_deg, 0.0..=360.0).suffix("°"));
            ui.end_row();
            ui.label("elevation");
            ui.add(Slider::new(&mut c.light.elevation_deg, -90.0..=90.0).suffix("°"));
            ui.end_row();
            ui.label("irradiance");
            ui.add(
                Slider::new(&mut c.light_intensity, 0.0..=100.0)
                    .logarithmic(true)
                    .smallest_positive(0.01),
            )
            .on_hover_text("E (π lights a white diffuser to radiance 1)");
            ui.end_row();
            ui.label("colour");
            ui.color_edit_button_rgb(&mut c.light_colour);
            ui.end_row();
            ui.label("reflection");
            ui.checkbox(&mut c.reflect, "surface highlight")
                .on_hover_text("the light reflected by the surface (GGX, Fresnel 1 - Ft)");
            ui.end_row();
        });
    });
    environment_section(ui, c);
}

fn environment_section(ui: &mut Ui, c: &mut Controls) {
    section(ui, "Environment", |ui| {
        ui.horizontal(|ui| {
            let h = ui.spacing().interact_size.y;
            let button = 50.0;
            let spacing = ui.spacing().item_spacing.x;
            let w = (ui.available_width() - 2.0 * (button + spacing)).max(60.0);
            let edit = ui.add_sized(
                [w, h],
                egui::TextEdit::singleline(&mut c.env_text).hint_text(".hdr .exr (empty: studio)"),
            );
            let open = ui
                .add_sized([button, h], egui::Button::new("Open"))
                .on_hover_text("load this equirectangular HDR environment")
                .clicked();
            let enter = edit.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
            if open || enter {
                let text = c.env_text.trim();
                c.env_file = (!text.is_empty()).then(|| PathBuf::from(text));
            }
            if ui
                .add_sized([button, h], egui::Button::new("Studio"))
                .on_hover_text("the built-in procedural studio")
                .clicked()
            {
                c.env_file = None;
                c.env_text.clear();
            }
        });
        let shown = match &c.env_file {
            Some(p) => file_name(p),
            None => "built-in studio".to_string(),
        };
        ui.label(format!("environment: {shown}"));
        if let Some(e) = &c.env_error {
            ui.colored_label(ui.visuals().error_fg_color, e);
        }
        egui::Grid::new("environment")
            .num_columns(2)
            .show(ui, |ui| {
                ui.label("rotation");
                ui.add(Slider::new(&mut c.env_rotation, -180.0..=180.0).suffix("°"));
                ui.end_row();
                ui.label("reflection");
                ui.checkbox(&mut c.environment, "environment")
                    .on_hover_text(
                    "the environment reflected by the surface (prefiltered GGX, Fresnel 1 - Ft)",
                );
                ui.end_row();
                ui.label("background");
                ui.checkbox(&mut c.background, "show the environment")
                    .on_hover_text("off: the flat dark background");
                ui.end_row();
            });
    });
}

/// What a lookup does, in a line (hover text).
fn lookup_about(l: Lookup) -> &'static str {
    match l {
        Lookup::Nearest => {
            "the paper's: the row of the point's own surface voxel (a voxel staircase)"
        }
        Lookup::Smooth => "the rows of the surface voxels around the point, blended (continuous)",
        Lookup::Cells => {
            "light-space cells of a quarter voxel at both path ends where the light leaves the \
             object (rebuilt when the light moves), the smooth lookup elsewhere"
        }
    }
}

fn method_section(ui: &mut Ui, c: &mut Controls, input: &PanelInput<'_>) {
    section(ui, "Method", |ui| {
        ui.horizontal(|ui| {
            for m in Method::ALL {
                ui.radio_value(&mut c.method, m, m.name())
                    .on_hover_text(RenderMethod::Gpu(m).about());
            }
        });
        if c.method == Method::Vnm {
            ui.horizontal(|ui| {
                ui.label("LUT lookup");
                for l in Lookup::ALL {
                    ui.radio_value(&mut c.lookup, l, l.name())
                        .on_hover_text(lookup_about(l));
                }
            });
        }
        let voxel = input.scene.map_or(0.0, |s| s.bake.grid.voxel_size as f32);
        let max_radius = if voxel > 0.0 { voxel * 20.0 } else { 1.0 };
        egui::Grid::new("method").num_columns(2).show(ui, |ui| {
            ui.label("kernel radius");
            ui.add(
                Slider::new(&mut c.radius, 0.0..=max_radius)
                    .suffix(" units")
                    .custom_formatter(|v, _| format!("{v:.4}")),
            );
            ui.end_row();
            if voxel > 0.0 {
                ui.label("");
                ui.small(format!("= {:.2} voxels", c.radius / voxel));
                ui.end_row();
            }
            ui.label("taps");
            ui.add(Slider::new(&mut c.taps, 1..=vnm_render::MAX_TAPS));
            ui.end_row();
            ui.label("");
            ui.checkbox(&mut c.tap_coverage, "coverage-weighted")
                .on_hover_text(
                    "each tap weighted by the share of its kernel cell on the object \
                     (off: the paper's point taps, coarser on outlines)",
                );
            ui.end_row();
            ui.label("light map");
            egui::ComboBox::from_id_salt("light map")
                .selected_text(format!("{0}×{0}", c.light_map))
                .show_ui(ui, |ui| {
                    for n in [128u32, 256, 512, 1024, 2048, 4096, 8192] {
                        if n <= input.max_light_map {
                            ui.selectable_value(&mut c.light_map, n, format!("{n}×{n}"));
                        }
                    }
                });
            ui.end_row();
        });
    });
}

fn view_section(ui: &mut Ui, c: &mut Controls, input: &PanelInput<'_>, actions: &mut PanelActions) {
    section(ui, "View", |ui| {
        egui::Grid::new("view").num_columns(2).show(ui, |ui| {
            ui.label("exposure");
            let mut ev = c.exposure_ev();
            if ui
                .add(Slider::new(&mut ev, -10.0..=10.0).suffix(" EV"))
                .changed()
            {
                c.set_exposure_ev(ev);
            }
            ui.end_row();
            ui.label("tone map");
            egui::ComboBox::from_id_salt("tone map")
                .selected_text(c.display.tone_map.name())
                .show_ui(ui, |ui| {
                    for t in vnm_render::tonemap::ToneMap::ALL {
                        ui.selectable_value(&mut c.display.tone_map, t, t.name());
                    }
                })
                .response
                .on_hover_text("neutral: Khronos PBR Neutral; clip: exposure, then clamp");
            ui.end_row();
            ui.label("debug view");
            egui::ComboBox::from_id_salt("debug view")
                .selected_text(c.display.mode.name())
                .show_ui(ui, |ui| {
                    for v in debug_views() {
                        ui.selectable_value(&mut c.display.mode, v, v.name())
                            .on_hover_text(view_about(v));
                    }
                });
            ui.end_row();
            ui.label("difference");
            egui::ComboBox::from_id_salt("compare")
                .selected_text(c.compare.name())
                .show_ui(ui, |ui| {
                    for v in Compare::ALL {
                        ui.selectable_value(&mut c.compare, v, v.name())
                            .on_hover_text(compare_about(v));
                    }
                });
            ui.end_row();
            ui.label("render scale");
            ui.add(Slider::new(&mut c.render_scale, 0.25..=MAX_RENDER_SCALE))
                .on_hover_text(
                    "Render at a fraction of the view's pixels (faster on a CPU), or above 1 \
                     supersampled: 2 averages 2x2 samples per pixel",
                );
            ui.end_row();
        });
        if c.compare != Compare::Off {
            ui.add(
                Slider::new(&mut c.display.difference_scale, 0.001..=1.0)
                    .logarithmic(true)
                    .text("full colour at"),
            );
            super::legend::difference(ui, c.display.difference_scale);
        } else if c.display.mode == DisplayMode::TauHeatMap {
            ui.add(
                Slider::new(&mut c.display.tau_max, 0.01..=100.0)
                    .logarithmic(true)
                    .text("τ at the top"),
            );
            super::legend::tau(ui, c.display.tau_max);
        }
        if c.compare == Compare::Reference {
            ui.add(Slider::new(&mut c.reference_size, 16..=512).text("reference px (long side)"));
            ui.add(
                Slider::new(&mut c.reference_taps, 16..=4096)
                    .logarithmic(true)
                    .text("reference taps"),
            );
            let running = matches!(input.reference, ReferenceStatus::Running(_));
            ui.horizontal_wrapped(|ui| {
                if ui
                    .add_enabled(!running, egui::Button::new("Compute reference (CPU)"))
                    .clicked()
                {
                    actions.compute_reference = true;
                }
                match &input.reference {
                    ReferenceStatus::None => {
                        ui.label("none yet");
                    }
                    ReferenceStatus::Running(t) => {
                        ui.spinner();
                        ui.label(format!("{:.1} s", t.as_secs_f32()));
                    }
                    ReferenceStatus::Ready {
                        stale,
                        elapsed,
                        size,
                    } => {
                        let text = format!(
                            "{}×{} in {:.1} s{}",
                            size.0,
                            size.1,
                            elapsed.as_secs_f32(),
                            if *stale { " — stale" } else { "" }
                        );
                        if *stale {
                            ui.colored_label(ui.visuals().warn_fg_color, text)
                                .on_hover_text("settings changed since; compute again");
                        } else {
                            ui.label(text);
                        }
                    }
                }
            });
        }
        ui.horizontal(|ui| {
            if ui.button("Reset camera (R)").clicked() {
                actions.reset_camera = true;
            }
            ui.checkbox(&mut c.continuous, "render every frame");
        });
        ui.checkbox(&mut c.timed, "time each pass (waits for the GPU)");
        ui.small("drag: orbit · scroll: zoom · R: reset");
    });
}

/// What a debug view shows (hover text).
fn view_about(v: DisplayMode) -> &'static str {
    match v {
        DisplayMode::Radiance => "tone-mapped radiance",
        DisplayMode::IrradianceMap => "the light pass's irradiance map (light view)",
        DisplayMode::Vnm => "the Voxel Number Map in false colour (light view)",
        DisplayMode::SurfaceIds => "surface ids of the visible points in false colour",
        DisplayMode::TauHeatMap => "heat map of the kernel's mean tau",
        DisplayMode::Difference => "the frame minus the comparison",
    }
}

/// What a comparison computes (hover text).
fn compare_about(v: Compare) -> &'static str {
    match v {
        Compare::Off => "no difference view",
        Compare::Raymarch => "the same frame with raymarch on the GPU",
        Compare::Reference => "the converged CPU reference, at low resolution",
    }
}

fn capture_section(ui: &mut Ui, input: &PanelInput<'_>, actions: &mut PanelActions) {
    section(ui, "Screenshot", |ui| {
        ui.horizontal(|ui| {
            actions.shot_window = ui.button("Save window").clicked();
            actions.shot_view = ui.button("Save view").clicked();
        });
        if let Some(msg) = input.last_shot {
            ui.small(msg);
        }
    });
}

fn stats_section(ui: &mut Ui, input: &PanelInput<'_>) {
    section(ui, "Stats", |ui| {
        let st = input.stats;
        egui::Grid::new("stats")
            .num_columns(2)
            .striped(true)
            .show(ui, |ui| {
                ui.label("frames per second");
                ui.label(format!("{:.1}", st.fps()));
                ui.end_row();
                ui.label("frame (CPU side)");
                ui.label(format!("{:.2} ms", st.frame_ms));
                ui.end_row();
                for (name, ms) in &st.passes_ms {
                    ui.label(format!("pass {name}"));
                    if *name == "light" && st.light_reused {
                        ui.label(format!("{ms:.2} ms, reused")).on_hover_text(
                            "the light has not changed: the last light maps are reused",
                        );
                    } else {
                        ui.label(format!("{ms:.2} ms"));
                    }
                    ui.end_row();
                }
                ui.label("frame size");
                ui.label(format!("{}×{} px", input.frame_size.0, input.frame_size.1));
                ui.end_row();
                let mib = |b: u64| b as f64 / (1024.0 * 1024.0);
                ui.label("GPU memory");
                ui.label(format!("{:.2} MiB", mib(st.gpu_bytes)))
                    .on_hover_text(
                        "bake, uniforms and render targets (vnm render --stats lists them)",
                    );
                ui.end_row();
                ui.label("tau table");
                let built = match st.tau_table_build_ms {
                    Some(ms) => format!("{:.2} MiB, built in {ms:.1} ms", mib(st.tau_table_bytes)),
                    None => format!("{:.2} MiB", mib(st.tau_table_bytes)),
                };
                if st.tau_table_building {
                    ui.label(format!("{built}; rebuilding for the new light"))
                        .on_hover_text(
                            "meanwhile the latest table is used, and taps it lacks take the \
                             label ray-march",
                        );
                } else {
                    ui.label(built);
                }
                ui.end_row();
                if let Some(s) = input.scene {
                    let b = BakeStats::of(&s.bake, 0.0);
                    let bits = lut_bits(&s.bake);
                    ui.label("surface voxels S");
                    ui.label(format!("{}", b.surface_voxels));
                    ui.end_row();
                    ui.label("LUT");
                    ui.label(format!(
                        "{:.2} MiB, {} × {bits} bit",
                        b.lut_mib(),
                        b.channels
                    ))
                    .on_hover_text(format!(
                        "{} channel(s) of {bits} bits, split across {} storage binding(s)",
                        b.channels, s.lut_bindings
                    ));
                    ui.end_row();
                    ui.label("grid");
                    ui.label(format!(
                        "{}×{}×{}, {:.2e}",
                        b.dims[0], b.dims[1], b.dims[2], s.bake.grid.voxel_size
                    ));
                    ui.end_row();
                    ui.label("loaded in");
                    ui.label(format!("{:.2} s", s.load_time.as_secs_f32()));
                    ui.end_row();
                }
            });
        ui.add(egui::Label::new(format!("adapter: {}", input.adapter)).wrap());
        if st.passes_ms.is_empty() {
            ui.small("pass times appear when \"time each pass\" is on");
        }
    });
}
