//! The sections of what came out: screenshots and the statistics of the frame and the bake.

use egui::Ui;

use super::io::{PanelActions, PanelInput};
use super::widgets::section;
use crate::bake_stats::{lut_bits, BakeStats};

pub(super) fn capture_section(ui: &mut Ui, input: &PanelInput<'_>, actions: &mut PanelActions) {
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

pub(super) fn stats_section(ui: &mut Ui, input: &PanelInput<'_>) {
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
                if let Some((state, preview)) = input.frame_state {
                    ui.label("frame");
                    match preview {
                        Some((w, h)) => ui.label(format!("{} {w}×{h} px", state.label())),
                        None => ui.label(state.label()),
                    }
                    .on_hover_text(
                        "progressive frames: a cheap preview while anything moves, the \
                         full-quality frame (what vnm render gives) once still",
                    );
                    ui.end_row();
                }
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
                             ray-march",
                        );
                } else {
                    ui.label(built);
                }
                ui.end_row();
                if st.cell_table_building || st.cell_table_build_ms.is_some() {
                    ui.label("cell table");
                    let built = st
                        .cell_table_build_ms
                        .map_or(String::new(), |ms| format!("built in {ms:.1} ms"));
                    if st.cell_table_building {
                        ui.label(format!("{built}; rebuilding for the new light"))
                            .on_hover_text("meanwhile the frame takes the smooth lookup");
                    } else {
                        ui.label(built);
                    }
                    ui.end_row();
                }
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
        if let Some(note) = input.scene.and_then(|s| s.note.as_deref()) {
            ui.add(egui::Label::new(note).wrap());
        }
        ui.add(egui::Label::new(format!("adapter: {}", input.adapter)).wrap());
        if st.passes_ms.is_empty() {
            ui.small("pass times appear when \"time each pass\" is on");
        }
    });
}
