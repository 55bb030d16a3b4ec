//! Bounding volumes: the axis-aligned box every mesh, draw and scene is bounded by, its
//! union, growth, overlap and transform. Input: points and matrices; output: boxes. The
//! bottom layer of the engine: components, assets and the renderer build on it.

use glam::{Mat4, Vec3};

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
