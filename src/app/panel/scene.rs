//! The sections of what is rendered: the scene, its media, the light and the environment.

use std::path::PathBuf;

use egui::{RichText, Slider, Ui};

use super::io::{PanelActions, PanelInput};
use super::widgets::{file_name, section};
use crate::app::controls::{Controls, MAX_DENSITY};

pub(super) fn scene_section(
    ui: &mut Ui,
    path_text: &mut String,
    bake_res: &mut u32,
    input: &PanelInput<'_>,
    actions: &mut PanelActions,
) {
    section(ui, "Scene", |ui| {
        button_row(ui, |ui| {
            let open = ui.button("Open").clicked();
            let edit = ui.add(
                egui::TextEdit::singleline(path_text)
                    .hint_text(".glb .gltf .obj .toml .vnm")
                    .desired_width(f32::INFINITY),
            );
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
            ui.label(if s.bake.is_empty() {
                format!("{} (opaque surfaces only)", file_name(&s.path))
            } else {
                format!(
                    "{} ({} voxels, {})",
                    file_name(&s.path),
                    s.bake.res,
                    s.bake.method
                )
            });
        }
    });
}

/// The scene's objects: the translucent one (its grid and media) and the opaque surfaces, each
/// with its translation (moved without a re-bake).
pub(super) fn objects_section(ui: &mut Ui, s: &super::io::SceneInfo, c: &mut Controls) {
    let [x, y, z] = s.bake.grid.dims;
    section(ui, "Objects", |ui| {
        for (i, p) in c.placements.iter_mut().enumerate() {
            ui.push_id(i, |ui| {
                let detail = if p.translucent {
                    format!(
                        "translucent: {} media, {x}x{y}x{z} voxels of {:.3}",
                        s.bake.media.len(),
                        s.bake.grid.voxel_size
                    )
                } else {
                    let triangles = s.opaque.get(i - 1).map_or(0, |o| o.1);
                    format!("opaque: {triangles} triangles")
                };
                ui.label(RichText::new(&p.name).strong())
                    .on_hover_text(detail);
                ui.horizontal(|ui| {
                    ui.label("move");
                    for v in &mut p.offset {
                        ui.add(egui::DragValue::new(v).speed(0.01).max_decimals(3));
                    }
                })
                .response
                .on_hover_text("Translation, scene units (no re-bake)");
                ui.horizontal(|ui| {
                    ui.label("turn");
                    for d in &mut p.turn {
                        ui.add(
                            egui::DragValue::new(d)
                                .speed(1.0)
                                .suffix("°")
                                .max_decimals(1),
                        );
                    }
                })
                .response
                .on_hover_text(
                    "Degrees about x, then y (the vertical), then z, about its centre (no re-bake)",
                );
            });
        }
    });
}

pub(super) fn media_section(ui: &mut Ui, c: &mut Controls) {
    section(ui, "Media", |ui| {
        if c.media.is_empty() {
            ui.label("This scene has no translucent medium.");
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
                    ui.label("scatter");
                    ui.add(Slider::new(&mut m.scatter, 0.0..=1.0))
                        .on_hover_text(
                        "how light leaves it: 1 diffuses it (jelly, wax; the VNM term), 0 lets \
                         you see through (glass, water; refracted at every interface)",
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

pub(super) fn light_section(ui: &mut Ui, c: &mut Controls) {
    section(ui, "Light", |ui| {
        egui::Grid::new("light").num_columns(2).show(ui, |ui| {
            use crate::app::controls::LampKind;
            ui.label("type");
            ui.horizontal(|ui| {
                for kind in LampKind::ALL {
                    ui.selectable_value(&mut c.lamp.kind, kind, kind.name());
                }
            });
            ui.end_row();
            if c.lamp.kind == LampKind::Directional {
                ui.label("azimuth");
                ui.add(Slider::new(&mut c.light.azimuth_deg, 0.0..=360.0).suffix("°"));
                ui.end_row();
                ui.label("elevation");
                ui.add(Slider::new(&mut c.light.elevation_deg, -90.0..=90.0).suffix("°"));
                ui.end_row();
            } else {
                ui.label("position");
                ui.horizontal(|ui| {
                    // Dragging moves the light by a hundredth of its distance from the origin
                    // per point, so small and large scenes drag alike.
                    let speed = 0.01 * glam::Vec3::from(c.lamp.position).length().max(1e-3);
                    for v in c.lamp.position.iter_mut() {
                        ui.add(egui::DragValue::new(v).speed(speed));
                    }
                })
                .response
                .on_hover_text("scene units; drag to move the light");
                ui.end_row();
            }
            if c.lamp.kind == LampKind::Spot {
                ui.label("cone");
                ui.horizontal(|ui| {
                    let [inner, outer] = &mut c.lamp.cone_deg;
                    ui.add(Slider::new(outer, 1.0..=90.0).suffix("° outer"));
                    *inner = inner.min(*outer);
                    ui.add(Slider::new(inner, 0.0..=*outer).suffix("° inner"));
                });
                ui.end_row();
            }
            let (what, hint) = match c.lamp.kind {
                LampKind::Directional => {
                    ("irradiance", "E (π lights a white diffuser to radiance 1)")
                }
                _ => (
                    "intensity",
                    "I: the irradiance at unit distance is I, at d it is I/d²",
                ),
            };
            ui.label(what);
            ui.add(
                Slider::new(&mut c.light_intensity, 0.0..=100.0)
                    .logarithmic(true)
                    .smallest_positive(0.0001),
            )
            .on_hover_text(hint);
            ui.end_row();
            ui.label("colour");
            ui.color_edit_button_rgb(&mut c.light_colour);
            ui.end_row();
            ui.label("reflection");
            ui.checkbox(&mut c.reflect, "surface highlight")
                .on_hover_text("the light reflected by the surface (GGX, Fresnel 1 - Ft)");
            ui.end_row();
            ui.label("see through");
            ui.checkbox(&mut c.see_through, "refracted view")
                .on_hover_text(
                    "the camera's rays refracted through the media whose scatter is below 1",
                );
            ui.end_row();
        });
        other_lights(ui, c);
    });
    environment_section(ui, c);
}

/// The frame's other lights: each to edit in the rows above (swapped with the one there) or to
/// remove, and a button keeping a copy of the edited one.
fn other_lights(ui: &mut Ui, c: &mut Controls) {
    let (mut edit, mut remove) = (None, None);
    for (i, (light, strength)) in c.other_lights.iter().enumerate() {
        ui.horizontal(|ui| {
            let at = match light.position() {
                Some(p) => format!("at ({:.2}, {:.2}, {:.2})", p.x, p.y, p.z),
                None => "parallel".to_string(),
            };
            ui.label(format!(
                "{} {at}, {:.3}",
                light.type_name(),
                strength[0].max(strength[1]).max(strength[2])
            ));
            if ui
                .small_button("edit")
                .on_hover_text("edit it in the rows above")
                .clicked()
            {
                edit = Some(i);
            }
            if ui.small_button("×").on_hover_text("remove it").clicked() {
                remove = Some(i);
            }
        });
    }
    if let Some(i) = edit {
        c.edit_light(i);
    }
    if let Some(i) = remove {
        c.remove_light(i);
    }
    let room = 1 + c.other_lights.len() < vnm_render::MAX_LIGHTS;
    if ui
        .add_enabled(room, egui::Button::new("Add a light"))
        .on_hover_text("keep the light above and edit a copy of it (each light costs a gather)")
        .clicked()
    {
        c.keep_light();
    }
}

fn environment_section(ui: &mut Ui, c: &mut Controls) {
    section(ui, "Environment", |ui| {
        button_row(ui, |ui| {
            if ui
                .button("Studio")
                .on_hover_text("the built-in procedural studio")
                .clicked()
            {
                c.env_file = None;
                c.env_text.clear();
            }
            let open = ui
                .button("Open")
                .on_hover_text("load this equirectangular HDR environment")
                .clicked();
            let edit = ui.add(
                egui::TextEdit::singleline(&mut c.env_text)
                    .hint_text(".hdr .exr (empty: studio)")
                    .desired_width(f32::INFINITY),
            );
            let enter = edit.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
            if open || enter {
                let text = c.env_text.trim();
                c.env_file = (!text.is_empty()).then(|| PathBuf::from(text));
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

/// A row laid out right to left, one widget high: its buttons first, then a text edit of
/// `desired_width(f32::INFINITY)` in the rest. (A text edit's frame lies outside its desired
/// width, so a width computed from the row widened the resizable panel every frame.)
fn button_row(ui: &mut Ui, add: impl FnOnce(&mut Ui)) {
    let size = egui::vec2(ui.available_width(), ui.spacing().interact_size.y);
    ui.allocate_ui_with_layout(size, egui::Layout::right_to_left(egui::Align::Center), add);
}
