//! The editor's inspector: the sections of the selected entity (transform, mobility,
//! material (its own, or the named material it is of, for every user), light, probe
//! with its fitted box, planar reflector, switch states; the rest are `fields.rs`, an
//! instance's `parts.rs`), built from the labelled widgets of `widgets.rs`. Input: the
//! selection's description in the document; output: one undoable edit per change
//! (`widgets::commit`), named by its field so a drag is one undo step.

use super::document::Field;
use super::state::{Editor, MaterialScope};
use super::widgets::{commit, number, slider, vec3};
use engine::components::{LightKind, Mobility, ShadowRole};
use engine::scene::{EntityDesc, MaterialDesc};

pub(super) fn inspector(ui: &mut egui::Ui, ed: &mut Editor) {
    ui.heading("Inspector");
    let Some(index) = ed.selected_index() else {
        ui.label("Select an entity in the outliner or the viewport.");
        return;
    };
    let original = ed.doc.file.entities[index].clone();
    ui.strong(&original.name);
    if original.instance.is_some() {
        return super::parts::instance_inspector(ui, ed, index);
    }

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
        material_section(ui, ed, index);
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
                    ui.label(planar_view_line(ed, &original.name));
                }
                (false, None) => {}
            }
        });
    commit(ed, index, Field::Planar, &desc);
}

/// What the viewport's last frame did for the mirror `name`: its planar view (layer,
/// texels, fade, draws), or why it had none.
fn planar_view_line(ed: &Editor, name: &str) -> String {
    let view = ed
        .entity_named(name)
        .and_then(|e| ed.planar_views.iter().find(|v| v.reflector == e));
    match view {
        Some(v) => format!(
            "view in the viewport: layer {}, {}x{} texels, weight {:.2}, {} draws",
            v.layer, v.texels.0, v.texels.1, v.weight, v.draws.submitted
        ),
        None => format!(
            "no view in the viewport: out of sight, facing away, or the {} view(s) of reflections.planar_views went to larger mirrors (it shows the probes' reflection)",
            ed.scene.settings.reflections.planar_views
        ),
    }
}

/// The entity's material: its own overrides, or, when it is `of` a named material and
/// the scope says so, the named material itself (every user follows); and a name to
/// make its material a named one.
fn material_section(ui: &mut egui::Ui, ed: &mut Editor, index: usize) {
    let desc = ed.doc.file.entities[index].clone();
    // Shown values: the override where there is one, else what the mesh's material has.
    let built = ed
        .entity_named(&desc.name)
        .and_then(|e| material_of(ed, e))
        .unwrap_or_else(engine::scene::primitive_material);
    let named = (desc.material.as_ref())
        .and_then(|m| m.of.clone())
        .filter(|n| ed.doc.file.materials.contains_key(n));
    egui::CollapsingHeader::new("Material")
        .default_open(true)
        .show(ui, |ui| {
            if let Some(name) = &named {
                ui.label(format!(
                    "of the named material `{name}` ({} users)",
                    ed.material_users(name)
                ));
                ui.horizontal(|ui| {
                    ui.label("edit");
                    ui.radio_value(&mut ed.material_scope, MaterialScope::Named, "the named material");
                    ui.radio_value(&mut ed.material_scope, MaterialScope::Entity, "this entity only");
                });
            }
            match named.filter(|_| ed.material_scope == MaterialScope::Named) {
                Some(name) => {
                    // The named material's fields, over the mesh's own (a primitive's).
                    let before = ed.doc.file.materials[&name].clone();
                    let mut m = before.clone();
                    material_fields(ui, &mut m, &engine::scene::primitive_material());
                    if m != before {
                        ed.edit_named_material(&name, m);
                    }
                }
                None => {
                    let mut desc = desc.clone();
                    material_fields(ui, desc.material.get_or_insert_with(MaterialDesc::default), &built);
                    if desc.material == Some(MaterialDesc::default()) {
                        desc.material = None;
                    }
                    commit(ed, index, Field::Material, &desc);
                }
            }
            ui.horizontal(|ui| {
                ui.add(
                    egui::TextEdit::singleline(&mut ed.material_name)
                        .hint_text("name")
                        .desired_width(110.0),
                );
                if ui
                    .button("Make named")
                    .on_hover_text("Make this material a named one that other entities can take (one undo step)")
                    .clicked()
                {
                    let name = ed.material_name.clone();
                    match ed.make_material_named(index, &name) {
                        Ok(()) => ed.material_name.clear(),
                        Err(e) => ed.status = format!("{e:#}"),
                    }
                }
            });
        });
}

/// The sliders of material `m`, each showing `fallback`'s value where `m` leaves it out.
fn material_fields(ui: &mut egui::Ui, m: &mut MaterialDesc, fallback: &engine::components::Material) {
    let mut color = m.base_color.unwrap_or(fallback.base_color);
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
        ("roughness", &mut m.roughness, fallback.roughness, 0.0..=1.0),
        ("metallic", &mut m.metallic, fallback.metallic, 0.0..=1.0),
        ("transmission", &mut m.transmission, fallback.transmission, 0.0..=1.0),
        ("ior", &mut m.ior, fallback.ior, 1.0..=3.0),
    ] {
        let mut v = field.unwrap_or(fallback);
        if slider(ui, name, &mut v, range) {
            *field = Some(v);
        }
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
