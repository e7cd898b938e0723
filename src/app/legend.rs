//! Colour-scale legends of the tau heat map and the difference view, drawn with the CPU twins of
//! the display shader's colour maps so that they match the image.

use egui::{Color32, Rect, Sense, Ui, Vec2};

/// Segments of a legend bar.
const STEPS: usize = 48;

fn to_colour(c: [f32; 3]) -> Color32 {
    let b = c.map(|v| (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8);
    Color32::from_rgb(b[0], b[1], b[2])
}

/// A bar from `colour(0)` to `colour(1)` with labels under both ends and the middle.
fn bar(ui: &mut Ui, colour: impl Fn(f32) -> [f32; 3], labels: [String; 3]) {
    let width = ui.available_width().min(260.0);
    let (rect, _) = ui.allocate_exact_size(Vec2::new(width, 14.0), Sense::hover());
    let painter = ui.painter_at(rect);
    for i in 0..STEPS {
        let t0 = i as f32 / STEPS as f32;
        let t1 = (i + 1) as f32 / STEPS as f32;
        let r = Rect::from_min_max(
            egui::pos2(rect.left() + t0 * width, rect.top()),
            egui::pos2(rect.left() + t1 * width + 0.5, rect.bottom()),
        );
        painter.rect_filled(r, 0.0, to_colour(colour((t0 + t1) * 0.5)));
    }
    ui.horizontal(|ui| {
        ui.set_width(width);
        let [a, b, c] = labels;
        ui.small(a);
        ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
            ui.small(c);
            ui.centered_and_justified(|ui| {
                ui.small(b);
            });
        });
    });
}

/// The heat-map legend: mean tau from 0 to `tau_max`.
pub(crate) fn tau(ui: &mut Ui, tau_max: f32) {
    bar(
        ui,
        vnm_render::model::display::heat_colour,
        [
            "τ 0".to_string(),
            format!("{:.3}", tau_max * 0.5),
            format!("{tau_max:.3}"),
        ],
    );
    ui.small("grey: no tap reached a lit surface");
}

/// The difference legend: exposed luminance of the method minus the comparison's.
pub(crate) fn difference(ui: &mut Ui, scale: f32) {
    bar(
        ui,
        |t| vnm_render::model::display::diverging_colour(t * 2.0 - 1.0),
        [
            format!("−{scale:.3}"),
            "0".to_string(),
            format!("+{scale:.3}"),
        ],
    );
    ui.small("blue: darker than the comparison, red: brighter; black: coverage differs");
}
