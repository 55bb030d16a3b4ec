//! The editor's egui panels around the 3D view: a menu bar (save, undo/redo, add,
//! duplicate, delete, re-bake with progress), the outliner (every entity by name, with
//! its mobility and components), the inspector (transform, mobility, material, light,
//! probe, planar reflector of the selection), render settings and debug views, and a
//! status bar (build errors, stale bakes), with the viewport (`viewport.rs`) in the
//! middle.
//!
//! Everything here edits `Editor` (the document, through undoable edits); the window
//! loop (`mod.rs`) renders the viewport and runs bakes. Every input widget has an
//! accessible name, so kittest tests drive the panels by name.

use super::create::{Gaze, NewObject};
use super::document::{EditGroup, Field};
use super::handles::Tool;
use super::state::{DebugImage, Editor};
use super::viewport::{viewport_ui, Viewport};
use engine::components::{LightKind, Mobility, ShadowRole};
use engine::scene::{EntityDesc, MaterialDesc};
use engine::settings::{DebugView, Kind, RenderSettings, Setting, SETTINGS};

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
                super::paths::camera_paths_panel(ui, ed, viewport);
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
                format!("stale bakes: {}", ed.stale.join(", ")),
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
    ] {
        if present {
            tags.push(tag);
        }
    }
    tags.join(" · ")
}

fn outliner(ui: &mut egui::Ui, ed: &mut Editor) {
    ui.heading("Outliner");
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
fn slider(ui: &mut egui::Ui, name: &str, value: &mut f32, range: std::ops::RangeInclusive<f32>) -> bool {
    ui.horizontal(|ui| {
        let label = ui.label(name);
        ui.add(egui::Slider::new(value, range)).labelled_by(label.id).changed()
    })
    .inner
}

fn inspector(ui: &mut egui::Ui, ed: &mut Editor) {
    ui.heading("Inspector");
    let Some(index) = ed.selected_index() else {
        ui.label("Select an entity in the outliner or the viewport.");
        return;
    };
    let original = ed.doc.file.entities[index].clone();
    ui.strong(&original.name);

    // Each section edits a copy of the entity as it stands (after the sections above);
    // a changed copy becomes one undoable edit of the document.
    let mut desc = ed.doc.file.entities[index].clone();
    egui::CollapsingHeader::new("Transform")
        .default_open(true)
        .show(ui, |ui| {
            let t = &mut desc.transform;
            vec3(ui, "translation", &mut t.translation, 0.05);
            if t.look_at.is_none() {
                vec3(ui, "rotation", &mut t.rotation_deg, 1.0);
            } else {
                ui.label("rotation: looks at a point (edit the scene file to change)");
            }
            vec3(ui, "scale", &mut t.scale, 0.02);
        });
    commit(ed, index, Field::Transform, &desc);

    let mut desc = ed.doc.file.entities[index].clone();
    ui.horizontal(|ui| {
        ui.label("mobility");
        ui.radio_value(&mut desc.mobility, Mobility::Static, "Static");
        ui.radio_value(&mut desc.mobility, Mobility::Dynamic, "Dynamic");
    });
    if desc.mobility == Mobility::Dynamic && desc.shadow_role == Some(ShadowRole::Boundary) {
        desc.shadow_role = None; // dynamic entities are always interior
    }
    commit(ed, index, Field::Mobility, &desc);

    if original.mesh.is_some() {
        let mut desc = ed.doc.file.entities[index].clone();
        material_section(ui, ed, &mut desc);
        commit(ed, index, Field::Material, &desc);
    }
    if original.light.is_some() {
        let mut desc = ed.doc.file.entities[index].clone();
        light_section(ui, &mut desc);
        commit(ed, index, Field::Light, &desc);
    }
    if original.probe.is_some() {
        let mut desc = ed.doc.file.entities[index].clone();
        probe_section(ui, &mut desc);
        commit(ed, index, Field::Probe, &desc);
        probe_fit_section(ui, ed, &original.name);
    }
    if original.switch.is_some() {
        switch_section(ui, ed, index);
    }
    super::fields::relations_section(ui, ed, index);
    super::fields::motion_section(ui, ed, index);
    let mut desc = ed.doc.file.entities[index].clone();
    egui::CollapsingHeader::new("Planar reflector")
        .default_open(original.planar_reflector.is_some())
        .show(ui, |ui| {
            let mut on = desc.planar_reflector.is_some();
            ui.checkbox(&mut on, "mirror plane (position, +Y normal)");
            match (on, &mut desc.planar_reflector) {
                (true, None) => desc.planar_reflector = Some(Default::default()),
                (false, Some(_)) => desc.planar_reflector = None,
                (true, Some(r)) => {
                    let mut v = r.resolution_scale;
                    if slider(ui, "resolution scale", &mut v, 0.1..=2.0) {
                        r.resolution_scale = v;
                    }
                }
                (false, None) => {}
            }
        });
    commit(ed, index, Field::Planar, &desc);
}

pub(super) fn commit(ed: &mut Editor, index: usize, field: Field, desc: &EntityDesc) {
    if *desc != ed.doc.file.entities[index] {
        ed.edit_entity(index, field, desc.clone());
    }
}

fn material_section(ui: &mut egui::Ui, ed: &Editor, desc: &mut EntityDesc) {
    // Shown values: the override where there is one, else what the mesh's material has.
    let built = ed
        .entity_named(&desc.name)
        .and_then(|e| material_of(ed, e))
        .unwrap_or_else(engine::scene::primitive_material);
    egui::CollapsingHeader::new("Material")
        .default_open(true)
        .show(ui, |ui| {
            let m = desc.material.get_or_insert_with(MaterialDesc::default);
            let mut color = m.base_color.unwrap_or(built.base_color);
            let changed = ui
                .horizontal(|ui| {
                    let label = ui.label("base colour");
                    ui.color_edit_button_rgba_unmultiplied(&mut color)
                        .labelled_by(label.id)
                        .changed()
                })
                .inner;
            if changed {
                m.base_color = Some(color);
            }
            for (name, field, fallback, range) in [
                ("roughness", &mut m.roughness, built.roughness, 0.0..=1.0),
                ("metallic", &mut m.metallic, built.metallic, 0.0..=1.0),
                ("transmission", &mut m.transmission, built.transmission, 0.0..=1.0),
                ("ior", &mut m.ior, built.ior, 1.0..=3.0),
            ] {
                let mut v = field.unwrap_or(fallback);
                if slider(ui, name, &mut v, range) {
                    *field = Some(v);
                }
            }
        });
    if desc.material == Some(MaterialDesc::default()) {
        desc.material = None;
    }
}

fn material_of(ed: &Editor, entity: engine::hecs::Entity) -> Option<engine::components::Material> {
    let world = &ed.scene.world;
    if let Ok(m) = world.get::<&engine::components::Material>(entity) {
        return Some((*m).clone());
    }
    // A glTF instance: the first material among its nodes.
    engine::scene::with_descendants(world, entity)
        .into_iter()
        .find_map(|e| world.get::<&engine::components::Material>(e).ok().map(|m| (*m).clone()))
}

fn light_section(ui: &mut egui::Ui, desc: &mut EntityDesc) {
    let Some(light) = desc.light.as_mut() else { return };
    egui::CollapsingHeader::new("Light").default_open(true).show(ui, |ui| {
        ui.label(match light.kind {
            LightKind::Directional => "directional".to_string(),
            LightKind::Point { range } => format!("point, range {range} m"),
            LightKind::Spot { range, .. } => format!("spot, range {range} m"),
        });
        let mut color = light.color;
        let changed = ui
            .horizontal(|ui| {
                let label = ui.label("colour");
                ui.color_edit_button_rgb(&mut color).labelled_by(label.id).changed()
            })
            .inner;
        if changed {
            light.color = color;
        }
        number(ui, "intensity", &mut light.intensity, 0.05, 0.0..=1000.0);
        number(ui, "softness k", &mut light.softness, 0.01, 0.0..=10.0);
        ui.checkbox(&mut light.lc_shadows, "LC shadows");
    });
}

fn probe_section(ui: &mut egui::Ui, desc: &mut EntityDesc) {
    let centre = desc.transform.translation;
    let size = desc.transform.scale;
    let Some(probe) = desc.probe.as_mut() else { return };
    egui::CollapsingHeader::new("Reflection probe")
        .default_open(true)
        .show(ui, |ui| {
            ui.label("proxy box: the entity's translation (centre) and scale (size)");
            let mut bake = probe.bake_point.unwrap_or(centre);
            vec3(ui, "bake point", &mut bake, 0.05);
            if bake != probe.bake_point.unwrap_or(centre) {
                probe.bake_point = Some(bake);
            }
            let mut custom = probe.influence.is_some();
            ui.checkbox(&mut custom, "own influence box (else the proxy grown by the margin)");
            match (custom, &mut probe.influence) {
                (true, None) => {
                    probe.influence = Some(engine::scene::BoxDesc {
                        center: centre,
                        size,
                        rotation_deg: desc.transform.rotation_deg,
                    })
                }
                (false, Some(_)) => probe.influence = None,
                (true, Some(b)) => {
                    vec3(ui, "influence centre", &mut b.center, 0.05);
                    vec3(ui, "influence size", &mut b.size, 0.05);
                }
                (false, None) => {}
            }
            number(ui, "blend margin", &mut probe.blend_margin, 0.01, 0.0..=10.0);
            ui.horizontal(|ui| {
                ui.label("resolution");
                for r in [32, 64, 128, 256, 512] {
                    ui.radio_value(&mut probe.resolution, r, r.to_string());
                }
            });
        });
}

/// A switchable's states: each one's name, transform (its own or the entity's) and
/// whether it hides the entity; which one the file starts in; and which one the viewport
/// shows (its probes re-bake in the background while it does).
fn switch_section(ui: &mut egui::Ui, ed: &mut Editor, index: usize) {
    let original = ed.doc.file.entities[index].clone();
    let mut desc = original.clone();
    let base = desc.transform;
    let Some(switch) = desc.switch.as_mut() else { return };
    let mut preview = ed
        .preview
        .as_ref()
        .filter(|(n, _)| *n == original.name)
        .map(|(_, k)| *k);
    egui::CollapsingHeader::new("Switch states")
        .default_open(true)
        .show(ui, |ui| {
            // Not during the editor's own bake: both would re-bake the atlas.
            ui.add_enabled_ui(ed.bake_job.is_none(), |ui| {
                ui.horizontal_wrapped(|ui| {
                    ui.label("viewport shows");
                    ui.radio_value(&mut preview, None, "the file's start");
                    for (k, state) in switch.states.iter().enumerate() {
                        ui.radio_value(&mut preview, Some(k), format!("preview {}", state.name));
                    }
                });
            });
            ui.horizontal_wrapped(|ui| {
                ui.label("starts in");
                let names: Vec<String> = switch.states.iter().map(|s| s.name.clone()).collect();
                for name in names {
                    ui.radio_value(&mut switch.initial, name.clone(), format!("start {name}"));
                }
            });
            for state in switch.states.iter_mut() {
                let name = state.name.clone();
                ui.group(|ui| {
                    ui.horizontal(|ui| {
                        let label = ui.label("state");
                        ui.add(egui::TextEdit::singleline(&mut state.name).desired_width(120.0))
                            .labelled_by(label.id);
                        ui.checkbox(&mut state.hidden, format!("{name} hidden"));
                    });
                    let mut own = state.transform.is_some();
                    ui.checkbox(&mut own, format!("{name} has its own transform"));
                    match (own, &mut state.transform) {
                        (true, None) => state.transform = Some(base),
                        (false, Some(_)) => state.transform = None,
                        (true, Some(t)) => {
                            vec3(ui, &format!("{name} translation"), &mut t.translation, 0.05);
                            vec3(ui, &format!("{name} rotation"), &mut t.rotation_deg, 1.0);
                            vec3(ui, &format!("{name} scale"), &mut t.scale, 0.02);
                        }
                        (false, None) => {}
                    }
                });
            }
        });
    commit(ed, index, Field::Switch, &desc);
    let now = ed
        .preview
        .as_ref()
        .filter(|(n, _)| *n == original.name)
        .map(|(_, k)| *k);
    if preview != now {
        ed.set_preview(preview.map(|k| (original.name.clone(), k)));
    }
}

/// How far the probe's box is from its room, and the button that fits it.
fn probe_fit_section(ui: &mut egui::Ui, ed: &mut Editor, name: &str) {
    egui::CollapsingHeader::new("Proxy fit")
        .default_open(true)
        .show(ui, |ui| {
            if let Some(e) = ed.proxy_error(name) {
                ui.label(format!(
                    "lookup error: mean {:.2}°, p95 {:.2}° (a texel: {:.2}°)",
                    e.mean_deg, e.p95_deg, e.texel_deg
                ));
                ui.label(format!(
                    "escaped through openings: {:.1}%; bake point inside geometry: {}",
                    e.escaped * 100.0,
                    if e.inside_geometry() { "yes" } else { "no" }
                ));
            }
            if ui
                .button("Fit to room")
                .on_hover_text("Fit the proxy box to the walls seen from the bake point (one undo step)")
                .clicked()
            {
                ed.fit_selected_probe();
            }
        });
}

/// The settings the table marks for the editor (`engine::settings::SETTINGS`), each as
/// the widget its type asks for, named by its label.
fn render_settings(ui: &mut egui::Ui, ed: &mut Editor) {
    let original = ed.doc.file.settings;
    let mut s = original;
    egui::CollapsingHeader::new("Render settings")
        .default_open(true)
        .show(ui, |ui| {
            for setting in SETTINGS.iter().filter(|x| x.shown.editor) {
                setting_row(ui, setting, &mut s);
            }
        });
    if s != original {
        ed.doc.edit(EditGroup::Settings, |f| f.settings = s);
    }
}

// Choices wrap, so a long one does not widen the inspector (and shrink the viewport).
fn setting_row(ui: &mut egui::Ui, setting: &Setting, s: &mut RenderSettings) {
    match &setting.kind {
        Kind::Bool { get, set } => {
            let mut on = get(s);
            if ui.checkbox(&mut on, setting.label).changed() {
                set(s, on);
            }
        }
        Kind::Choice { names, get, set } => {
            ui.horizontal_wrapped(|ui| {
                ui.label(setting.label);
                let current = get(s);
                for name in names() {
                    if ui.radio(current == Some(name), name).clicked() {
                        set(s, name).expect("a listed name parses");
                    }
                }
            });
        }
        Kind::Whole { offered, get, set, .. } => {
            ui.horizontal_wrapped(|ui| {
                ui.label(setting.label);
                let current = get(s);
                for &v in *offered {
                    if ui.radio(current == v, v.to_string()).clicked() {
                        set(s, v);
                    }
                }
            });
        }
        Kind::Number {
            range,
            above_min,
            get,
            set,
        } => {
            let mut v = get(s);
            number(ui, setting.label, &mut v, 0.01, range.clone());
            // The drag stays in range; where the lower end itself is not allowed
            // (exposure 0), the last value stays.
            if v != get(s) && (!above_min || v > *range.start()) {
                set(s, v);
            }
        }
        Kind::Rgb { get, set } => {
            let mut v = get(s);
            vec3(ui, setting.label, &mut v, 0.01);
            set(s, v);
        }
    }
}

/// The scene's checks (`game check`, on the saved file): run them and see which views
/// moved, approve a view, add a View check from the viewport's camera.
fn checks_panel(ui: &mut egui::Ui, ed: &mut Editor, viewport: &Viewport) {
    egui::CollapsingHeader::new("Checks")
        .default_open(false)
        .show(ui, |ui| {
            let file = crate::check::checks_path(&ed.doc.path);
            let name = file.file_name().and_then(|n| n.to_str()).unwrap_or("").to_string();
            ui.label(if ed.doc.dirty() {
                format!("{name}: checks run on the saved file; save first to check these edits")
            } else {
                name
            });
            let mut approve: Option<String> = None;
            ui.horizontal(|ui| {
                if ui.button("Run checks").clicked() {
                    approve = Some(String::new());
                }
                let add = ui.add_enabled(viewport.view.is_some(), egui::Button::new("Add view check"));
                if add.clicked() {
                    if let Some(view) = &viewport.view {
                        let inverse = view.view.inverse();
                        let eye = inverse.transform_point3(engine::glam::Vec3::ZERO);
                        let forward = inverse.transform_vector3(engine::glam::Vec3::NEG_Z);
                        ed.status = match crate::check::add_view_check(&ed.doc.path, eye, eye + forward * 5.0) {
                            Ok(added) => format!("added View check `{added}` to {}", file.display()),
                            Err(e) => format!("{e:#}"),
                        };
                    }
                }
            });
            for r in &ed.checks {
                ui.horizontal_wrapped(|ui| {
                    let (word, color) = match r.outcome {
                        crate::check::Outcome::Pass => ("pass", egui::Color32::from_rgb(90, 200, 110)),
                        crate::check::Outcome::Fail => ("FAIL", egui::Color32::from_rgb(240, 90, 90)),
                        crate::check::Outcome::Skip => ("skip", egui::Color32::GRAY),
                        crate::check::Outcome::Approved => ("approved", egui::Color32::from_rgb(120, 170, 240)),
                    };
                    ui.colored_label(color, word);
                    ui.label(format!("{} ({}): {}", r.name, r.kind, r.figure));
                    if r.kind == "View" && ui.button(format!("Approve {}", r.name)).clicked() {
                        approve = Some(r.name.clone());
                    }
                });
            }
            // Run (and approve) after the list is drawn: the results replace it.
            if let Some(name) = approve {
                let names: Vec<String> = if name.is_empty() {
                    Vec::new()
                } else {
                    vec![name.clone()]
                };
                match crate::check::run_scene(&ed.doc.path, &names) {
                    Ok(results) => {
                        let failed = results
                            .iter()
                            .filter(|r| r.outcome == crate::check::Outcome::Fail)
                            .count();
                        ed.status = if name.is_empty() {
                            format!("checks: {} run, {failed} failed", results.len())
                        } else {
                            format!("approved `{name}`; checks: {failed} failed")
                        };
                        ed.checks = results;
                    }
                    Err(e) => ed.status = format!("{e:#}"),
                }
            }
        });
}

fn debug_views(ui: &mut egui::Ui, ed: &mut Editor, viewport: &Viewport) {
    egui::CollapsingHeader::new("Debug views")
        .default_open(true)
        .show(ui, |ui| {
            // The shading view is not part of the scene: it changes no document.
            let view = &mut ed.debug_view;
            ui.horizontal(|ui| {
                ui.label("viewport");
                ui.radio_value(view, DebugView::None, "shaded");
                ui.radio_value(view, DebugView::LcVisibility, "LC visibility");
                ui.radio_value(view, DebugView::Reflection, "reflection");
                ui.radio_value(view, DebugView::ProxyError, "proxy error");
            });
            ui.horizontal_wrapped(|ui| {
                ui.label("image");
                ui.radio_value(&mut ed.debug_image, DebugImage::None, "none");
                ui.radio_value(&mut ed.debug_image, DebugImage::ShadowMap, "shadow map");
                for (_, p) in engine::render::scene_probes(&ed.scene.world) {
                    let name = p.name.clone();
                    ui.radio_value(
                        &mut ed.debug_image,
                        DebugImage::ProbeFaces(name.clone()),
                        format!("{name} faces"),
                    );
                }
            });
            if let Some((texture, size)) = viewport.debug_texture {
                let width = ui.available_width().min(size[0]);
                let height = width * size[1] / size[0].max(1.0);
                ui.image(egui::load::SizedTexture::new(texture, [width, height]));
            }
        });
}
