//! Where a view is seen from: a camera's view and projection matrices and its position,
//! made from a camera entity (or by a pass that views the scene from elsewhere: a mirror,
//! a cube face). Input: a `Camera` and its world transform, or the matrices; output:
//! [`CameraView`]. Below every pass, so any of them may take one.

use crate::components::{Camera, GlobalTransform};
use glam::{Mat4, Vec3};
use hecs::{Entity, World};

/// Where a frame is seen from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraView {
    pub view: Mat4,
    pub proj: Mat4,
    pub position: Vec3,
}

impl CameraView {
    pub fn new(camera: &Camera, global: &GlobalTransform, aspect: f32) -> Self {
        // Cameras are not scaled: take rotation and translation only.
        let (_, rotation, position) = global.0.to_scale_rotation_translation();
        let view = Mat4::from_rotation_translation(rotation, position).inverse();
        CameraView {
            view,
            proj: camera.projection(aspect),
            position,
        }
    }

    /// The view of camera entity `entity` in `world`.
    pub fn of_entity(world: &World, entity: Entity, aspect: f32) -> Option<Self> {
        let mut q = world.query_one::<(&Camera, &GlobalTransform)>(entity);
        q.get().ok().map(|(c, g)| CameraView::new(c, g, aspect))
    }

    pub fn view_proj(&self) -> Mat4 {
        self.proj * self.view
    }
}
