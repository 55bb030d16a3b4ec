//! Player collision: a vertical cylinder (radius, height) against the world-space
//! bounding boxes of the level's mesh entities. Walls push the cylinder out sideways;
//! anything no higher than a step below the feet is ground to stand on; a box above the
//! head stops a jump. Motion is cut into sub-steps shorter than half the radius, so a
//! fast frame cannot tunnel through a thin wall.
//!
//! Boxes are axis-aligned world bounds (a rotated entity collides as its bounding box),
//! which is exact for the level's walls and good enough for props.

use engine::assets::{Aabb, Assets};
use engine::components::{Collectible, GlobalTransform, MeshHandle, Mobility};
use engine::glam::{Vec2, Vec3};
use engine::hecs::{Entity, World};

/// The player's body.
#[derive(Clone, Copy, Debug)]
pub struct Body {
    pub radius: f32,
    pub height: f32,
    /// Highest ledge walked onto without jumping.
    pub step: f32,
}

impl Default for Body {
    fn default() -> Self {
        Body {
            radius: 0.3,
            height: 1.8,
            step: 0.35,
        }
    }
}

/// The mesh entities of `mobility` the player collides with: all but collectibles (and
/// their children), which the player walks into to pick up, and hidden ones (a
/// switchable in a state that removes it).
fn collider_parts(world: &World, mobility: Mobility) -> Vec<(Entity, MeshHandle)> {
    let collectible: Vec<Entity> = world
        .query::<Entity>()
        .with::<&Collectible>()
        .iter()
        .flat_map(|e| engine::scene::with_descendants(world, e))
        .collect();
    world
        .query::<(Entity, &MeshHandle, &Mobility)>()
        .without::<&engine::components::Hidden>()
        .iter()
        .filter(|(e, _, m)| **m == mobility && !collectible.contains(e))
        .map(|(e, mesh, _)| (e, *mesh))
        .collect()
}

fn world_bounds(world: &World, assets: &Assets, entity: Entity, mesh: MeshHandle) -> Option<Aabb> {
    let global = world.get::<&GlobalTransform>(entity).ok()?;
    Some(assets.mesh(mesh).bounds.transformed(&global.0)).filter(|b| !b.is_empty())
}

/// The boxes of the static level (they never move: computed once at load).
#[derive(Clone, Debug, Default)]
pub struct Colliders {
    pub boxes: Vec<Aabb>,
}

impl Colliders {
    pub fn of_static(world: &World, assets: &Assets) -> Colliders {
        let boxes = collider_parts(world, Mobility::Static)
            .into_iter()
            .filter_map(|(e, mesh)| world_bounds(world, assets, e, mesh))
            .collect();
        Colliders { boxes }
    }
}

/// The moving obstacles: which entities they are is known at load; their boxes are read
/// each frame into a reused list (an entity gone from the world is skipped).
#[derive(Clone, Debug, Default)]
pub struct MovingColliders {
    parts: Vec<(Entity, MeshHandle)>,
    pub boxes: Vec<Aabb>,
}

impl MovingColliders {
    pub fn of_dynamic(world: &World) -> MovingColliders {
        MovingColliders {
            parts: collider_parts(world, Mobility::Dynamic),
            boxes: Vec::new(),
        }
    }

    /// Reads where the moving obstacles are now.
    pub fn update(&mut self, world: &World, assets: &Assets) {
        self.boxes.clear();
        let found = self
            .parts
            .iter()
            .filter_map(|(e, mesh)| world_bounds(world, assets, *e, *mesh));
        self.boxes.extend(found);
    }
}

/// Result of one move.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Moved {
    pub feet: Vec3,
    pub vertical_velocity: f32,
    pub grounded: bool,
}

/// Moves the body at `feet` by `horizontal` (metres, y ignored) and by its vertical
/// velocity over `dt` (gravity `gravity` m/s² applied), sliding along walls.
pub fn move_body<'a>(
    boxes: impl Iterator<Item = &'a Aabb> + Clone,
    body: &Body,
    feet: Vec3,
    horizontal: Vec3,
    vertical_velocity: f32,
    gravity: f32,
    dt: f32,
) -> Moved {
    let horizontal = Vec2::new(horizontal.x, horizontal.z);
    let steps = ((horizontal.length() / (body.radius * 0.5)).ceil() as usize).clamp(1, 4096);
    let mut feet = feet;
    for _ in 0..steps {
        let p = Vec2::new(feet.x, feet.z) + horizontal / steps as f32;
        let p = push_out(boxes.clone(), body, feet.y, p);
        feet.x = p.x;
        feet.z = p.y;
    }
    // Vertical: gravity, then land on the highest ground below, or bump a ceiling.
    let mut vy = vertical_velocity - gravity * dt;
    let ground = ground_height(boxes.clone(), body, feet);
    let mut y = feet.y + vy * dt;
    let mut grounded = false;
    if let Some(g) = ground {
        if y <= g {
            y = g;
            vy = 0.0;
            grounded = true;
        }
    }
    if vy > 0.0 {
        if let Some(c) = ceiling_height(boxes, body, feet) {
            if y + body.height > c {
                y = c - body.height;
                vy = 0.0;
            }
        }
    }
    feet.y = y;
    Moved {
        feet,
        vertical_velocity: vy,
        grounded,
    }
}

/// Pushes the circle at `p` out of every box that overlaps the body's height above the
/// step (a few passes settle corners where two walls meet).
fn push_out<'a>(boxes: impl Iterator<Item = &'a Aabb> + Clone, body: &Body, feet_y: f32, mut p: Vec2) -> Vec2 {
    for _ in 0..4 {
        let mut moved = false;
        for b in boxes.clone() {
            if b.max.y <= feet_y + body.step || b.min.y >= feet_y + body.height {
                continue; // walked over, or passed under
            }
            let (lo, hi) = (Vec2::new(b.min.x, b.min.z), Vec2::new(b.max.x, b.max.z));
            let closest = p.clamp(lo, hi);
            let d = p - closest;
            let dist = d.length();
            if dist >= body.radius {
                continue;
            }
            if dist > 1e-6 {
                p = closest + d / dist * body.radius;
            } else {
                // The centre is inside the box: leave by the nearest side.
                let exits = [
                    (p.x - lo.x, Vec2::new(lo.x - body.radius, p.y)),
                    (hi.x - p.x, Vec2::new(hi.x + body.radius, p.y)),
                    (p.y - lo.y, Vec2::new(p.x, lo.y - body.radius)),
                    (hi.y - p.y, Vec2::new(p.x, hi.y + body.radius)),
                ];
                p = exits.iter().min_by(|a, b| a.0.total_cmp(&b.0)).expect("four exits").1;
            }
            moved = true;
        }
        if !moved {
            break;
        }
    }
    p
}

fn footprint_overlaps(b: &Aabb, body: &Body, feet: Vec3) -> bool {
    let p = Vec2::new(feet.x, feet.z);
    let closest = p.clamp(Vec2::new(b.min.x, b.min.z), Vec2::new(b.max.x, b.max.z));
    // Stand on a ledge once the body's centre half is over it.
    (p - closest).length() < body.radius * 0.5
}

/// Highest box top under the body that it can stand on (no higher than a step up).
pub fn ground_height<'a>(boxes: impl Iterator<Item = &'a Aabb>, body: &Body, feet: Vec3) -> Option<f32> {
    boxes
        .filter(|b| b.max.y <= feet.y + body.step && footprint_overlaps(b, body, feet))
        .map(|b| b.max.y)
        .max_by(f32::total_cmp)
}

/// Lowest box bottom above the head.
fn ceiling_height<'a>(boxes: impl Iterator<Item = &'a Aabb>, body: &Body, feet: Vec3) -> Option<f32> {
    boxes
        .filter(|b| b.min.y >= feet.y + body.height - 1e-3 && footprint_overlaps(b, body, feet))
        .map(|b| b.min.y)
        .min_by(f32::total_cmp)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn aabb(min: [f32; 3], max: [f32; 3]) -> Aabb {
        Aabb {
            min: min.into(),
            max: max.into(),
        }
    }

    /// A 10 x 10 m room: floor plane at y = 0, four 0.2 m walls 3 m high.
    fn room() -> Vec<Aabb> {
        vec![
            aabb([-5.0, 0.0, -5.0], [5.0, 0.0, 5.0]),
            aabb([-5.2, 0.0, -5.2], [5.2, 3.0, -5.0]),
            aabb([-5.2, 0.0, 5.0], [5.2, 3.0, 5.2]),
            aabb([-5.2, 0.0, -5.0], [-5.0, 3.0, 5.0]),
            aabb([5.0, 0.0, -5.0], [5.2, 3.0, 5.0]),
        ]
    }

    #[test]
    fn walls_stop_the_body_even_at_tunnelling_speed() {
        let boxes = room();
        let body = Body::default();
        // 50 m in one frame toward +X: ends against the wall, never past it.
        let m = move_body(
            boxes.iter(),
            &body,
            Vec3::ZERO,
            Vec3::new(50.0, 0.0, 0.0),
            0.0,
            9.81,
            0.016,
        );
        assert!((m.feet.x - (5.0 - body.radius)).abs() < 1e-4, "{:?}", m.feet);
        assert!(m.grounded);
        // Diagonally into a corner: both walls hold.
        let m = move_body(
            boxes.iter(),
            &body,
            Vec3::ZERO,
            Vec3::new(-30.0, 0.0, -30.0),
            0.0,
            9.81,
            0.016,
        );
        assert!(
            m.feet.x >= -5.0 + body.radius - 1e-4 && m.feet.z >= -5.0 + body.radius - 1e-4,
            "{:?}",
            m.feet
        );
    }

    #[test]
    fn slides_along_a_wall() {
        let boxes = room();
        let body = Body::default();
        let start = Vec3::new(4.6, 0.0, 0.0);
        let m = move_body(boxes.iter(), &body, start, Vec3::new(1.0, 0.0, 1.0), 0.0, 9.81, 0.016);
        assert!(
            (m.feet.x - 4.7).abs() < 1e-4 && (m.feet.z - 1.0).abs() < 1e-4,
            "{:?}",
            m.feet
        );
    }

    #[test]
    fn steps_onto_low_ledges_but_not_high_ones_and_falls_off() {
        let mut boxes = room();
        boxes.push(aabb([1.0, 0.0, -1.0], [2.0, 0.3, 1.0])); // a 0.3 m step
        boxes.push(aabb([-2.0, 0.0, -1.0], [-1.0, 1.0, 1.0])); // a 1 m block
        let body = Body::default();
        let mut m = move_body(
            boxes.iter(),
            &body,
            Vec3::ZERO,
            Vec3::new(1.5, 0.0, 0.0),
            0.0,
            9.81,
            0.016,
        );
        assert_eq!(m.feet.y, 0.3);
        let blocked = move_body(
            boxes.iter(),
            &body,
            Vec3::ZERO,
            Vec3::new(-1.5, 0.0, 0.0),
            0.0,
            9.81,
            0.016,
        );
        assert!(
            (blocked.feet.x - (-1.0 + body.radius)).abs() < 1e-4,
            "{:?}",
            blocked.feet
        );
        // Off the far edge of the step: falls back to the floor over a few frames.
        m = move_body(boxes.iter(), &body, m.feet, Vec3::new(1.0, 0.0, 0.0), 0.0, 9.81, 0.016);
        for _ in 0..60 {
            m = stand(&boxes, m, 0.016);
        }
        assert_eq!(m.feet.y, 0.0);
        assert!(m.grounded);
    }

    /// Feet heights of a standing jump at `speed` m/s over `frames` 60 Hz frames.
    fn jump(boxes: &[Aabb], speed: f32, frames: usize) -> Vec<Moved> {
        let mut m = Moved {
            feet: Vec3::ZERO,
            vertical_velocity: speed,
            grounded: true,
        };
        (0..frames)
            .map(|_| {
                m = stand(boxes, m, 1.0 / 60.0);
                m
            })
            .collect()
    }

    /// One frame of standing still (gravity and landing only).
    fn stand(boxes: &[Aabb], m: Moved, dt: f32) -> Moved {
        move_body(
            boxes.iter(),
            &Body::default(),
            m.feet,
            Vec3::ZERO,
            m.vertical_velocity,
            9.81,
            dt,
        )
    }

    #[test]
    fn a_jump_rises_lands_and_is_capped_by_a_ceiling() {
        let mut boxes = room();
        let flight = jump(&boxes, 4.0, 120);
        let highest = flight.iter().map(|m| m.feet.y).fold(0.0, f32::max);
        let last = flight.last().unwrap();
        assert!(
            highest > 0.7 && last.feet.y == 0.0 && last.grounded,
            "{highest} {last:?}"
        );
        boxes.push(aabb([-5.0, 2.0, -5.0], [5.0, 2.2, 5.0]));
        for m in jump(&boxes, 6.0, 30) {
            assert!(m.feet.y + Body::default().height <= 2.0 + 1e-4, "{m:?}");
        }
    }
}
