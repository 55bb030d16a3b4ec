//! Visibility: which of the frame's draws each view submits. Every view (the camera with
//! its depth prepass, the planar mirror's oblique view, each shadow map, each bake face)
//! draws only what its frustum can see; the camera also skips rooms no opening in view
//! leads to, and a shadow map the casters whose shadow cannot reach anything the camera
//! or the mirror sees. Also the part of the scene a view-fitted shadow map must cover.
//!
//! Inputs: the draws (their world bounds, kept by the transform system), the views'
//! matrices, the rooms the camera may see (`rooms.rs`). Output: per view, the indices of
//! the draws it submits and how many its culling skipped ([`ViewDraws`]); for the frame,
//! whether a draw is needed by any view at all (one no view needs gets no uniforms
//! written: [`FrameViews::needs`]). All tests are conservative: a box is culled only when
//! it lies wholly outside one plane.

use super::gpu_scene::DrawItem;
use super::room_view::RoomFilter;
use super::shadow_views::ShadowCulling;
use crate::bounds::{Aabb, Frustum};
use glam::Mat4;

/// How many draws a view submitted and how many its culling skipped (draws that its pass
/// leaves out by choice, like the mirror itself in the mirror's view, are in neither).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DrawCounts {
    pub submitted: u32,
    pub culled: u32,
}

impl std::ops::AddAssign for DrawCounts {
    fn add_assign(&mut self, other: DrawCounts) {
        self.submitted += other.submitted;
        self.culled += other.culled;
    }
}

/// The draws one view submits, as indices into the frame's draw list.
#[derive(Clone, Debug, Default)]
pub struct ViewDraws {
    indices: Vec<u32>,
    culled: u32,
}

impl ViewDraws {
    /// The draws that `select` picks (what the pass draws at all) and `visible` keeps
    /// (what its view can see).
    pub fn new(draws: &[DrawItem], select: impl Fn(&DrawItem) -> bool, visible: impl Fn(&DrawItem) -> bool) -> Self {
        let mut out = ViewDraws::default();
        for (i, d) in draws.iter().enumerate() {
            if !select(d) {
                continue;
            }
            if visible(d) {
                out.indices.push(i as u32);
            } else {
                out.culled += 1;
            }
        }
        out
    }

    /// The submitted draws of `draws` (the list these indices were made from), in order.
    pub fn iter<'a>(&'a self, draws: &'a [DrawItem]) -> impl Iterator<Item = &'a DrawItem> + Clone + 'a {
        self.indices.iter().map(move |&i| &draws[i as usize])
    }

    pub fn counts(&self) -> DrawCounts {
        DrawCounts {
            submitted: self.indices.len() as u32,
            culled: self.culled,
        }
    }

    /// Counts `n` more draws as culled: draws this view would have drawn that no view
    /// needed, left out of the frame's list before this view was made.
    pub fn add_culled(&mut self, n: u32) {
        self.culled += n;
    }
}

/// The part of `scene` (the scene's bounds) the views `view_projs` (the camera's, the
/// mirror's) can see: the scene cut to the bounds of each view's volume. What a shadow
/// map fitted to the view must cover. (No per-draw work, and the same with culling on or
/// off, so the fit and the picture do not change with culling.)
pub fn seen_part(scene: &Aabb, view_projs: &[Mat4]) -> Aabb {
    view_projs
        .iter()
        .map(|vp| scene.intersection(&Frustum::bounds_of(vp)))
        .filter(|b| !b.is_empty())
        .fold(Aabb::EMPTY, |out, b| out.union(&b))
}

/// The frame's views as culling sees them. No camera frustum keeps everything (culling
/// off, or a frame prepared without a camera: shader variants for every draw).
#[derive(Clone, Debug, Default)]
pub struct FrameViews {
    pub camera: Option<Frustum>,
    /// The rooms the camera may see (`rooms.rs`; everything without room culling).
    pub rooms: RoomFilter,
    /// The planar views of the frame, cropped to their mirrors' rects.
    pub mirrors: Vec<Frustum>,
    pub shadows: Vec<ShadowCulling>,
}

impl FrameViews {
    /// Whether the camera's view sees `b`: in its frustum, and in a room it may see or in
    /// none it cannot (a draw outdoors, or in no room, is never skipped by rooms).
    pub fn camera_sees(&self, b: &Aabb) -> bool {
        self.camera.as_ref().is_none_or(|f| f.intersects(b)) && self.rooms.keeps(b)
    }

    /// Whether some mirror's view sees `b` (false when there is no mirror view).
    pub fn mirror_sees(&self, b: &Aabb) -> bool {
        self.mirrors.iter().any(|f| f.intersects(b))
    }

    /// Whether a caster bounded by `b` goes into shadow map `shadow`: inside the light's
    /// frustum, and its shadow may fall where the camera or a mirror looks.
    pub fn shadow_needs(&self, shadow: &ShadowCulling, b: &Aabb) -> bool {
        let Some(camera) = &self.camera else { return true };
        let b = &b.grown(shadow.margin);
        // A caster the camera sees is kept without sweeping its shadow (most casters in
        // a busy view: one box test instead of sixteen points per plane).
        shadow.frustum.intersects(b)
            && (camera.intersects(b)
                || shadow.reach.may_shadow(b, camera)
                || self.mirrors.iter().any(|m| shadow.reach.may_shadow(b, m)))
    }

    /// Whether any view draws a draw bounded by `b` (`casts`: whether it is a shadow
    /// caster this frame).
    pub fn needs(&self, b: &Aabb, casts: bool) -> bool {
        self.camera_sees(b) || self.mirror_sees(b) || (casts && self.shadows.iter().any(|s| self.shadow_needs(s, b)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bounds::test_views::unit_box_at;
    use crate::render::shadow_views::ShadowReach;
    use glam::Vec3;

    fn camera() -> Frustum {
        crate::bounds::test_views::camera(20.0)
    }

    #[test]
    fn a_caster_outside_the_view_is_kept_when_its_shadow_falls_inside() {
        let view = camera();
        // A caster above the view's top, the sun straight down: its shadow falls on the
        // floor in view.
        let above = unit_box_at(Vec3::new(0.0, 12.0, -5.0));
        assert!(!view.intersects(&above));
        let down = ShadowReach::Directional {
            direction: Vec3::NEG_Y,
            length: 30.0,
        };
        assert!(down.may_shadow(&above, &view));
        // With the light going up, its shadow goes away from the view.
        let up = ShadowReach::Directional {
            direction: Vec3::Y,
            length: 30.0,
        };
        assert!(!up.may_shadow(&above, &view));
        // A spot below the caster throws its shadow up, out of view; one above, down.
        let below = ShadowReach::Spot {
            position: Vec3::new(0.0, 10.0, -5.0),
            range: 30.0,
        };
        assert!(!below.may_shadow(&above, &view));
        let over = ShadowReach::Spot {
            position: Vec3::new(0.0, 14.0, -5.0),
            range: 30.0,
        };
        assert!(over.may_shadow(&above, &view));
        // ... unless its range ends before the shadow could reach the view.
        let short = ShadowReach::Spot {
            position: Vec3::new(0.0, 14.0, -5.0),
            range: 3.0,
        };
        assert!(!short.may_shadow(&above, &view));
    }

    #[test]
    fn frame_views_keep_what_the_mirror_sees_and_everything_without_a_camera() {
        let behind = unit_box_at(Vec3::new(0.0, 0.0, 5.0));
        let mut views = FrameViews::default();
        assert!(views.needs(&behind, false), "no camera: everything");
        views.camera = Some(camera());
        assert!(!views.needs(&behind, false));
        // A mirror view looking back (+z) sees it.
        let back = Mat4::from_rotation_y(std::f32::consts::PI);
        views.mirrors = vec![Frustum::from_view_proj(
            &(glam::camera::rh::proj::directx::perspective(1.5, 1.0, 0.1, 20.0) * back),
        )];
        assert!(views.needs(&behind, false));
    }
}
