//! The Camera paths panel: the scene's scripted camera paths (what `game play --path`
//! and the checks look along). A path is picked by name; its keys are edited (time,
//! position, look-at point), added at the viewport camera or moved to it, deleted; its
//! time is scrubbed, which puts the viewport camera where the path is then; events
//! (a switch put in a state at a time) are added at the scrubbed time and edited. A new
//! path starts from the viewport camera. Every change is one undoable edit of the
//! document.

use super::document::EditGroup;
use super::state::Editor;
use super::viewport::Viewport;
use engine::camera_path::{CameraKey, CameraPath, PathEvent};
use engine::glam::Vec3;

/// Seconds between a new key and the path's last one.
const KEY_SPACING_S: f32 = 2.0;
/// A new key looks at the point this far ahead of the viewport camera.
const LOOK_AHEAD_M: f32 = 5.0;

/// The viewport camera as a path key at `time`.
fn key_at_view(viewport: &Viewport, time: f32) -> Option<CameraKey> {
    let view = viewport.view.as_ref()?;
    let camera = view.view.inverse();
    let position = camera.transform_point3(Vec3::ZERO);
    let forward = camera.transform_vector3(Vec3::NEG_Z).normalize_or_zero();
    Some(CameraKey {
        time,
        position: position.to_array(),
        look_at: (position + forward * LOOK_AHEAD_M).to_array(),
    })
}

fn edit_paths(ed: &mut Editor, change: impl FnOnce(&mut Vec<CameraPath>)) {
    ed.doc.edit(EditGroup::CameraPaths, |f| change(&mut f.camera_paths));
}

pub fn camera_paths_panel(ui: &mut egui::Ui, ed: &mut Editor, viewport: &mut Viewport) {
    egui::CollapsingHeader::new("Camera paths")
        .default_open(false)
        .show(ui, |ui| {
            let names: Vec<String> = ed.doc.file.camera_paths.iter().map(|p| p.name.clone()).collect();
            ui.horizontal_wrapped(|ui| {
                for name in &names {
                    ui.radio_value(&mut ed.path_selected, Some(name.clone()), format!("path {name}"));
                }
                let can_add = viewport.view.is_some();
                if ui
                    .add_enabled(can_add, egui::Button::new("New path from the view"))
                    .clicked()
                {
                    if let (Some(a), Some(mut b)) = (key_at_view(viewport, 0.0), key_at_view(viewport, KEY_SPACING_S)) {
                        // The second key a metre on, so the path moves.
                        let forward = Vec3::from(a.look_at) - Vec3::from(a.position);
                        let step = forward.normalize_or_zero();
                        b.position = (Vec3::from(b.position) + step).to_array();
                        b.look_at = (Vec3::from(b.look_at) + step).to_array();
                        let name = (1..)
                            .map(|k| format!("path_{k}"))
                            .find(|n| !names.contains(n))
                            .expect("unbounded");
                        ed.doc.seal();
                        edit_paths(ed, |paths| {
                            paths.push(CameraPath {
                                name: name.clone(),
                                keys: vec![a, b],
                                events: Vec::new(),
                            })
                        });
                        ed.doc.seal();
                        ed.path_selected = Some(name);
                    }
                }
            });
            let Some(index) = ed
                .path_selected
                .as_ref()
                .and_then(|n| ed.doc.file.camera_paths.iter().position(|p| p.name == *n))
            else {
                return;
            };
            let mut path = ed.doc.file.camera_paths[index].clone();
            let duration = path.duration();
            // Scrubbing: the viewport camera goes where the path is.
            ui.horizontal(|ui| {
                let label = ui.label("time");
                let before = ed.path_time;
                ui.add(egui::Slider::new(&mut ed.path_time, 0.0..=duration.max(0.01)).suffix(" s"))
                    .labelled_by(label.id);
                if ed.path_time != before && path.problem().is_none() {
                    viewport.camera_request = Some(path.sample(ed.path_time));
                }
            });
            let mut remove = None;
            let mut to_view = None;
            for (k, key) in path.keys.iter_mut().enumerate() {
                ui.group(|ui| {
                    ui.horizontal(|ui| {
                        let label = ui.label(format!("key {k}"));
                        ui.add(egui::DragValue::new(&mut key.time).speed(0.05).suffix(" s"))
                            .labelled_by(label.id);
                        if ui.button(format!("Key {k} to the view")).clicked() {
                            to_view = Some(k);
                        }
                        if ui.button(format!("Go to key {k}")).clicked() {
                            viewport.camera_request = Some(engine::components::Transform::looking_at(
                                key.position.into(),
                                key.look_at.into(),
                                Vec3::Y,
                            ));
                        }
                        if ui.button(format!("Delete key {k}")).clicked() {
                            remove = Some(k);
                        }
                    });
                    super::widgets::vec3(ui, &format!("key {k} position"), &mut key.position, 0.05);
                    super::widgets::vec3(ui, &format!("key {k} looks at"), &mut key.look_at, 0.05);
                });
            }
            if let Some(k) = to_view {
                if let Some(moved) = key_at_view(viewport, path.keys[k].time) {
                    path.keys[k] = moved;
                }
            }
            if let Some(k) = remove {
                path.keys.remove(k);
            }
            if ui
                .add_enabled(viewport.view.is_some(), egui::Button::new("Add key at the view"))
                .clicked()
            {
                if let Some(key) = key_at_view(viewport, duration + KEY_SPACING_S) {
                    path.keys.push(key);
                }
            }
            // Events: a switch put in a state at a time.
            let switches: Vec<(String, Vec<String>)> = ed
                .doc
                .file
                .entities
                .iter()
                .filter_map(|e| {
                    Some((
                        e.name.clone(),
                        e.switch.as_ref()?.states.iter().map(|s| s.name.clone()).collect(),
                    ))
                })
                .collect();
            let mut remove_event = None;
            for (k, event) in path.events.iter_mut().enumerate() {
                ui.horizontal_wrapped(|ui| {
                    let label = ui.label(format!("event {k} at"));
                    ui.add(egui::DragValue::new(&mut event.time).speed(0.05).suffix(" s"))
                        .labelled_by(label.id);
                    for (name, states) in &switches {
                        if ui
                            .radio(event.switch == *name, format!("event {k} switches {name}"))
                            .clicked()
                            && event.switch != *name
                        {
                            event.switch = name.clone();
                            event.state = states.last().cloned().unwrap_or_default();
                        }
                    }
                    ui.label("to");
                    if let Some((_, states)) = switches.iter().find(|(n, _)| *n == event.switch) {
                        for state in states {
                            ui.radio_value(&mut event.state, state.clone(), format!("event {k} {state}"));
                        }
                    }
                    if ui.button(format!("Delete event {k}")).clicked() {
                        remove_event = Some(k);
                    }
                });
            }
            if let Some(k) = remove_event {
                path.events.remove(k);
            }
            if let Some((switch, states)) = switches.first() {
                if ui
                    .button(format!("Add event at {:.2} s", ed.path_time))
                    .on_hover_text("puts a switch in a state at the scrubbed time")
                    .clicked()
                {
                    path.events.push(PathEvent {
                        time: ed.path_time,
                        switch: switch.clone(),
                        state: states.last().cloned().unwrap_or_default(),
                    });
                    path.events.sort_by(|a, b| a.time.total_cmp(&b.time));
                }
            }
            if path != ed.doc.file.camera_paths[index] {
                edit_paths(ed, |paths| paths[index] = path);
            }
        });
}
