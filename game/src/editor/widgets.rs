//! The labelled widgets every editor panel builds from (a number, three numbers, a
//! slider), each named for screen readers and tests, and `commit`, which turns an edited
//! entity description into one undoable edit. Input: the value or description being
//! edited; output: the widget drawn, the edit made. Below the inspector, the fields
//! sections, the camera paths and the side panels, which all use them.

use super::document::Field;
use super::state::Editor;
use engine::scene::EntityDesc;

/// A labelled number; `name` names it for screen readers and tests.
pub(super) fn number(ui: &mut egui::Ui, name: &str, value: &mut f32, speed: f64, range: std::ops::RangeInclusive<f32>) {
    ui.horizontal(|ui| {
        let label = ui.label(name);
        ui.add(egui::DragValue::new(value).speed(speed).range(range).max_decimals(3))
            .labelled_by(label.id);
    });
}

/// Three numbers in a row, named "`name` x", "`name` y", "`name` z".
pub(super) fn vec3(ui: &mut egui::Ui, name: &str, v: &mut [f32; 3], speed: f64) {
    ui.horizontal(|ui| {
        ui.label(name);
        for (c, axis) in v.iter_mut().zip(["x", "y", "z"]) {
            ui.add(
                egui::DragValue::new(c)
                    .speed(speed)
                    .max_decimals(3)
                    .prefix(format!("{axis} ")),
            )
            .accessible_name(format!("{name} {axis}"));
        }
    });
}

/// A labelled slider; true when the user changed it (a slider clamps what it shows, so
/// only a change by the user may write back).
pub(super) fn slider(ui: &mut egui::Ui, name: &str, value: &mut f32, range: std::ops::RangeInclusive<f32>) -> bool {
    ui.horizontal(|ui| {
        let label = ui.label(name);
        ui.add(egui::Slider::new(value, range)).labelled_by(label.id).changed()
    })
    .inner
}

/// Makes `desc` entity `index`'s new description, one undoable edit named by `field`,
/// when it differs from the document's.
pub(super) fn commit(ed: &mut Editor, index: usize, field: Field, desc: &EntityDesc) {
    if *desc != ed.doc.file.entities[index] {
        ed.edit_entity(index, field, desc.clone());
    }
}
