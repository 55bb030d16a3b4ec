//! The editor's side panels under the inspector: render settings (every row of the
//! settings table the editor shows, `SETTINGS`), the debug views and images, and the
//! scene checks with their results. Input: the editor's settings, checks and viewport;
//! output: edits of the document's settings block, the viewport's debug view, check runs.

use super::document::EditGroup;
use super::state::{DebugImage, Editor};
use super::viewport::Viewport;
use super::widgets::{number, vec3};
use engine::settings::{DebugView, Kind, RenderSettings, Setting, SETTINGS};

/// The settings the table marks for the editor (`engine::settings::SETTINGS`), each as
/// the widget its type asks for, named by its label.
pub(super) fn render_settings(ui: &mut egui::Ui, ed: &mut Editor) {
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
pub(super) fn checks_panel(ui: &mut egui::Ui, ed: &mut Editor, viewport: &Viewport) {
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

pub(super) fn debug_views(ui: &mut egui::Ui, ed: &mut Editor, viewport: &Viewport) {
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
                for (_, p) in engine::components::scene_probes(&ed.scene.world) {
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
