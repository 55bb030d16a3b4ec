//! The hierarchy: entities placed relative to a `Parent`. Resolves each local
//! `Transform` to its world matrix (`GlobalTransform`) and lists an entity's descendants.
//! Input: the world's `Transform`s and `Parent` links; output: `GlobalTransform`s, entity
//! lists. Below the scene loader and the systems, which both use it.

use crate::components::{DrawBounds, GlobalTransform, Parent, Transform};
use glam::Mat4;
use hecs::{Entity, World};
use std::collections::{HashMap, HashSet};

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
    // The walk's entities, in order and as a set: a deep chain is walked once, in time
    // linear in its length.
    let mut chain = Vec::new();
    let mut on_chain = HashSet::new();
    for &start in locals.keys() {
        if resolved.contains_key(&start) {
            continue;
        }
        // Walk up to a resolved ancestor or a root, then resolve back down.
        chain.clear();
        on_chain.clear();
        let mut cursor = Some(start);
        let mut base = Mat4::IDENTITY;
        while let Some(e) = cursor {
            if let Some(m) = resolved.get(&e) {
                base = *m;
                break;
            }
            if !locals.contains_key(&e) || !on_chain.insert(e) {
                break; // dangling parent or cycle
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

/// Each parent's children, from the world's `Parent` links.
fn children(world: &World) -> HashMap<Entity, Vec<Entity>> {
    let mut children: HashMap<Entity, Vec<Entity>> = HashMap::new();
    for (e, p) in world.query::<(Entity, &Parent)>().iter() {
        children.entry(p.0).or_default().push(e);
    }
    children
}

/// `root` and every entity below it in the hierarchy, parents before their children, in
/// time linear in the number of entities (a loop of parents is walked once).
pub fn with_descendants(world: &World, root: Entity) -> Vec<Entity> {
    let children = children(world);
    let mut out = vec![root];
    let mut seen = HashSet::from([root]);
    let mut i = 0;
    while i < out.len() {
        for child in children.get(&out[i]).into_iter().flatten() {
            if seen.insert(*child) {
                out.push(*child);
            }
        }
        i += 1;
    }
    out
}

/// What each entity inherits down the hierarchy from `starts`: each start's own value
/// (`own`), held down its descendants until one has its own. Entities come in the order
/// a walk of each start's subtree (breadth first, starts in order, each entity once)
/// reaches them: the order in which components inserted from this list join their
/// archetype, so queries over them keep the order they had when each start inserted its
/// whole subtree in turn. One children map, one visit an entity: linear in the number of
/// entities (a chain 100,000 deep included). Starts without a value of their own are
/// passed over.
pub fn inherited<T: Copy>(world: &World, starts: &[Entity], own: impl Fn(Entity) -> Option<T>) -> Vec<(Entity, T)> {
    let children = children(world);
    let mut seen = HashSet::new();
    let mut out = Vec::new();
    for &start in starts {
        let Some(value) = own(start) else { continue };
        if !seen.insert(start) {
            continue;
        }
        let mut queue = std::collections::VecDeque::from([(start, value)]);
        while let Some((e, value)) = queue.pop_front() {
            out.push((e, value));
            for child in children.get(&e).into_iter().flatten() {
                if seen.insert(*child) {
                    queue.push_back((*child, own(*child).unwrap_or(value)));
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A value holds down the hierarchy until an entity has its own; entities below none
    /// get nothing. Entities come in walk order, parents first, each once.
    #[test]
    fn values_are_inherited_down_to_the_next_own_one() {
        let mut world = World::new();
        let a = world.spawn(());
        let b = world.spawn((Parent(a),));
        let c = world.spawn((Parent(b),));
        let d = world.spawn((Parent(c),));
        let lone = world.spawn(());
        let own = |e: Entity| match e {
            e if e == a => Some(1),
            e if e == c => Some(3),
            _ => None,
        };
        // `c` is reached from `a` first: once, in walk order, with its own value.
        assert_eq!(
            inherited(&world, &[a, c, lone], own),
            vec![(a, 1), (b, 1), (c, 3), (d, 3)]
        );
        assert_eq!(inherited(&world, &[b], own), vec![]);
        assert_eq!(with_descendants(&world, b), vec![b, c, d]);
        assert_eq!(with_descendants(&world, lone), vec![lone]);
    }
}
