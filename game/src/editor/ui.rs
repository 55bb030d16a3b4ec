//! The editor's egui panels around the 3D view: a menu bar (save, undo/redo, add,
//! duplicate, delete, re-bake with progress), the outliner (every entity by name, with
//! its mobility and components), the right-hand column (the inspector, `inspector.rs`;
//! render settings, debug views and checks, `side_panels.rs`; camera paths, `paths.rs`),
//! and a status bar (build errors, stale bakes), with the viewport (`viewport.rs`) in the
//! middle.
//!
//! Everything here edits `Editor` (the document, through undoable edits); the window
//! loop (`mod.rs`) renders the viewport and runs bakes. Every input widget has an
//! accessible name, so kittest tests drive the panels by name.

use super::create::{Gaze, NewObject};
use super::handles::Tool;
use super::inspector::inspector;
use super::paths::camera_paths_panel;
use super::side_panels::{checks_panel, debug_views, render_settings};
use super::state::Editor;
use super::viewport::{viewport_ui, Viewport};
use engine::components::Mobility;
use engine::scene::EntityDesc;

/// The whole editor UI for one frame.
pub fn editor_ui(ui: &mut egui::Ui, ed: &mut Editor, viewport: &mut Viewport) {
    shortcuts(ui, ed, viewport);
    egui::Panel::top("menu").show(ui, |ui| menu_bar(ui, ed, viewport));
    egui::Panel::bottom("status").show(ui, |ui| status_bar(ui, ed));
    egui::Panel::left("outliner")
        .resizable(true)
        .default_size(230.0)
        .show(ui, |ui| outliner(ui, ed));
    egui::Panel::right("inspector")
        .resizable(true)
        .default_size(320.0)
        .show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| {
                inspector(ui, ed);
                ui.separator();
                render_settings(ui, ed);
                ui.separator();
                debug_views(ui, ed, viewport);
                ui.separator();
                camera_paths_panel(ui, ed, viewport);
                ui.separator();
                checks_panel(ui, ed, viewport);
            });
        });
    egui::CentralPanel::no_frame().show(ui, |ui| viewport_ui(ui, ed, viewport));
    confirm_quit(ui, ed);
    // An edit group ends when nothing is being dragged or typed into: a drag is one
    // undo step, the next change another.
    let busy = ui.ctx().egui_is_using_pointer() || ui.ctx().memory(|m| m.focused().is_some());
    if !busy && viewport.drag.is_none() {
        ed.doc.seal();
    }
    ed.sync();
}

fn shortcuts(ui: &mut egui::Ui, ed: &mut Editor, viewport: &mut Viewport) {
    use egui::{Key, KeyboardShortcut, Modifiers};
    let pressed = |ui: &mut egui::Ui, modifiers, key| {
        ui.input_mut(|i| i.consume_shortcut(&KeyboardShortcut::new(modifiers, key)))
    };
    // Redo first: Ctrl+Shift+Z also matches Ctrl+Z's shortcut otherwise.
    if pressed(ui, Modifiers::COMMAND | Modifiers::SHIFT, Key::Z) {
        ed.doc.redo();
    } else if pressed(ui, Modifiers::COMMAND, Key::Z) {
        ed.doc.undo();
    }
    if pressed(ui, Modifiers::COMMAND, Key::S) {
        save(ed);
    }
    if pressed(ui, Modifiers::COMMAND, Key::D) {
        ed.duplicate_selected();
    }
    if pressed(ui, Modifiers::COMMAND, Key::Q) {
        request_quit(ed);
    }
    // W, E, R pick the handles (W/A/S/D fly only while the right button looks).
    if !viewport.looking && !ui.ctx().egui_wants_keyboard_input() {
        for (key, tool) in [(Key::W, Tool::Move), (Key::E, Tool::Rotate), (Key::R, Tool::Scale)] {
            if pressed(ui, Modifiers::NONE, key) {
                viewport.tool = tool;
            }
        }
    }
}

fn save(ed: &mut Editor) {
    ed.status = match ed.doc.save() {
        Ok(()) => format!("saved {}", ed.doc.path.display()),
        Err(e) => format!("save failed: {e:#}"),
    };
}

/// Quit, or ask first when there are unsaved changes.
pub fn request_quit(ed: &mut Editor) {
    if ed.doc.dirty() {
        ed.confirm_quit = true;
    } else {
        ed.quit = true;
    }
}

fn confirm_quit(ui: &mut egui::Ui, ed: &mut Editor) {
    if !ed.confirm_quit {
        return;
    }
    egui::Window::new("Unsaved changes")
        .collapsible(false)
        .resizable(false)
        .anchor(egui::Align2::CENTER_CENTER, [0.0, 0.0])
        .show(ui.ctx(), |ui| {
            ui.label(format!("{} has unsaved changes.", ed.doc.path.display()));
            ui.horizontal(|ui| {
                if ui.button("Save and quit").clicked() {
                    save(ed);
                    ed.quit = !ed.doc.dirty();
                    ed.confirm_quit = false;
                }
                if ui.button("Quit without saving").clicked() {
                    ed.quit = true;
                }
                if ui.button("Cancel").clicked() {
                    ed.confirm_quit = false;
                }
            });
        });
}

fn menu_bar(ui: &mut egui::Ui, ed: &mut Editor, viewport: &mut Viewport) {
    ui.horizontal_wrapped(|ui| {
        let dirty = if ed.doc.dirty() { "*" } else { "" };
        ui.strong(format!(
            "{dirty}{}",
            ed.doc.path.file_name().unwrap_or_default().to_string_lossy()
        ));
        if ui.button("Save").on_hover_text("Ctrl+S").clicked() {
            save(ed);
        }
        if ui
            .add_enabled(ed.doc.can_undo(), egui::Button::new("Undo"))
            .on_hover_text("Ctrl+Z")
            .clicked()
        {
            ed.doc.undo();
        }
        if ui
            .add_enabled(ed.doc.can_redo(), egui::Button::new("Redo"))
            .on_hover_text("Ctrl+Shift+Z")
            .clicked()
        {
            ed.doc.redo();
        }
        ui.separator();
        ui.menu_button("Add", |ui| {
            for kind in NewObject::ALL {
                if ui.button(kind.label()).clicked() {
                    // Where the viewport looks; without one (tests), the scene's camera.
                    let gaze = viewport
                        .view
                        .as_ref()
                        .map(Gaze::of_view)
                        .unwrap_or_else(|| Gaze::of_scene(&ed.scene));
                    ed.add(kind, &gaze);
                    ui.close();
                }
            }
            let static_selected = ed
                .selected_index()
                .is_some_and(|i| ed.doc.file.entities[i].mobility == Mobility::Static);
            if ui
                .add_enabled(static_selected, egui::Button::new("Switch state on selection"))
                .clicked()
            {
                ed.add_switch_state();
                ui.close();
            }
        });
        let has_selection = ed.selected_index().is_some();
        if ui.add_enabled(has_selection, egui::Button::new("Duplicate")).clicked() {
            ed.duplicate_selected();
        }
        if ui.add_enabled(has_selection, egui::Button::new("Delete")).clicked() {
            ed.delete_selected();
        }
        let label = ui.label("glTF:");
        ui.add(egui::TextEdit::singleline(&mut ed.gltf_to_add).desired_width(160.0))
            .labelled_by(label.id);
        if ui.button("Add glTF").clicked() {
            let file = std::path::PathBuf::from(ed.gltf_to_add.trim());
            let gaze = viewport
                .view
                .as_ref()
                .map(Gaze::of_view)
                .unwrap_or_else(|| Gaze::of_scene(&ed.scene));
            let at = super::create::placement(&ed.scene, &gaze);
            // The path stays in the field: the next model is often beside the last.
            if let Err(e) = ed.add_gltf(&file, at) {
                ed.status = format!("cannot add {}: {e:#}", file.display());
            }
        }
        ui.separator();
        for tool in Tool::ALL {
            ui.radio_value(&mut viewport.tool, tool, tool.label())
                .on_hover_text("Ctrl while dragging snaps: 0.25 m, 15°, 0.1 scale");
        }
        ui.separator();
        ui.checkbox(&mut ed.show_gizmos, "Gizmos");
        ui.separator();
        match &ed.bake_job {
            Some(job) => {
                let name = job.probes.get(job.probe).cloned().unwrap_or_default();
                ui.add(
                    egui::ProgressBar::new(job.progress())
                        .desired_width(160.0)
                        .text(format!("baking {name}")),
                );
            }
            None => {
                let text = if ed.stale.is_empty() {
                    "Re-bake".to_string()
                } else {
                    format!("Re-bake ({} stale)", ed.stale.len())
                };
                let previewing = ed.preview.is_some();
                if ui
                    .add_enabled(!previewing, egui::Button::new(text))
                    .on_disabled_hover_text("a switch state is previewed: bakes are for the states the file starts in")
                    .clicked()
                {
                    ed.request_rebake();
                }
            }
        }
    });
}

fn status_bar(ui: &mut egui::Ui, ed: &Editor) {
    ui.horizontal_wrapped(|ui| {
        if let Some(e) = &ed.build_error {
            ui.colored_label(egui::Color32::from_rgb(255, 110, 90), format!("not applied: {e}"));
        } else if !ed.stale.is_empty() {
            ui.colored_label(
                egui::Color32::from_rgb(250, 200, 80),
                format!(
                    "stale bakes: {}",
                    ed.stale
                        .iter()
                        .map(|p| match ed.stale_why.get(p) {
                            Some(why) => format!("{p} ({why})"),
                            None => p.clone(),
                        })
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            );
        } else {
            ui.label("bakes current");
        }
        ui.separator();
        ui.label(&ed.status);
    });
}

/// The component tags shown after a name in the outliner.
fn tags(desc: &EntityDesc) -> String {
    let mut tags = vec![match desc.mobility {
        Mobility::Static => "static",
        Mobility::Dynamic => "dynamic",
    }];
    for (present, tag) in [
        (desc.mesh.is_some(), "mesh"),
        (desc.light.is_some(), "light"),
        (desc.camera.is_some(), "camera"),
        (desc.probe.is_some(), "probe"),
        (desc.planar_reflector.is_some(), "planar"),
        (
            desc.path.is_some() || desc.bob.is_some() || desc.spin.is_some(),
            "animated",
        ),
        (desc.collectible.is_some(), "collectible"),
        (desc.instance.is_some(), "part"),
    ] {
        if present {
            tags.push(tag);
        }
    }
    tags.join(" · ")
}

fn outliner(ui: &mut egui::Ui, ed: &mut Editor) {
    ui.heading("Outliner");
    super::parts::back_bar(ui, ed);
    egui::ScrollArea::vertical().show(ui, |ui| {
        let mut clicked = None;
        for desc in &ed.doc.file.entities {
            let selected = ed.selected.as_deref() == Some(desc.name.as_str());
            let text = egui::RichText::new(&desc.name).strong();
            let response = ui
                .horizontal(|ui| {
                    let r = ui.selectable_label(selected, text);
                    ui.weak(tags(desc));
                    r
                })
                .inner;
            if response.clicked() {
                clicked = Some(desc.name.clone());
            }
        }
        if let Some(name) = clicked {
            ed.selected = Some(name);
        }
    });
}
