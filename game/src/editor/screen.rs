//! The viewport's geometry, below the panels that draw in it and the handles that drag
//! in it: the editor camera's lens, world points to the viewport's pixels
//! ([`ScreenProjection`], with the segments and boxes the gizmos draw) and the pointer
//! back to a world ray ([`pointer_ray`]). Input: the camera's view and the viewport's
//! rectangle; output: screen points and world rays.

use engine::components::OrientedBox;
use engine::glam::{Mat4, Vec2, Vec3};
use engine::render::CameraView;

/// The lens of the editor's viewport camera.
pub(super) fn viewport_camera() -> engine::components::Camera {
    engine::components::Camera {
        name: "editor".into(),
        fov_y_deg: 60.0,
        near: 0.05,
        far: 500.0,
    }
}

/// World → points inside the viewport rectangle.
pub(super) struct ScreenProjection {
    pub(super) view_proj: Mat4,
    pub(super) rect: egui::Rect,
}

impl ScreenProjection {
    pub(super) fn project(&self, p: Vec3) -> Option<egui::Pos2> {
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
    pub(super) fn segment(&self, painter: &egui::Painter, a: Vec3, b: Vec3, stroke: egui::Stroke) {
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

    pub(super) fn oriented_box(&self, painter: &egui::Painter, b: &OrientedBox, stroke: egui::Stroke) {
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

/// The world ray under the pointer at `p` in the viewport `rect`: origin and unit
/// direction.
pub(super) fn pointer_ray(view: &CameraView, rect: egui::Rect, p: egui::Pos2) -> (Vec3, Vec3) {
    let ndc = Vec2::new(
        (p.x - rect.left()) / rect.width() * 2.0 - 1.0,
        1.0 - (p.y - rect.top()) / rect.height() * 2.0,
    );
    let far = view.view_proj().inverse().project_point3(ndc.extend(0.5));
    (view.position, (far - view.position).normalize_or_zero())
}
