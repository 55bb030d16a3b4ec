//! The inspector's sections for the rest of an entity: its place in the hierarchy
//! (parent), what it is to the bakes (shadow role, pinned probe), its motion (spin, bob,
//! a waypoint loop) and gameplay (collectible). Each part is switched on with a checkbox
//! (with defaults a designer then tunes) and edited in place; each change is one
//! undoable edit of the document, as in the other sections.

use super::document::Field;
use super::state::Editor;
use super::widgets::{commit, number, vec3};
use engine::components::{Bob, Collectible, Mobility, PathFollow, ShadowRole, Spin};
use engine::scene::EntityDesc;

/// The parent, shadow role and pinned probe of entity `index`.
pub fn relations_section(ui: &mut egui::Ui, ed: &mut Editor, index: usize) {
    let mut desc = ed.doc.file.entities[index].clone();
    let own = desc.name.clone();
    // An entity cannot be its own ancestor: leave out itself and what hangs under it.
    let file = &ed.doc.file;
    let parent_of = |name: &str| {
        file.entities
            .iter()
            .find(|e| e.name == name)
            .and_then(|e| e.parent.clone())
    };
    let under_it = |start: &str| {
        let mut name = start.to_string();
        for _ in 0..=file.entities.len() {
            if name == own {
                return true;
            }
            match parent_of(&name) {
                Some(parent) => name = parent,
                None => return false,
            }
        }
        true // a loop of parents (the scene would not load): offer nothing in it
    };
    // A parent comes earlier in the file (the format's rule), so only those are offered.
    let parents: Vec<String> = file.entities[..index]
        .iter()
        .map(|e| e.name.clone())
        .filter(|n| !under_it(n))
        .collect();
    let probes: Vec<String> = ed
        .doc
        .file
        .entities
        .iter()
        .filter(|e| e.probe.is_some())
        .map(|e| e.name.clone())
        .collect();
    egui::CollapsingHeader::new("Hierarchy and bakes")
        .default_open(false)
        .show(ui, |ui| {
            choice(ui, "parent", &mut desc.parent, &parents);
            if desc.mobility == Mobility::Static {
                ui.horizontal(|ui| {
                    ui.label("shadow role");
                    ui.radio_value(&mut desc.shadow_role, None, "default (boundary)");
                    ui.radio_value(&mut desc.shadow_role, Some(ShadowRole::Boundary), "boundary");
                    ui.radio_value(&mut desc.shadow_role, Some(ShadowRole::Interior), "interior");
                });
            }
            if desc.mesh.is_some() {
                choice(ui, "pinned probe", &mut desc.probe_pin, &probes);
            }
        });
    commit(ed, index, Field::Relations, &desc);
}

/// A name among `names`, or none, as a combo box called `label`.
fn choice(ui: &mut egui::Ui, label: &str, value: &mut Option<String>, names: &[String]) {
    egui::ComboBox::from_label(label)
        .selected_text(value.clone().unwrap_or_else(|| "none".into()))
        .show_ui(ui, |ui| {
            ui.selectable_value(value, None, "none");
            for name in names {
                ui.selectable_value(value, Some(name.clone()), name);
            }
        });
}

/// The spin, bob, waypoint loop and collectible of entity `index`.
pub fn motion_section(ui: &mut egui::Ui, ed: &mut Editor, index: usize) {
    let mut desc = ed.doc.file.entities[index].clone();
    egui::CollapsingHeader::new("Motion and gameplay")
        .default_open(false)
        .show(ui, |ui| motion_fields(ui, &mut desc));
    commit(ed, index, Field::Motion, &desc);
}

fn motion_fields(ui: &mut egui::Ui, desc: &mut EntityDesc) {
    let position = desc.transform.translation;
    let mut on = desc.spin.is_some();
    ui.checkbox(&mut on, "spins");
    toggle(&mut desc.spin, on, || Spin {
        axis: [0.0, 1.0, 0.0],
        deg_per_second: 30.0,
    });
    if let Some(spin) = desc.spin.as_mut() {
        vec3(ui, "spin axis", &mut spin.axis, 0.05);
        number(
            ui,
            "degrees per second",
            &mut spin.deg_per_second,
            1.0,
            -3600.0..=3600.0,
        );
    }
    let mut on = desc.bob.is_some();
    ui.checkbox(&mut on, "bobs");
    toggle(&mut desc.bob, on, || Bob {
        height: 0.1,
        period_s: 2.0,
        phase_s: 0.0,
        applied: 0.0,
    });
    if let Some(bob) = desc.bob.as_mut() {
        number(ui, "bob height", &mut bob.height, 0.01, 0.0..=100.0);
        number(ui, "bob period", &mut bob.period_s, 0.05, 0.01..=3600.0);
        number(ui, "bob phase", &mut bob.phase_s, 0.05, 0.0..=3600.0);
    }
    let mut on = desc.path.is_some();
    ui.checkbox(&mut on, "follows a loop of waypoints");
    toggle(&mut desc.path, on, || PathFollow {
        points: vec![position, [position[0] + 2.0, position[1], position[2]]],
        speed: 1.0,
        travelled: 0.0,
    });
    if let Some(path) = desc.path.as_mut() {
        number(ui, "loop speed", &mut path.speed, 0.05, 0.0..=1000.0);
        let mut remove = None;
        for (k, point) in path.points.iter_mut().enumerate() {
            ui.horizontal(|ui| {
                vec3(ui, &format!("waypoint {k}"), point, 0.05);
                if ui.small_button(format!("Delete waypoint {k}")).clicked() {
                    remove = Some(k);
                }
            });
        }
        if let Some(k) = remove.filter(|_| path.points.len() > 2) {
            path.points.remove(k);
        }
        if ui.button("Add waypoint").clicked() {
            let last = *path.points.last().expect("a loop has points");
            path.points.push([last[0] + 1.0, last[1], last[2]]);
        }
    }
    let mut on = desc.collectible.is_some();
    ui.checkbox(&mut on, "collectible");
    toggle(&mut desc.collectible, on, || Collectible { radius: 1.0 });
    if let Some(c) = desc.collectible.as_mut() {
        number(ui, "pick-up radius", &mut c.radius, 0.05, 0.01..=100.0);
    }
}

/// Adds the part (with its defaults) when switched on, removes it when off.
fn toggle<T>(part: &mut Option<T>, on: bool, default: impl FnOnce() -> T) {
    match (on, part.is_some()) {
        (true, false) => *part = Some(default()),
        (false, true) => *part = None,
        _ => {}
    }
}
