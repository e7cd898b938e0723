//! The side panel: scene loading, one section per non-void medium, light, method, view and debug
//! views, screenshots and statistics. It edits [`Controls`] and returns what the user asked for.
//! Each section is drawn by the module of its kind: [`scene`] (scene, media, light,
//! environment), [`render`] (method, view) and [`status`] (screenshot, stats).

mod io;
mod render;
mod scene;
mod status;
mod widgets;

use egui::Ui;

pub(crate) use io::{PanelActions, PanelInput, ReferenceStatus, SceneInfo};
use render::{method_section, view_section};
use scene::{light_section, media_section, objects_section, scene_section};
use status::{capture_section, stats_section};

use super::controls::Controls;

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
        .auto_shrink([true, false])
        .show(ui, |ui| {
            ui.heading("vnm");
            scene_section(ui, path_text, bake_res, input, &mut actions);
            match controls {
                Some(c) => {
                    if let Some(scene) = input.scene {
                        objects_section(ui, scene, c);
                    }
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
