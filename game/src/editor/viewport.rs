//! The editor's 3D viewport: the rendered frame with wireframe gizmos (probe proxy and
//! influence boxes, bake points, lights, planar reflectors), a translate handle on the
//! selection that moves it along an axis, and picking an entity with a click. Input: the
//! `Editor` and what the window loop rendered (`Viewport`); output: edits to the
//! document and the viewport's rectangle, for the next frame's render size.

use super::document::Field;
use super::state::Editor;
use engine::components::{LightKind, OrientedBox, ReflectionProbe};
use engine::glam::{Mat4, Vec2, Vec3};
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
    /// The translate handle's axis being dragged, if any.
    pub dragging_axis: Option<usize>,
}

const AXIS_COLORS: [egui::Color32; 3] = [
    egui::Color32::from_rgb(230, 70, 70),
    egui::Color32::from_rgb(90, 210, 90),
    egui::Color32::from_rgb(80, 140, 255),
];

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
    ed.edit_entity(index, Field::Transform, desc);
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
