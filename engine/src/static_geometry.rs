//! Ray casts against a scene's static opaque surfaces on the CPU, through a BVH
//! (`obvhs`'s compressed wide BVH): what a probe's bake point sees, for fitting its proxy
//! box to the room and measuring how far the box is from the room (`render/probes/fit.rs`).
//!
//! Input: the world (its static, opaque, shown mesh entities, as the rooms' openings
//! take them) or plain world-space triangles. Output: the nearest surface along a ray,
//! with its unit geometric normal, and whether a segment is blocked.
//!
//! Native only: the BVH builder times itself with `std::time::Instant`, which panics in
//! the browser, and nothing the web player runs casts rays.

use crate::assets::Assets;
use crate::components::{GlobalTransform, Hidden, Material, MeshHandle, Mobility};
use glam::{Vec3, Vec3A};
use hecs::{Entity, World};
use obvhs::cwbvh::CwBvh;
use obvhs::ray::{Ray, RayHit};
use obvhs::triangle::Triangle;

/// The nearest surface a ray reaches.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceHit {
    /// Distance along the ray (the direction is unit).
    pub t: f32,
    pub position: Vec3,
    /// Unit normal of the triangle in its winding order (front faces face it).
    pub normal: Vec3,
}

pub struct StaticGeometry {
    triangles: Vec<Triangle>,
    /// None when there are no triangles (the builder needs at least one).
    bvh: Option<CwBvh>,
}

impl StaticGeometry {
    /// The static opaque surfaces of `world` that are shown, leaving out `skip` (a probe's
    /// hidden entities).
    pub fn of_world(world: &World, assets: &Assets, skip: &[Entity]) -> StaticGeometry {
        let mut triangles = Vec::new();
        for (entity, mesh, material, global, mobility) in world
            .query::<(Entity, &MeshHandle, &Material, &GlobalTransform, Option<&Mobility>)>()
            .without::<&Hidden>()
            .iter()
        {
            if skip.contains(&entity) || !crate::components::closes_openings(material, mobility) {
                continue;
            }
            triangles.extend(assets.mesh(*mesh).world_triangles(&global.0));
        }
        StaticGeometry::from_triangles(triangles)
    }

    pub fn from_triangles(triangles: impl IntoIterator<Item = [Vec3; 3]>) -> StaticGeometry {
        let triangles: Vec<Triangle> = triangles
            .into_iter()
            .map(|[a, b, c]| Triangle {
                v0: a.into(),
                v1: b.into(),
                v2: c.into(),
            })
            .collect();
        let bvh = (!triangles.is_empty()).then(|| {
            obvhs::cwbvh::builder::build_cwbvh_from_tris(
                &triangles,
                obvhs::BvhBuildParams::medium_build(),
                &mut std::time::Duration::default(),
            )
        });
        StaticGeometry { triangles, bvh }
    }

    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// The nearest surface along the ray from `origin` along unit `dir`, within `t_max`.
    pub fn cast(&self, origin: Vec3, dir: Vec3, t_max: f32) -> Option<SurfaceHit> {
        let bvh = self.bvh.as_ref()?;
        let ray = Ray::new(origin.into(), dir.into(), 0.0, t_max);
        let mut hit = RayHit::none();
        let found = bvh.ray_traverse(ray, &mut hit, |ray, id| {
            self.triangles[bvh.primitive_indices[id] as usize].intersect(ray)
        });
        if !found {
            return None;
        }
        let triangle = &self.triangles[bvh.primitive_indices[hit.primitive_id as usize] as usize];
        let normal: Vec3A = triangle.compute_normal();
        Some(SurfaceHit {
            t: hit.t,
            position: origin + dir * hit.t,
            normal: normal.into(),
        })
    }

    /// Whether a surface lies strictly between `from` and `to`.
    pub fn blocked(&self, from: Vec3, to: Vec3) -> bool {
        let length = from.distance(to);
        length > 0.0 && self.cast(from, (to - from) / length, length).is_some()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad(corners: [Vec3; 4]) -> [[Vec3; 3]; 2] {
        [
            [corners[0], corners[1], corners[2]],
            [corners[0], corners[2], corners[3]],
        ]
    }

    #[test]
    fn casts_find_the_nearest_surface_and_its_normal() {
        // Two parallel squares across the X axis, at x = 2 and x = 5.
        let near = quad([
            Vec3::new(2.0, -1.0, -1.0),
            Vec3::new(2.0, 1.0, -1.0),
            Vec3::new(2.0, 1.0, 1.0),
            Vec3::new(2.0, -1.0, 1.0),
        ]);
        let far = quad([
            Vec3::new(5.0, -1.0, -1.0),
            Vec3::new(5.0, 1.0, -1.0),
            Vec3::new(5.0, 1.0, 1.0),
            Vec3::new(5.0, -1.0, 1.0),
        ]);
        let geometry = StaticGeometry::from_triangles(near.into_iter().chain(far));
        // (Off the squares' diagonals: the triangle test is not watertight on shared edges.)
        let origin = Vec3::new(0.0, 0.3, -0.2);
        let hit = geometry
            .cast(origin, Vec3::X, f32::INFINITY)
            .expect("hits the near square");
        assert!((hit.t - 2.0).abs() < 1e-5, "{hit:?}");
        assert!((hit.normal.abs() - Vec3::X).length() < 1e-5, "{hit:?}");
        // Beyond the squares' edge: nothing.
        assert!(geometry
            .cast(Vec3::new(0.0, 1.5, 0.0), Vec3::X, f32::INFINITY)
            .is_none());
        // Within t_max only.
        assert!(geometry.cast(origin, Vec3::X, 1.5).is_none());
        assert!(geometry.blocked(origin, origin + Vec3::new(3.0, 0.0, 0.0)));
        assert!(!geometry.blocked(origin + Vec3::new(2.5, 0.0, 0.0), origin + Vec3::new(4.5, 0.0, 0.0)));
        assert!(StaticGeometry::from_triangles([])
            .cast(Vec3::ZERO, Vec3::X, 1.0)
            .is_none());
    }
}
