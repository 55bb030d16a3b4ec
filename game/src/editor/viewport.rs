//! The editor's 3D viewport: the rendered frame with wireframe gizmos (probe proxy and
//! influence boxes, bake points, lights, planar reflectors), the selection's handles
//! (`handles.rs`: move, rotate, scale, a probe's box faces and bake point), and picking
//! an entity with a click. Input: the
//! `Editor` and what the window loop rendered (`Viewport`); output: edits to the
//! document and the viewport's rectangle, for the next frame's render size.

use super::create::{Gaze, NewObject};
use super::handles;
use super::screen::{pointer_ray, ScreenProjection};
use super::state::Editor;
use engine::components::{LightKind, ReflectionProbe};
use engine::glam::Vec3;
use engine::render::CameraView;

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
    /// The handle being dragged, if any.
    pub drag: Option<handles::Drag>,
    /// What the selection's handles do.
    pub tool: handles::Tool,
    /// In: the right button is held (the camera looks, and W/A/S/D fly).
    pub looking: bool,
    /// Out: put the viewport camera here (a camera path's key or scrubbed time).
    pub camera_request: Option<engine::components::Transform>,
    /// Where the viewport was last right-clicked (its Add here menu places there).
    pub context_at: Option<egui::Pos2>,
}

pub(super) fn viewport_ui(ui: &mut egui::Ui, ed: &mut Editor, viewport: &mut Viewport) {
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
    // The selection's handles: grab one to drag it (Ctrl snaps).
    handles::draw(&painter, ed, viewport.tool, viewport.drag.as_ref(), &view, &to_screen);
    if response.drag_started_by(egui::PointerButton::Primary) {
        // From where the button went down, not where the pointer had moved to when the
        // drag was recognised, so the handle stays under the pointer.
        let pressed = ui
            .input(|i| i.pointer.press_origin())
            .or(response.interact_pointer_pos());
        viewport.drag = pressed.and_then(|p| handles::grab(ed, viewport.tool, &view, &to_screen, p));
    }
    if let (Some(drag), Some(p)) = (&viewport.drag, response.interact_pointer_pos()) {
        if response.dragged_by(egui::PointerButton::Primary) {
            let snapping = ui.input(|i| i.modifiers.command);
            handles::apply(ed, drag, &view, rect, p, snapping);
        }
    }
    if response.drag_stopped() {
        viewport.drag = None;
        ed.doc.seal();
    }
    if response.clicked() {
        if let Some(p) = response.interact_pointer_pos() {
            ed.selected = pick(ed, &view, &to_screen, p);
        }
    }
    // A right click (without looking around) adds an object on the surface under it.
    if response.secondary_clicked() {
        viewport.context_at = response.interact_pointer_pos();
    }
    response.context_menu(|ui| {
        ui.label("Add here");
        for kind in NewObject::ALL {
            if ui.button(kind.label()).clicked() {
                let at = viewport.context_at.unwrap_or(rect.center());
                ed.add(kind, &Gaze::through(&view, rect, at));
                ui.close();
            }
        }
    });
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
    let (_, dir) = pointer_ray(view, to_screen.rect, p);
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
