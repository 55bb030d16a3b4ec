//! The editor's egui panels around the 3D view: a menu bar (save, undo/redo, add,
//! duplicate, delete, re-bake with progress), the outliner (every entity by name, with
//! its mobility and components), the inspector (transform, mobility, material, light,
//! probe, planar reflector of the selection), render settings and debug views, and a
//! status bar (build errors, stale bakes). The viewport shows the rendered frame with
//! wireframe gizmos (probe proxy and influence boxes, bake points, lights, planar
//! reflectors) and a translate handle on the selection; a click picks an entity.
//!
//! Everything here edits `Editor` (the document, through undoable edits); the window
//! loop (`mod.rs`) renders the viewport and runs bakes. Every input widget has an
//! accessible name, so kittest tests drive the panels by name.

use super::state::{DebugImage, Editor};
use engine::components::{LightKind, Mobility, OrientedBox, ReflectionProbe, ShadowRole};
use engine::glam::{Mat4, Vec2, Vec3};
use engine::render::CameraView;
use engine::scene::{EntityDesc, MaterialDesc};
use engine::settings::{DebugView, PlanarMode, ShadowMode};

/// What the window loop hands the UI about the viewport, and gets back.
#[derive(Default)]
pub struct Viewport {
    /// The rendered frame, when there is one (none in UI tests).
    pub texture: Option<egui::TextureId>,
    /// The camera that rendered it.
    pub view: Option<CameraView>,
    /// A debug image to show (probe faces, shadow map), with its size in pixels.
    pub debug_texture: Option<(egui::TextureId, [f32; 2])>,
    /// Out: the viewport's rectangle in points (the loop renders at this size).
    pub rect: Option<egui::Rect>,
    /// Out: the pointer is over the viewport (camera keys and buttons go to it).
    pub hovered: bool,
    /// The translate handle's axis being dragged, if any.
    pub dragging_axis: Option<usize>,
}

const AXIS_COLORS: [egui::Color32; 3] = [
    egui::Color32::from_rgb(230, 70, 70),
    egui::Color32::from_rgb(90, 210, 90),
    egui::Color32::from_rgb(80, 140, 255),
];

/// The whole editor UI for one frame.
pub fn editor_ui(ui: &mut egui::Ui, ed: &mut Editor, viewport: &mut Viewport) {
    shortcuts(ui, ed);
    egui::Panel::top("menu").show(ui, |ui| menu_bar(ui, ed));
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
            });
        });
    egui::CentralPanel::no_frame().show(ui, |ui| viewport_ui(ui, ed, viewport));
    confirm_quit(ui, ed);
    // An edit group ends when nothing is being dragged or typed into: a drag is one
    // undo step, the next change another.
    let busy = ui.ctx().egui_is_using_pointer() || ui.ctx().memory(|m| m.focused().is_some());
    if !busy && viewport.dragging_axis.is_none() {
        ed.doc.seal();
    }
    ed.sync();
}

fn shortcuts(ui: &mut egui::Ui, ed: &mut Editor) {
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

fn menu_bar(ui: &mut egui::Ui, ed: &mut Editor) {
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
            if let Err(e) = ed.add_gltf(&file, [0.0, 0.0, 0.0]) {
                ed.status = format!("cannot add {}: {e:#}", file.display());
            }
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
                if ui.button(text).clicked() {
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
fn number(ui: &mut egui::Ui, name: &str, value: &mut f32, speed: f64, range: std::ops::RangeInclusive<f32>) {
    ui.horizontal(|ui| {
        let label = ui.label(name);
        ui.add(egui::DragValue::new(value).speed(speed).range(range).max_decimals(3))
            .labelled_by(label.id);
    });
}

/// Three numbers in a row, named "`name` x", "`name` y", "`name` z".
fn vec3(ui: &mut egui::Ui, name: &str, v: &mut [f32; 3], speed: f64) {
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
    commit(ed, index, "transform", &desc);

    let mut desc = ed.doc.file.entities[index].clone();
    ui.horizontal(|ui| {
        ui.label("mobility");
        ui.radio_value(&mut desc.mobility, Mobility::Static, "Static");
        ui.radio_value(&mut desc.mobility, Mobility::Dynamic, "Dynamic");
    });
    if desc.mobility == Mobility::Dynamic && desc.shadow_role == Some(ShadowRole::Boundary) {
        desc.shadow_role = None; // dynamic entities are always interior
    }
    commit(ed, index, "mobility", &desc);

    if original.mesh.is_some() {
        let mut desc = ed.doc.file.entities[index].clone();
        material_section(ui, ed, &mut desc);
        commit(ed, index, "material", &desc);
    }
    if original.light.is_some() {
        let mut desc = ed.doc.file.entities[index].clone();
        light_section(ui, &mut desc);
        commit(ed, index, "light", &desc);
    }
    if original.probe.is_some() {
        let mut desc = ed.doc.file.entities[index].clone();
        probe_section(ui, &mut desc);
        commit(ed, index, "probe", &desc);
    }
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
    commit(ed, index, "planar", &desc);
}

fn commit(ed: &mut Editor, index: usize, group: &str, desc: &EntityDesc) {
    if *desc != ed.doc.file.entities[index] {
        ed.edit_entity(index, group, desc.clone());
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

fn render_settings(ui: &mut egui::Ui, ed: &mut Editor) {
    let original = ed.doc.file.settings;
    let mut s = original;
    egui::CollapsingHeader::new("Render settings")
        .default_open(true)
        .show(ui, |ui| {
            ui.checkbox(&mut s.lc.probes, "local cubemaps");
            ui.checkbox(&mut s.lc.correction, "LC correction");
            ui.checkbox(&mut s.reflections.lc, "LC reflections");
            ui.checkbox(&mut s.lc.refraction, "LC refraction");
            ui.checkbox(&mut s.shadows.lc, "LC shadows");
            ui.checkbox(&mut s.shadows.map, "shadow maps");
            ui.horizontal(|ui| {
                ui.label("shadows");
                ui.radio_value(&mut s.shadows.mode, ShadowMode::Lc, "LC + maps");
                ui.radio_value(&mut s.shadows.mode, ShadowMode::Shadowmap, "maps only");
                ui.radio_value(&mut s.shadows.mode, ShadowMode::None, "none");
            });
            ui.horizontal(|ui| {
                ui.label("map size");
                for size in [512, 1024, 2048, 4096] {
                    ui.radio_value(&mut s.shadows.map_size, size, size.to_string());
                }
            });
            ui.horizontal(|ui| {
                ui.label("PCF");
                for taps in [1, 3, 5] {
                    ui.radio_value(&mut s.shadows.pcf, taps, format!("{taps}x{taps}"));
                }
            });
            ui.horizontal(|ui| {
                ui.label("planar");
                ui.radio_value(&mut s.reflections.planar, PlanarMode::Off, "off");
                ui.radio_value(&mut s.reflections.planar, PlanarMode::Dynamic, "dynamic");
                ui.radio_value(&mut s.reflections.planar, PlanarMode::All, "all");
            });
            number(ui, "exposure", &mut s.exposure, 0.01, 0.01..=16.0);
        });
    if s != original {
        ed.doc.edit("settings", |f| f.settings = s);
    }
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

fn viewport_ui(ui: &mut egui::Ui, ed: &mut Editor, viewport: &mut Viewport) {
    let rect = ui.available_rect_before_wrap();
    viewport.rect = Some(rect);
    let response = ui.allocate_rect(rect, egui::Sense::click_and_drag());
    viewport.hovered = response.hovered();
    let Some(texture) = viewport.texture else {
        ui.put(rect, egui::Label::new("(viewport: rendered by the window)"));
        return;
    };
    ui.painter().image(
        texture,
        rect,
        egui::Rect::from_min_max([0.0, 0.0].into(), [1.0, 1.0].into()),
        egui::Color32::WHITE,
    );
    let Some(view) = viewport.view else { return };
    let to_screen = ScreenProjection {
        view_proj: view.view_proj(),
        rect,
    };
    let painter = ui.painter_at(rect);
    if ed.show_gizmos {
        draw_gizmos(&painter, ed, &to_screen);
    }
    // The translate handle: drag an axis to move the selection along it.
    let handle = selected_handle(ed, &view, &to_screen);
    if let Some((origin, tips)) = handle {
        for (axis, tip) in tips.iter().enumerate() {
            let stroke = egui::Stroke::new(
                if viewport.dragging_axis == Some(axis) { 5.0 } else { 3.0 },
                AXIS_COLORS[axis],
            );
            painter.arrow(origin, *tip - origin, stroke);
        }
    }
    if response.drag_started_by(egui::PointerButton::Primary) {
        viewport.dragging_axis = handle
            .zip(response.interact_pointer_pos())
            .and_then(|((origin, tips), p)| {
                (0..3)
                    .map(|a| (a, distance_to_segment(p, origin, tips[a])))
                    .filter(|(_, d)| *d < 10.0)
                    .min_by(|a, b| a.1.total_cmp(&b.1))
                    .map(|(a, _)| a)
            });
    }
    if let (Some(axis), Some((origin, tips))) = (viewport.dragging_axis, handle) {
        if response.dragged_by(egui::PointerButton::Primary) {
            drag_along_axis(ed, axis, origin, tips[axis], response.drag_delta(), &view);
        }
    }
    if response.drag_stopped() {
        viewport.dragging_axis = None;
        ed.doc.seal();
    }
    if response.clicked() {
        if let Some(p) = response.interact_pointer_pos() {
            ed.selected = pick(ed, &view, &to_screen, p);
        }
    }
}

/// World → points inside the viewport rectangle.
struct ScreenProjection {
    view_proj: Mat4,
    rect: egui::Rect,
}

impl ScreenProjection {
    fn project(&self, p: Vec3) -> Option<egui::Pos2> {
        let clip = self.view_proj * p.extend(1.0);
        if clip.w <= 1e-3 {
            return None; // behind the camera
        }
        let ndc = clip.truncate() / clip.w;
        Some(egui::pos2(
            self.rect.left() + (ndc.x * 0.5 + 0.5) * self.rect.width(),
            self.rect.top() + (0.5 - ndc.y * 0.5) * self.rect.height(),
        ))
    }

    /// A world-space segment, clipped to the near side of the camera.
    fn segment(&self, painter: &egui::Painter, a: Vec3, b: Vec3, stroke: egui::Stroke) {
        let (ca, cb) = (self.view_proj * a.extend(1.0), self.view_proj * b.extend(1.0));
        let near = 1e-3;
        if ca.w <= near && cb.w <= near {
            return;
        }
        let (mut a, mut b) = (a, b);
        if ca.w <= near {
            a = a.lerp(b, (near - ca.w) / (cb.w - ca.w));
        } else if cb.w <= near {
            b = b.lerp(a, (near - cb.w) / (ca.w - cb.w));
        }
        if let (Some(pa), Some(pb)) = (self.project(a), self.project(b)) {
            painter.line_segment([pa, pb], stroke);
        }
    }

    fn oriented_box(&self, painter: &egui::Painter, b: &OrientedBox, stroke: egui::Stroke) {
        let corner = |i: u32| {
            let s = Vec3::new(
                if i & 1 == 0 { -0.5 } else { 0.5 },
                if i & 2 == 0 { -0.5 } else { 0.5 },
                if i & 4 == 0 { -0.5 } else { 0.5 },
            );
            b.center + b.rotation * (s * b.size)
        };
        for (i, j) in [
            (0, 1),
            (2, 3),
            (4, 5),
            (6, 7),
            (0, 2),
            (1, 3),
            (4, 6),
            (5, 7),
            (0, 4),
            (1, 5),
            (2, 6),
            (3, 7),
        ] {
            self.segment(painter, corner(i), corner(j), stroke);
        }
    }
}

fn draw_gizmos(painter: &egui::Painter, ed: &Editor, to_screen: &ScreenProjection) {
    let world = &ed.scene.world;
    let selected = ed.selected.as_deref();
    for probe in world.query::<&ReflectionProbe>().iter() {
        let bright = selected == Some(probe.name.as_str());
        let width = if bright { 2.5 } else { 1.2 };
        to_screen.oriented_box(
            painter,
            &probe.proxy,
            egui::Stroke::new(width, egui::Color32::from_rgb(80, 220, 255)),
        );
        to_screen.oriented_box(
            painter,
            &probe.influence,
            egui::Stroke::new(width * 0.7, egui::Color32::from_rgba_unmultiplied(80, 220, 255, 110)),
        );
        if let Some(p) = to_screen.project(probe.bake_position) {
            painter.circle_filled(p, if bright { 6.0 } else { 4.0 }, egui::Color32::from_rgb(80, 220, 255));
        }
    }
    let centre = ed.scene.bounds().center();
    for (light, global) in world
        .query::<(&engine::components::Light, &engine::components::GlobalTransform)>()
        .iter()
    {
        let color = egui::Color32::from_rgb(255, 220, 90);
        let position = global.0.w_axis.truncate();
        let forward = global.0.transform_vector3(Vec3::NEG_Z).normalize_or_zero();
        match light.kind {
            LightKind::Directional => {
                // Drawn from above the scene's centre, pointing the way the light goes.
                let from = centre - forward * 3.0;
                to_screen.segment(painter, from, centre - forward * 1.5, egui::Stroke::new(2.0, color));
                if let Some(p) = to_screen.project(from) {
                    painter.circle_stroke(p, 7.0, egui::Stroke::new(2.0, color));
                }
            }
            _ => {
                if let Some(p) = to_screen.project(position) {
                    painter.circle_stroke(p, 6.0, egui::Stroke::new(2.0, color));
                    painter.circle_filled(p, 2.5, color);
                }
            }
        }
    }
    for (_, global) in world
        .query::<(
            &engine::components::PlanarReflector,
            &engine::components::GlobalTransform,
        )>()
        .iter()
    {
        // The plane: a 2 m square grid around its origin, and its normal.
        let (o, x, z, n) = (
            global.0.w_axis.truncate(),
            global.0.x_axis.truncate().normalize_or_zero(),
            global.0.z_axis.truncate().normalize_or_zero(),
            global.0.y_axis.truncate().normalize_or_zero(),
        );
        let stroke = egui::Stroke::new(1.0, egui::Color32::from_rgb(230, 120, 255));
        for k in -2..=2 {
            let t = k as f32 * 0.5;
            to_screen.segment(painter, o + x * t - z, o + x * t + z, stroke);
            to_screen.segment(painter, o + z * t - x, o + z * t + x, stroke);
        }
        to_screen.segment(painter, o, o + n, egui::Stroke::new(2.0, stroke.color));
    }
}

/// The selection's translate handle: its origin and the three axis tips on screen.
fn selected_handle(
    ed: &Editor,
    view: &CameraView,
    to_screen: &ScreenProjection,
) -> Option<(egui::Pos2, [egui::Pos2; 3])> {
    let index = ed.selected_index()?;
    let origin = Vec3::from(ed.doc.file.entities[index].transform.translation);
    // About a tenth of the view high, wherever the selection is.
    let length = (origin - view.position).length().max(0.5) * 0.12;
    let o = to_screen.project(origin)?;
    let tips = [Vec3::X, Vec3::Y, Vec3::Z].map(|a| to_screen.project(origin + a * length));
    Some((o, [tips[0]?, tips[1]?, tips[2]?]))
}

fn distance_to_segment(p: egui::Pos2, a: egui::Pos2, b: egui::Pos2) -> f32 {
    let (p, a, b) = (Vec2::new(p.x, p.y), Vec2::new(a.x, a.y), Vec2::new(b.x, b.y));
    let ab = b - a;
    let t = ((p - a).dot(ab) / ab.length_squared().max(1e-6)).clamp(0.0, 1.0);
    (a + ab * t).distance(p)
}

/// Moves the selection along `axis` by the pointer's motion projected on the axis's
/// on-screen direction (so the handle tip follows the pointer).
fn drag_along_axis(
    ed: &mut Editor,
    axis: usize,
    origin: egui::Pos2,
    tip: egui::Pos2,
    delta: egui::Vec2,
    view: &CameraView,
) {
    let Some(index) = ed.selected_index() else { return };
    let on_screen = Vec2::new(tip.x - origin.x, tip.y - origin.y);
    if on_screen.length_squared() < 4.0 {
        return; // the axis points at the camera: no useful direction
    }
    let position = Vec3::from(ed.doc.file.entities[index].transform.translation);
    let length = (position - view.position).length().max(0.5) * 0.12;
    let metres = Vec2::new(delta.x, delta.y).dot(on_screen) / on_screen.length_squared() * length;
    let mut desc = ed.doc.file.entities[index].clone();
    desc.transform.translation[axis] += metres;
    ed.edit_entity(index, "transform", desc);
}

/// The entity under the pointer: a probe's bake point or a light's marker within a few
/// points, else the nearest mesh whose bounds the view ray hits.
fn pick(ed: &Editor, view: &CameraView, to_screen: &ScreenProjection, p: egui::Pos2) -> Option<String> {
    let world = &ed.scene.world;
    let near = |q: Vec3| to_screen.project(q).is_some_and(|s| s.distance(p) < 8.0);
    for (e, probe) in world.query::<(engine::hecs::Entity, &ReflectionProbe)>().iter() {
        if near(probe.bake_position) {
            return ed.owner_name(e);
        }
    }
    for (e, _, g) in world
        .query::<(
            engine::hecs::Entity,
            &engine::components::Light,
            &engine::components::GlobalTransform,
        )>()
        .iter()
    {
        if near(g.0.w_axis.truncate()) {
            return ed.owner_name(e);
        }
    }
    let rect = to_screen.rect;
    let ndc = Vec2::new(
        (p.x - rect.left()) / rect.width() * 2.0 - 1.0,
        1.0 - (p.y - rect.top()) / rect.height() * 2.0,
    );
    let inverse = view.view_proj().inverse();
    let far = inverse.project_point3(ndc.extend(0.5));
    let dir = (far - view.position).normalize_or_zero();
    let mut best: Option<(f32, engine::hecs::Entity)> = None;
    for (e, mesh, g) in world
        .query::<(
            engine::hecs::Entity,
            &engine::components::MeshHandle,
            &engine::components::GlobalTransform,
        )>()
        .iter()
    {
        let bounds = ed.scene.assets.mesh(*mesh).bounds.transformed(&g.0);
        if let Some(t) = bounds.ray_entry(view.position, dir) {
            if best.is_none_or(|(b, _)| t < b) {
                best = Some((t, e));
            }
        }
    }
    best.and_then(|(_, e)| ed.owner_name(e))
}
