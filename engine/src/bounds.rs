//! Bounding volumes: the axis-aligned box every mesh, draw and scene is bounded by, its
//! union, growth, overlap and transform, and the frustum of a view that culls them. Input:
//! points and matrices; output: boxes, and whether a box (or the hull of points) can
//! reach a view. The bottom layer of the engine: components, assets and the renderer
//! build on it.

use glam::{Mat4, Vec3, Vec4};

/// Axis-aligned bounds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    pub min: Vec3,
    pub max: Vec3,
}

impl Aabb {
    pub const EMPTY: Aabb = Aabb {
        min: Vec3::splat(f32::INFINITY),
        max: Vec3::splat(f32::NEG_INFINITY),
    };

    pub fn is_empty(&self) -> bool {
        self.min.cmpgt(self.max).any()
    }
    pub fn grow(&mut self, p: Vec3) {
        self.min = self.min.min(p);
        self.max = self.max.max(p);
    }
    pub fn union(&self, other: &Aabb) -> Aabb {
        Aabb {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }
    pub fn center(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }
    /// The box grown by `margin` on every side.
    pub fn grown(&self, margin: f32) -> Aabb {
        Aabb {
            min: self.min - Vec3::splat(margin),
            max: self.max + Vec3::splat(margin),
        }
    }
    /// The box both boxes hold (empty when they do not overlap).
    pub fn intersection(&self, other: &Aabb) -> Aabb {
        Aabb {
            min: self.min.max(other.min),
            max: self.max.min(other.max),
        }
    }

    /// Whether `p` is inside the box (faces included).
    pub fn contains(&self, p: Vec3) -> bool {
        p.cmpge(self.min).all() && p.cmple(self.max).all()
    }

    /// Whether the boxes overlap (touching counts).
    pub fn intersects(&self, other: &Aabb) -> bool {
        !self.is_empty() && !other.is_empty() && self.min.cmple(other.max).all() && other.min.cmple(self.max).all()
    }
    pub fn corners(&self) -> [Vec3; 8] {
        let (a, b) = (self.min, self.max);
        [
            Vec3::new(a.x, a.y, a.z),
            Vec3::new(b.x, a.y, a.z),
            Vec3::new(a.x, b.y, a.z),
            Vec3::new(b.x, b.y, a.z),
            Vec3::new(a.x, a.y, b.z),
            Vec3::new(b.x, a.y, b.z),
            Vec3::new(a.x, b.y, b.z),
            Vec3::new(b.x, b.y, b.z),
        ]
    }
    /// Distance along the ray (`dir` need not be unit; `t` is in its units) to where it
    /// enters the box, 0 if it starts inside, or None if it misses (slab test).
    pub fn ray_entry(&self, origin: Vec3, dir: Vec3) -> Option<f32> {
        let inv = dir.recip();
        let (t1, t2) = ((self.min - origin) * inv, (self.max - origin) * inv);
        let near = t1.min(t2).max_element();
        let far = t1.max(t2).min_element();
        (near <= far && far >= 0.0).then_some(near.max(0.0))
    }

    /// Bounds of this box after an affine transform (conservative: transforms the corners).
    pub fn transformed(&self, m: &Mat4) -> Aabb {
        let mut out = Aabb::EMPTY;
        if !self.is_empty() {
            for c in self.corners() {
                out.grow(m.transform_point3(c));
            }
        }
        out
    }
}

/// The volume a view-projection matrix sees: its clip volume (wgpu's, depth in [0, 1]) as
/// planes in world space, each kept where `plane · (p, 1) >= 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frustum {
    planes: [Vec4; 6],
}

impl Frustum {
    /// The bounds of the volume `view_proj` sees: its eight clip-volume corners brought
    /// back to world space.
    pub fn bounds_of(view_proj: &Mat4) -> Aabb {
        let mut out = Aabb::EMPTY;
        for corner in Self::corners_of(view_proj) {
            out.grow(corner);
        }
        out
    }

    /// The eight corners of the clip volume `view_proj` sees, in world space (its convex
    /// hull, for [`Frustum::intersects_hull`]).
    pub fn corners_of(view_proj: &Mat4) -> [Vec3; 8] {
        let inverse = view_proj.inverse();
        std::array::from_fn(|i| {
            let (x, y, z) = ([-1.0, 1.0][i & 1], [-1.0, 1.0][(i >> 1) & 1], [0.0, 1.0][i >> 2]);
            inverse.project_point3(Vec3::new(x, y, z))
        })
    }

    /// This frustum with every plane moved `margin` outward: it keeps every point within
    /// `margin` of what this one keeps.
    pub fn grown(&self, margin: f32) -> Frustum {
        Frustum {
            planes: self.planes.map(|p| p + Vec4::new(0.0, 0.0, 0.0, margin)),
        }
    }

    /// The frustum of `view_proj` (any projection: perspective, orthographic, or oblique
    /// like the planar mirror's, whose near plane is the mirror). Planes come from the
    /// matrix's rows (Gribb and Hartmann): −w ≤ x, y ≤ w and 0 ≤ z ≤ w.
    pub fn from_view_proj(view_proj: &Mat4) -> Frustum {
        let m = view_proj.transpose();
        let (x, y, z, w) = (m.x_axis, m.y_axis, m.z_axis, m.w_axis);
        let planes = [w + x, w - x, w + y, w - y, z, w - z].map(|p| {
            // Normalised so distances are in world units; a degenerate plane (an infinite
            // far plane) keeps everything.
            let len = p.truncate().length();
            if len > 0.0 {
                p / len
            } else {
                Vec4::new(0.0, 0.0, 0.0, 1.0)
            }
        });
        Frustum { planes }
    }

    /// Whether `b` may be seen: false only when the box lies wholly outside one plane
    /// (conservative: a box beside a corner of the frustum may be kept).
    pub fn intersects(&self, b: &Aabb) -> bool {
        if b.is_empty() {
            return false;
        }
        self.planes.iter().all(|p| {
            let n = p.truncate();
            // The box's corner furthest along the plane's normal.
            let far = Vec3::select(n.cmpge(Vec3::ZERO), b.max, b.min);
            n.dot(far) + p.w >= 0.0
        })
    }

    /// Whether the convex hull of `points` may be seen (false only when all of them lie
    /// outside one plane). A shadow caster's swept volume is tested this way.
    pub fn intersects_hull(&self, points: &[Vec3]) -> bool {
        !points.is_empty()
            && self
                .planes
                .iter()
                .all(|p| points.iter().any(|q| p.truncate().dot(*q) + p.w >= 0.0))
    }
}

/// Boxes and views the culling tests share.
#[cfg(test)]
pub(crate) mod test_views {
    use super::*;

    pub fn unit_box_at(c: Vec3) -> Aabb {
        Aabb {
            min: c - Vec3::splat(0.5),
            max: c + Vec3::splat(0.5),
        }
    }

    /// A camera at the origin looking down −z, 90° vertical field, square, near 0.1, far
    /// `far`.
    pub fn camera(far: f32) -> Frustum {
        let proj = glam::camera::rh::proj::directx::perspective(90f32.to_radians(), 1.0, 0.1, far);
        Frustum::from_view_proj(&proj)
    }
}

#[cfg(test)]
mod tests {
    use super::test_views::unit_box_at;
    use super::*;

    fn camera() -> Frustum {
        super::test_views::camera(10.0)
    }

    #[test]
    fn boxes_outside_are_culled_and_boxes_straddling_an_edge_kept() {
        let f = camera();
        assert!(f.intersects(&unit_box_at(Vec3::new(0.0, 0.0, -5.0))), "in front");
        assert!(!f.intersects(&unit_box_at(Vec3::new(0.0, 0.0, 5.0))), "behind");
        assert!(!f.intersects(&unit_box_at(Vec3::new(0.0, 0.0, -11.0))), "past far");
        // The right plane is x = −z: the box reaches z = −5.5, where the edge is at x = 5.5.
        assert!(!f.intersects(&unit_box_at(Vec3::new(6.1, 0.0, -5.0))), "just outside");
        assert!(f.intersects(&unit_box_at(Vec3::new(5.4, 0.0, -5.0))), "straddling");
        assert!(!f.intersects(&unit_box_at(Vec3::new(0.0, -6.1, -5.0))), "below");
        assert!(!f.intersects(&Aabb::EMPTY));
    }

    #[test]
    fn a_hull_is_kept_when_any_point_reaches_the_view() {
        let f = camera();
        let behind = Vec3::new(0.0, 0.0, 3.0);
        assert!(!f.intersects_hull(&[behind]));
        // Swept from behind the camera to in front of it, the hull crosses the view.
        assert!(f.intersects_hull(&[behind, Vec3::new(0.0, 0.0, -3.0)]));
        // Two points outside different planes: their segment crosses the view.
        assert!(f.intersects_hull(&[Vec3::new(-6.0, 0.0, -5.0), Vec3::new(6.0, 0.0, -5.0)]));
    }

    #[test]
    fn an_orthographic_frustum_is_its_box() {
        let proj = glam::camera::rh::proj::directx::orthographic(-1.0, 1.0, -1.0, 1.0, 0.0, 4.0);
        let f = Frustum::from_view_proj(&proj);
        assert!(f.intersects(&unit_box_at(Vec3::new(1.4, 0.0, -2.0))));
        assert!(!f.intersects(&unit_box_at(Vec3::new(1.6, 0.0, -2.0))));
        assert!(!f.intersects(&unit_box_at(Vec3::new(0.0, 0.0, -4.6))));
    }
}
