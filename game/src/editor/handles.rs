//! The viewport's handles on the selection: move (axis arrows), rotate (a ring about
//! each world axis) and scale (an axis line in the entity's own frame, with a square
//! tip), switched by W, E and R; and for a probe, a square on each face of its proxy box
//! and of its influence box, dragged face by face (the opposite face stays), and its bake
//! point, dragged in the view's plane. Holding Ctrl snaps: 0.25 m, 15°, 0.1 scale.
//!
//! Input: the editor, the camera that rendered the viewport and the pointer; output:
//! edits of the selected entity (of its previewed switch state's transform, when it is
//! previewed in a state with a transform of its own). A drag keeps the entity as it was when the drag began
//! and sets the result from the pointer's whole travel each frame, so snapping is exact
//! and the whole drag is one undo step (the document's group ends when it is let go).

use super::document::Field;
use super::screen::{pointer_ray, ScreenProjection};
use super::state::Editor;
use engine::glam::{EulerRot, Quat, Vec2, Vec3};
use engine::render::CameraView;
use engine::scene::{BoxDesc, EntityDesc, TransformDesc};

/// Snapping steps with Ctrl held.
pub const SNAP_METRES: f32 = 0.25;
pub const SNAP_DEGREES: f32 = 15.0;
pub const SNAP_SCALE: f32 = 0.1;
/// How near (points) the pointer must be to grab a handle.
const GRAB_POINTS: f32 = 10.0;
/// Smallest box size or scale a drag leaves.
const MIN_SIZE: f32 = 0.05;

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Tool {
    #[default]
    Move,
    Rotate,
    Scale,
}

impl Tool {
    pub const ALL: [Tool; 3] = [Tool::Move, Tool::Rotate, Tool::Scale];

    pub fn label(self) -> &'static str {
        match self {
            Tool::Move => "Move (W)",
            Tool::Rotate => "Rotate (E)",
            Tool::Scale => "Scale (R)",
        }
    }
}

/// One handle of the selection.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Handle {
    /// The tool's handle along (or, rotating, about) axis 0, 1 or 2.
    Axis(Tool, usize),
    /// A face of the probe's proxy box (−X, +X, −Y, +Y, −Z, +Z in its frame).
    ProxyFace(usize),
    /// A face of the probe's influence box.
    InfluenceFace(usize),
    BakePoint,
}

/// A drag in progress: the handle, the entity when it began, where the pointer began,
/// and the handle's on-screen direction for one metre then.
#[derive(Clone, Debug)]
pub struct Drag {
    pub handle: Handle,
    start: EntityDesc,
    pointer: egui::Pos2,
    /// The screen vector of one unit along the handle.
    per_unit: egui::Vec2,
}

const AXIS_COLORS: [egui::Color32; 3] = [
    egui::Color32::from_rgb(230, 70, 70),
    egui::Color32::from_rgb(90, 210, 90),
    egui::Color32::from_rgb(80, 140, 255),
];
const PROXY_COLOR: egui::Color32 = egui::Color32::from_rgb(80, 220, 255);
const INFLUENCE_COLOR: egui::Color32 = egui::Color32::from_rgb(40, 150, 200);

fn rotation_of(desc: &EntityDesc) -> Quat {
    desc.transform.to_transform().rotation
}

fn snap(value: f32, step: f32, on: bool) -> f32 {
    if on {
        (value / step).round() * step
    } else {
        value
    }
}

/// The world length of the axis handles: about a tenth of the view high.
fn handle_length(origin: Vec3, view: &CameraView) -> f32 {
    (origin - view.position).length().max(0.5) * 0.12
}

/// A box's face centres and outward normals in world space, by side.
fn faces(center: Vec3, rotation: Quat, size: Vec3) -> [(Vec3, Vec3); 6] {
    std::array::from_fn(|side| {
        let (axis, sign) = (side / 2, if side % 2 == 0 { -1.0 } else { 1.0 });
        let normal = rotation * (Vec3::AXES[axis] * sign);
        (center + normal * size[axis] * 0.5, normal)
    })
}

/// The probe's influence box as a description: its own, or the proxy grown by the
/// margin (what the scene builds when it has none).
fn influence_of(desc: &EntityDesc) -> Option<BoxDesc> {
    let probe = desc.probe.as_ref()?;
    Some(probe.influence.unwrap_or(BoxDesc {
        center: desc.transform.translation,
        size: desc.transform.scale.map(|s| s + 2.0 * probe.blend_margin),
        rotation_deg: desc.transform.rotation_deg,
    }))
}

fn box_rotation(b: &BoxDesc) -> Quat {
    let [p, y, r] = b.rotation_deg.map(f32::to_radians);
    Quat::from_euler(EulerRot::YXZ, y, p, r)
}

/// Each handle of the selection with its screen anchor (origin) and the screen vector
/// of one unit along it (none for rings and the bake point, which use other geometry).
fn handles(
    ed: &Editor,
    tool: Tool,
    view: &CameraView,
    to_screen: &ScreenProjection,
) -> Vec<(Handle, egui::Pos2, egui::Vec2)> {
    let Some(index) = ed.selected_index() else {
        return Vec::new();
    };
    let desc = &ed.handle_target(index);
    let mut out = Vec::new();
    let origin = Vec3::from(desc.transform.translation);
    let turnable = desc.transform.look_at.is_none();
    let length = handle_length(origin, view);
    if let Some(o) = to_screen.project(origin) {
        for axis in 0..3 {
            let direction = match tool {
                Tool::Scale => rotation_of(desc) * Vec3::AXES[axis],
                _ => Vec3::AXES[axis],
            };
            if tool != Tool::Move && !turnable {
                continue; // it looks at a point: its rotation is that
            }
            if let Some(tip) = to_screen.project(origin + direction * length) {
                out.push((Handle::Axis(tool, axis), o, (tip - o) / length));
            }
        }
    }
    // Box faces and the bake point of a probe without a parent (its box is in world
    // space).
    if desc.probe.is_some() && desc.parent.is_none() {
        let proxy = faces(origin, rotation_of(desc), Vec3::from(desc.transform.scale));
        let influence = influence_of(desc).expect("a probe");
        let influence_faces = faces(influence.center.into(), box_rotation(&influence), influence.size.into());
        for (handle, (centre, normal)) in (0..6)
            .map(Handle::ProxyFace)
            .zip(proxy)
            .chain((0..6).map(Handle::InfluenceFace).zip(influence_faces))
        {
            let length = handle_length(centre, view);
            if let (Some(a), Some(b)) = (to_screen.project(centre), to_screen.project(centre + normal * length)) {
                out.push((handle, a, (b - a) / length));
            }
        }
        let bake = desc
            .probe
            .as_ref()
            .and_then(|p| p.bake_point)
            .unwrap_or(desc.transform.translation);
        if let Some(p) = to_screen.project(bake.into()) {
            out.push((Handle::BakePoint, p, egui::Vec2::ZERO));
        }
    }
    out
}

/// The ring about world `axis` through `origin` (radius `length`) on screen.
fn ring_points(origin: Vec3, axis: usize, length: f32, to_screen: &ScreenProjection) -> Vec<egui::Pos2> {
    let (u, v) = (Vec3::AXES[(axis + 1) % 3], Vec3::AXES[(axis + 2) % 3]);
    (0..=48)
        .filter_map(|k| {
            let a = k as f32 / 48.0 * std::f32::consts::TAU;
            to_screen.project(origin + (u * a.cos() + v * a.sin()) * length)
        })
        .collect()
}

pub fn distance_to_segment(p: egui::Pos2, a: egui::Pos2, b: egui::Pos2) -> f32 {
    let (p, a, b) = (Vec2::new(p.x, p.y), Vec2::new(a.x, a.y), Vec2::new(b.x, b.y));
    let ab = b - a;
    let t = ((p - a).dot(ab) / ab.length_squared().max(1e-6)).clamp(0.0, 1.0);
    (a + ab * t).distance(p)
}

/// Draws the selection's handles (the dragged one thicker).
pub fn draw(
    painter: &egui::Painter,
    ed: &Editor,
    tool: Tool,
    drag: Option<&Drag>,
    view: &CameraView,
    to_screen: &ScreenProjection,
) {
    let Some(index) = ed.selected_index() else { return };
    let origin = Vec3::from(ed.handle_target(index).transform.translation);
    let length = handle_length(origin, view);
    for (handle, anchor, per_unit) in handles(ed, tool, view, to_screen) {
        let width = if drag.is_some_and(|d| d.handle == handle) {
            5.0
        } else {
            3.0
        };
        match handle {
            Handle::Axis(Tool::Move, axis) => {
                painter.arrow(anchor, per_unit * length, egui::Stroke::new(width, AXIS_COLORS[axis]));
            }
            Handle::Axis(Tool::Scale, axis) => {
                let tip = anchor + per_unit * length;
                painter.line_segment([anchor, tip], egui::Stroke::new(width, AXIS_COLORS[axis]));
                painter.rect_filled(
                    egui::Rect::from_center_size(tip, egui::vec2(9.0, 9.0)),
                    0.0,
                    AXIS_COLORS[axis],
                );
            }
            Handle::Axis(Tool::Rotate, axis) => {
                let points = ring_points(origin, axis, length, to_screen);
                painter.add(egui::Shape::line(
                    points,
                    egui::Stroke::new(width * 0.7, AXIS_COLORS[axis]),
                ));
            }
            Handle::ProxyFace(_) | Handle::InfluenceFace(_) => {
                let color = if matches!(handle, Handle::ProxyFace(_)) {
                    PROXY_COLOR
                } else {
                    INFLUENCE_COLOR
                };
                let side = if width > 3.0 { 11.0 } else { 8.0 };
                painter.rect_filled(egui::Rect::from_center_size(anchor, egui::vec2(side, side)), 1.0, color);
            }
            Handle::BakePoint => {
                painter.circle_stroke(
                    anchor,
                    if width > 3.0 { 10.0 } else { 8.0 },
                    egui::Stroke::new(2.0, PROXY_COLOR),
                );
            }
        }
    }
}

/// The handle under the pointer at `p`, as a new drag; faces and the bake point before
/// the tool's handles (they are small and lie on the box).
pub fn grab(ed: &Editor, tool: Tool, view: &CameraView, to_screen: &ScreenProjection, p: egui::Pos2) -> Option<Drag> {
    let index = ed.selected_index()?;
    let origin = Vec3::from(ed.handle_target(index).transform.translation);
    let length = handle_length(origin, view);
    let all = handles(ed, tool, view, to_screen);
    let distance = |handle: Handle, anchor: egui::Pos2, per_unit: egui::Vec2| match handle {
        Handle::Axis(Tool::Rotate, axis) => ring_points(origin, axis, length, to_screen)
            .windows(2)
            .map(|w| distance_to_segment(p, w[0], w[1]))
            .fold(f32::INFINITY, f32::min),
        Handle::Axis(..) => distance_to_segment(p, anchor, anchor + per_unit * length),
        _ => (p - anchor).length(),
    };
    let nearest = |axis_handles: bool| {
        all.iter()
            .filter(|(h, _, _)| matches!(h, Handle::Axis(..)) == axis_handles)
            .map(|&(h, a, u)| (h, a, u, distance(h, a, u)))
            .filter(|(.., d)| *d < GRAB_POINTS)
            .min_by(|a, b| a.3.total_cmp(&b.3))
    };
    let (handle, _, per_unit, _) = nearest(false).or_else(|| nearest(true))?;
    Some(Drag {
        handle,
        start: ed.handle_target(index),
        pointer: p,
        per_unit,
    })
}

/// The entity as the drag makes it with the pointer at `p` (`snapping` with Ctrl).
pub fn dragged(drag: &Drag, view: &CameraView, rect: egui::Rect, p: egui::Pos2, snapping: bool) -> EntityDesc {
    let mut desc = drag.start.clone();
    let travel = p - drag.pointer;
    // Units along the handle: the travel projected on its on-screen direction.
    let along = travel.dot(drag.per_unit) / drag.per_unit.length_sq().max(1e-6);
    let t = &mut desc.transform;
    match drag.handle {
        Handle::Axis(Tool::Move, axis) => {
            t.translation[axis] = drag.start.transform.translation[axis] + snap(along, SNAP_METRES, snapping);
        }
        Handle::Axis(Tool::Scale, axis) => {
            let start = drag.start.transform.scale[axis];
            // Dragging the tip out by the handle's length doubles the scale.
            let length = handle_length(Vec3::from(t.translation), view);
            let scaled = start * (1.0 + along / length);
            t.scale[axis] = snap(scaled, SNAP_SCALE, snapping).max(MIN_SIZE);
        }
        Handle::Axis(Tool::Rotate, axis) => {
            // Where the pointer's rays meet the ring's plane, as a turn about the axis
            // (screen angles would be skewed for a ring seen at a slant).
            let centre = Vec3::from(drag.start.transform.translation);
            let normal = Vec3::AXES[axis];
            let on_plane = |q: egui::Pos2| {
                let (o, d) = pointer_ray(view, rect, q);
                let facing = d.dot(normal);
                let t = (centre - o).dot(normal) / facing;
                (facing.abs() > 1e-3 && t > 0.0).then(|| o + d * t - centre)
            };
            if let (Some(a), Some(b)) = (on_plane(drag.pointer), on_plane(p)) {
                let turn = normal.dot(a.cross(b)).atan2(a.dot(b)).to_degrees();
                let degrees = snap(turn, SNAP_DEGREES, snapping);
                let rotation = Quat::from_axis_angle(normal, degrees.to_radians()) * rotation_of(&drag.start);
                t.rotation_deg = TransformDesc::rotation_deg_of(rotation);
            }
        }
        Handle::ProxyFace(side) => {
            let (axis, sign) = (side / 2, if side % 2 == 0 { -1.0 } else { 1.0 });
            let start = drag.start.transform.scale[axis];
            let size = (start + snap(along, SNAP_METRES, snapping)).max(MIN_SIZE);
            let shift = rotation_of(&drag.start) * (Vec3::AXES[axis] * sign * (size - start) * 0.5);
            t.scale[axis] = size;
            t.translation = (Vec3::from(drag.start.transform.translation) + shift).to_array();
        }
        Handle::InfluenceFace(side) => {
            let (axis, sign) = (side / 2, if side % 2 == 0 { -1.0 } else { 1.0 });
            let mut influence = influence_of(&drag.start).expect("a probe");
            let start = influence.size[axis];
            let size = (start + snap(along, SNAP_METRES, snapping)).max(MIN_SIZE);
            let shift = box_rotation(&influence) * (Vec3::AXES[axis] * sign * (size - start) * 0.5);
            influence.size[axis] = size;
            influence.center = (Vec3::from(influence.center) + shift).to_array();
            desc.probe.as_mut().expect("a probe").influence = Some(influence);
        }
        Handle::BakePoint => {
            // In the view's plane through the point: a point of travel is this many
            // metres at its depth.
            let probe = drag.start.probe.as_ref().expect("a probe");
            let start = Vec3::from(probe.bake_point.unwrap_or(drag.start.transform.translation));
            let camera = view.view.inverse();
            let depth = (start - view.position)
                .dot(camera.transform_vector3(Vec3::NEG_Z))
                .max(0.05);
            let metres_per_point = 2.0 * depth / (view.proj.y_axis.y * rect.height());
            let moved = start
                + (camera.transform_vector3(Vec3::X) * travel.x - camera.transform_vector3(Vec3::Y) * travel.y)
                    * metres_per_point;
            let moved = moved.to_array().map(|v| snap(v, SNAP_METRES, snapping));
            desc.probe.as_mut().expect("a probe").bake_point = Some(moved);
        }
    }
    desc
}

/// The field of the document a handle edits (an undo group).
pub fn field_of(handle: Handle) -> Field {
    match handle {
        Handle::Axis(..) | Handle::ProxyFace(_) => Field::Transform,
        Handle::InfluenceFace(_) | Handle::BakePoint => Field::Probe,
    }
}

/// Applies the drag with the pointer at `p` to the selected entity.
pub fn apply(ed: &mut Editor, drag: &Drag, view: &CameraView, rect: egui::Rect, p: egui::Pos2, snapping: bool) {
    let Some(index) = ed.selected_index() else { return };
    let desc = dragged(drag, view, rect, p, snapping);
    if desc != ed.handle_target(index) {
        ed.store_handle_edit(index, field_of(drag.handle), desc);
    }
}
