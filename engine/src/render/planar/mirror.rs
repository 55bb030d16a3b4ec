//! The geometry of a planar view: a reflector's plane, the camera mirrored about it with
//! an oblique near plane, the reflector's outline as the camera sees it (its footprint:
//! area and pixel bounds, clipped to the view), and the part of the reflection target a
//! view renders (its rect on the full view's grid) with the projection cropped to it.
//!
//! Inputs: the camera, the reflector's world matrix and flat local bounds, the view's
//! size and the reflector's `resolution_scale`. Outputs: [`Plane`], [`mirrored_view`],
//! [`Footprint`], [`ViewRect`]. CPU only.

use crate::render::camera::CameraView;
use glam::{Mat4, UVec2, Vec2, Vec3, Vec4};

/// A reflector's plane in world space: points `p` with `normal·p = offset`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    pub normal: Vec3,
    pub offset: f32,
}

impl Plane {
    pub fn from_point_normal(point: Vec3, normal: Vec3) -> Self {
        let normal = normal.normalize();
        Plane {
            normal,
            offset: normal.dot(point),
        }
    }

    pub fn signed_distance(&self, p: Vec3) -> f32 {
        self.normal.dot(p) - self.offset
    }

    /// The reflection about this plane, as an affine matrix.
    pub fn reflection(&self) -> Mat4 {
        let n = self.normal;
        let d = self.offset;
        Mat4::from_cols(
            Vec4::new(1.0 - 2.0 * n.x * n.x, -2.0 * n.y * n.x, -2.0 * n.z * n.x, 0.0),
            Vec4::new(-2.0 * n.x * n.y, 1.0 - 2.0 * n.y * n.y, -2.0 * n.z * n.y, 0.0),
            Vec4::new(-2.0 * n.x * n.z, -2.0 * n.y * n.z, 1.0 - 2.0 * n.z * n.z, 0.0),
            Vec4::new(2.0 * d * n.x, 2.0 * d * n.y, 2.0 * d * n.z, 1.0),
        )
    }
}

/// The mirrored view of `camera` about `plane`, its projection made oblique so the near
/// plane is the reflector's plane (clip z >= 0 exactly on the reflected side).
pub fn mirrored_view(camera: &CameraView, plane: &Plane) -> CameraView {
    let view = camera.view * plane.reflection();
    // The plane in mirrored view space, oriented so the camera's side of the mirror
    // (which the mirrored camera looks through) is positive: the visible side.
    let world_plane = Vec4::new(plane.normal.x, plane.normal.y, plane.normal.z, -plane.offset);
    let side = if plane.signed_distance(camera.position) >= 0.0 {
        1.0
    } else {
        -1.0
    };
    let c = view.inverse().transpose() * (world_plane * side);
    // Lengyel for depth in [0, 1]: replace the z row with the clip plane scaled so the far
    // plane still passes through the frustum corner opposite the near plane.
    let proj = camera.proj;
    let q = proj.inverse() * Vec4::new(c.x.signum(), c.y.signum(), 1.0, 1.0);
    let row3 = c * (proj.row(3).dot(q) / c.dot(q));
    let mut rows = [proj.row(0), proj.row(1), row3, proj.row(3)];
    if !rows[2].is_finite() {
        rows[2] = proj.row(2);
    }
    let oblique = Mat4::from_cols(rows[0], rows[1], rows[2], rows[3]).transpose();
    CameraView {
        view,
        proj: oblique,
        position: plane.reflection().transform_point3(camera.position),
    }
}

/// A reflector's surface as the camera sees it: its outline clipped to the view volume,
/// in the view's pixels (x right, y down).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Footprint {
    /// The clipped outline's area in pixels: how much of the screen the mirror covers.
    pub area: f32,
    pub min: Vec2,
    pub max: Vec2,
}

/// The footprint of the convex world-space polygon `outline` in the view `view_proj` of
/// `size` pixels, or None when no part of it is in the view volume. The polygon is
/// clipped in homogeneous clip space (wgpu's: depth 0..w), so corners behind the camera
/// are cut where they cross the near plane rather than projected through it.
pub fn footprint(outline: &[Vec3], view_proj: &Mat4, size: (u32, u32)) -> Option<Footprint> {
    let mut polygon: Vec<Vec4> = outline.iter().map(|p| *view_proj * p.extend(1.0)).collect();
    // Each bound as the signed distance d(v) >= 0 inside.
    let bounds: [fn(Vec4) -> f32; 6] = [
        |v| v.w + v.x,
        |v| v.w - v.x,
        |v| v.w + v.y,
        |v| v.w - v.y,
        |v| v.z,
        |v| v.w - v.z,
    ];
    for inside in bounds {
        let mut clipped = Vec::with_capacity(polygon.len() + 1);
        for (i, &a) in polygon.iter().enumerate() {
            let b = polygon[(i + 1) % polygon.len()];
            let (da, db) = (inside(a), inside(b));
            if da >= 0.0 {
                clipped.push(a);
            }
            if (da >= 0.0) != (db >= 0.0) {
                clipped.push(a + (b - a) * (da / (da - db)));
            }
        }
        polygon = clipped;
        if polygon.len() < 3 {
            return None;
        }
    }
    let (w, h) = (size.0 as f32, size.1 as f32);
    let pixels: Vec<Vec2> = polygon
        .iter()
        .map(|v| Vec2::new((v.x / v.w * 0.5 + 0.5) * w, (0.5 - v.y / v.w * 0.5) * h))
        .collect();
    let area = 0.5
        * pixels
            .iter()
            .zip(pixels.iter().cycle().skip(1))
            .map(|(a, b)| a.perp_dot(*b))
            .sum::<f32>()
            .abs();
    let min = pixels.iter().fold(Vec2::splat(f32::INFINITY), |m, p| m.min(*p));
    let max = pixels.iter().fold(Vec2::splat(f32::NEG_INFINITY), |m, p| m.max(*p));
    Some(Footprint { area, min, max })
}

/// The part of a reflection target one planar view renders: pixels `origin..origin +
/// size` of the grid the whole view would have at the reflector's scale. Rendering only
/// the rect shades only what the mirror can show, at the same sample positions the whole
/// view would use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ViewRect {
    /// The whole view's pixels at the reflector's scale.
    pub grid: UVec2,
    pub origin: UVec2,
    pub size: UVec2,
}

impl ViewRect {
    /// The whole view of `view_size` pixels at `scale`: the grid the reflection target
    /// had before views were cropped.
    pub fn grid(view_size: (u32, u32), scale: f32) -> UVec2 {
        crate::render::scale::render_size(view_size, scale).into()
    }

    /// The rect of the `scale` grid that holds `footprint` (in `view_size` pixels), with
    /// a margin: a camera pixel partly on the mirror is shaded at its centre, which may
    /// lie up to a pixel outside the outline, and the lookup is bilinear.
    pub fn around(footprint: &Footprint, view_size: (u32, u32), scale: f32) -> ViewRect {
        let grid = Self::grid(view_size, scale);
        let per_pixel = grid.as_vec2() / Vec2::new(view_size.0 as f32, view_size.1 as f32);
        let margin = per_pixel.ceil() + 1.0;
        let lo = (footprint.min * per_pixel - margin).floor().max(Vec2::ZERO);
        let hi = (footprint.max * per_pixel + margin).ceil().min(grid.as_vec2());
        let origin = lo.as_uvec2().min(grid - 1);
        let size = (hi.as_uvec2().max(origin + 1)) - origin;
        ViewRect { grid, origin, size }
    }

    /// Maps the whole view's clip space onto the rect's: a projection followed by this
    /// draws into a `size` viewport what the whole view draws in the rect, pixel for
    /// pixel. Depth is untouched, so an oblique near plane stays where it was.
    pub fn crop(&self) -> Mat4 {
        let grid = self.grid.as_vec2();
        let (lo, hi) = (self.origin.as_vec2(), (self.origin + self.size).as_vec2());
        // The rect in the whole view's NDC (y up, pixel rows down).
        let x = (2.0 * lo.x / grid.x - 1.0, 2.0 * hi.x / grid.x - 1.0);
        let y = (1.0 - 2.0 * hi.y / grid.y, 1.0 - 2.0 * lo.y / grid.y);
        let (cx, hx) = ((x.0 + x.1) * 0.5, (x.1 - x.0) * 0.5);
        let (cy, hy) = ((y.0 + y.1) * 0.5, (y.1 - y.0) * 0.5);
        Mat4::from_cols(
            Vec4::new(1.0 / hx, 0.0, 0.0, 0.0),
            Vec4::new(0.0, 1.0 / hy, 0.0, 0.0),
            Vec4::Z,
            Vec4::new(-cx / hx, -cy / hy, 0.0, 1.0),
        )
    }

    /// How a fragment at camera pixel `p` finds its texel in a target layer of `layer`
    /// texels: `uv = p * scale + offset`.
    pub fn lookup(&self, view_size: (u32, u32), layer: UVec2) -> (Vec2, Vec2) {
        let layer = layer.as_vec2();
        let per_pixel = self.grid.as_vec2() / Vec2::new(view_size.0 as f32, view_size.1 as f32);
        (per_pixel / layer, -self.origin.as_vec2() / layer)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera() -> CameraView {
        CameraView {
            view: glam::camera::rh::view::look_to_mat4(Vec3::new(0.0, 1.0, 4.0), Vec3::new(0.0, -1.0, -4.0), Vec3::Y),
            proj: glam::camera::rh::proj::directx::perspective(60f32.to_radians(), 1.5, 0.1, 50.0),
            position: Vec3::new(0.0, 1.0, 4.0),
        }
    }

    fn floor(half: f32) -> [Vec3; 4] {
        [
            Vec3::new(-half, 0.0, -half),
            Vec3::new(half, 0.0, -half),
            Vec3::new(half, 0.0, half),
            Vec3::new(-half, 0.0, half),
        ]
    }

    #[test]
    fn a_footprint_is_the_projected_outline_clipped_to_the_view() {
        let c = camera();
        let size = (300, 200);
        // A small floor patch in front: all of it in view; its area is what the
        // projected corners enclose.
        let small = footprint(&floor(0.5), &c.view_proj(), size).unwrap();
        assert!(small.area > 100.0 && small.area < 300.0 * 200.0);
        assert!(small.min.x > 0.0 && small.max.x < 300.0);
        // A floor reaching behind the camera is cut at the near plane: its footprint
        // stays inside the screen and covers much of its lower half.
        let big = footprint(&floor(100.0), &c.view_proj(), size).unwrap();
        assert!(big.min.cmpge(Vec2::splat(-1e-3)).all() && big.max.cmple(Vec2::new(300.001, 200.001)).all());
        assert!(big.area > 0.4 * 300.0 * 200.0, "{big:?}");
        // Behind the camera: nothing.
        let behind: Vec<Vec3> = floor(0.5).iter().map(|p| *p + Vec3::new(0.0, 0.0, 10.0)).collect();
        assert_eq!(footprint(&behind, &c.view_proj(), size), None);
    }

    #[test]
    fn a_cropped_view_puts_each_point_on_the_pixel_the_whole_view_does() {
        let c = camera();
        let size = (300, 200);
        let fp = footprint(&floor(0.5), &c.view_proj(), size).unwrap();
        for scale in [0.5, 1.0, 2.0] {
            let rect = ViewRect::around(&fp, size, scale);
            let grid = rect.grid.as_vec2();
            let crop = rect.crop() * c.view_proj();
            for p in [Vec3::new(0.2, 0.0, 0.1), Vec3::new(-0.4, 0.0, 0.4), Vec3::ZERO] {
                let whole = c.view_proj().project_point3(p);
                let cropped = crop.project_point3(p);
                let whole_px = Vec2::new((whole.x * 0.5 + 0.5) * grid.x, (0.5 - whole.y * 0.5) * grid.y);
                let in_rect = Vec2::new(
                    (cropped.x * 0.5 + 0.5) * rect.size.x as f32,
                    (0.5 - cropped.y * 0.5) * rect.size.y as f32,
                );
                assert!(
                    (whole_px - rect.origin.as_vec2() - in_rect).abs().max_element() < 1e-3,
                    "scale {scale}: {whole_px} vs {in_rect} + {}",
                    rect.origin
                );
                assert!((whole.z - cropped.z).abs() < 1e-6, "depth is kept");
            }
            // The lookup lands a camera pixel's centre on the same texel.
            let layer = rect.grid + 7;
            let (scale_uv, offset) = rect.lookup(size, layer);
            let centre = (fp.min + fp.max) * 0.5;
            let texel = (centre * scale_uv + offset) * layer.as_vec2();
            let expected = centre * grid / Vec2::new(300.0, 200.0) - rect.origin.as_vec2();
            assert!((texel - expected).abs().max_element() < 1e-3);
            // The footprint, with its margin, is inside the rect.
            let lo = fp.min * grid / Vec2::new(300.0, 200.0);
            let hi = fp.max * grid / Vec2::new(300.0, 200.0);
            assert!(lo.cmpge(rect.origin.as_vec2() + 1.0).all());
            assert!(hi.cmple((rect.origin + rect.size).as_vec2() - 1.0).all());
        }
    }
}
