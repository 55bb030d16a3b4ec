//! The hierarchy: entities placed relative to a `Parent`. Resolves each local
//! `Transform` to its world matrix (`GlobalTransform`) and lists an entity's descendants.
//! Input: the world's `Transform`s and `Parent` links; output: `GlobalTransform`s, entity
//! lists. Below the scene loader and the systems, which both use it.

use crate::components::{DrawBounds, GlobalTransform, Parent, Transform};
use glam::Mat4;
use hecs::{Entity, World};
use std::collections::HashMap;

/// Resolves every `Transform` (local, relative to its `Parent`) to a world matrix in
/// `GlobalTransform`, and refreshes the world box of each `DrawBounds` whose matrix
/// moved (or that was never placed). Entities without a `GlobalTransform` get one. A parent chain that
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
    for (e, global, bounds) in world.query_mut::<(Entity, &mut GlobalTransform, Option<&mut DrawBounds>)>() {
        let Some(m) = resolved.get(&e) else { continue };
        let moved = global.0 != *m;
        global.0 = *m;
        if let Some(bounds) = bounds {
            if moved || bounds.world.is_empty() {
                bounds.place(m);
            }
        }
    }
}

/// `root` and every entity below it in the hierarchy.
pub fn with_descendants(world: &World, root: Entity) -> Vec<Entity> {
    let links: Vec<(Entity, Entity)> = world
        .query::<(Entity, &Parent)>()
        .iter()
        .map(|(e, p)| (e, p.0))
        .collect();
    let mut out = vec![root];
    let mut i = 0;
    while i < out.len() {
        let parent = out[i];
        for (child, p) in &links {
            if *p == parent && !out.contains(child) {
                out.push(*child);
            }
        }
        i += 1;
    }
    out
}
