//! Systems: plain functions over the world, run in the order `Engine::update` shows.

use crate::components::{GlobalTransform, Parent, Spin, Transform};
use glam::Mat4;
use hecs::{Entity, World};
use std::collections::HashMap;

/// Resolves every `Transform` (local, relative to its `Parent`) to a world matrix in
/// `GlobalTransform`. Entities without a `GlobalTransform` get one. A parent chain that
/// loops or names a missing entity is treated as rooted at the last valid ancestor, so a
/// broken hierarchy never hangs the frame.
pub fn propagate_transforms(world: &mut World) {
    let locals: HashMap<Entity, (Mat4, Option<Entity>)> = world
        .query::<(Entity, &Transform, Option<&Parent>)>()
        .iter()
        .map(|(e, t, p)| (e, (t.matrix(), p.map(|p| p.0))))
        .collect();

    let mut resolved: HashMap<Entity, Mat4> = HashMap::with_capacity(locals.len());
    let mut chain = Vec::new();
    for &start in locals.keys() {
        if resolved.contains_key(&start) {
            continue;
        }
        // Walk up to a resolved ancestor or a root, then resolve back down.
        chain.clear();
        let mut cursor = Some(start);
        let mut base = Mat4::IDENTITY;
        while let Some(e) = cursor {
            if let Some(m) = resolved.get(&e) {
                base = *m;
                break;
            }
            if chain.contains(&e) || !locals.contains_key(&e) {
                break; // cycle or dangling parent
            }
            chain.push(e);
            cursor = locals[&e].1;
        }
        for &e in chain.iter().rev() {
            base *= locals[&e].0;
            resolved.insert(e, base);
        }
    }

    let missing: Vec<Entity> = world
        .query::<Entity>()
        .with::<&Transform>()
        .without::<&GlobalTransform>()
        .iter()
        .collect();
    for e in missing {
        let _ = world.insert_one(e, GlobalTransform::default());
    }
    for (e, global) in world.query_mut::<(Entity, &mut GlobalTransform)>() {
        if let Some(m) = resolved.get(&e) {
            global.0 = *m;
        }
    }
}

/// Advances `Spin` animations by `dt` seconds.
pub fn animate(world: &mut World, dt: f32) {
    for (transform, spin) in world.query_mut::<(&mut Transform, &Spin)>() {
        let axis = glam::Vec3::from(spin.axis).normalize_or(glam::Vec3::Y);
        let turn = glam::Quat::from_axis_angle(axis, (spin.deg_per_second * dt).to_radians());
        transform.rotation = (turn * transform.rotation).normalize();
    }
}
