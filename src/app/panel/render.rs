//! The sections of how it is rendered: the method and the view (display, comparison, debug
//! views, the CPU reference, the camera).

use egui::{Slider, Ui};
use vnm_render::{DisplayMode, Lookup, Method};

use super::io::{PanelActions, PanelInput, ReferenceStatus};
use super::widgets::section;
use crate::app::controls::{debug_views, Compare, Controls, MAX_RENDER_SCALE};
use crate::app::legend;
use crate::method::RenderMethod;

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

pub(super) fn method_section(ui: &mut Ui, c: &mut Controls, input: &PanelInput<'_>) {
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

pub(super) fn view_section(
    ui: &mut Ui,
    c: &mut Controls,
    input: &PanelInput<'_>,
    actions: &mut PanelActions,
) {
    section(ui, "View", |ui| {
        egui::Grid::new("view").num_columns(2).show(ui, |ui| {
            if !c.scene_cameras.is_empty() {
                ui.label("camera");
                let chosen = c
                    .camera_choice
                    .and_then(|i| c.scene_cameras.get(i))
                    .map_or("orbit", |(name, _)| name.as_str())
                    .to_owned();
                egui::ComboBox::from_id_salt("camera")
                    .selected_text(chosen)
                    .show_ui(ui, |ui| {
                        ui.selectable_value(&mut c.camera_choice, None, "orbit");
                        for (i, (name, _)) in c.scene_cameras.iter().enumerate() {
                            ui.selectable_value(&mut c.camera_choice, Some(i), name);
                        }
                    })
                    .response
                    .on_hover_text("orbit: drag to turn; or look through a scene file's camera");
                ui.end_row();
            }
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
                    for t in vnm_render::model::tonemap::ToneMap::ALL {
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
            legend::difference(ui, c.display.difference_scale);
        } else if c.display.mode == DisplayMode::TauHeatMap {
            ui.add(
                Slider::new(&mut c.display.tau_max, 0.01..=100.0)
                    .logarithmic(true)
                    .text("τ at the top"),
            );
            legend::tau(ui, c.display.tau_max);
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
        ui.checkbox(&mut c.progressive, "progressive")
            .on_hover_text(
                "while the camera, the light or a slider moves: a preview at half the width and \
             height, at most 5 taps and the nearest lookup; the full-quality frame once still",
            );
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
