//! Systems: plain functions over the world. [`tick`] is the engine's part of a frame, in
//! its one order (`animate` → `propagate_transforms`); play runs the player before it and
//! gameplay after it, the bench runs it alone.

use crate::components::{Bob, DayCycle, Hidden, PathFollow, Spin, Switchable, Transform};
use glam::Vec3;
use hecs::{Entity, World};

/// Advances the world by `dt` seconds: animations (spins, paths, bobs, the day cycle),
/// then the hierarchy's world transforms.
pub fn tick(world: &mut World, dt: f32) {
    animate(world, dt);
    propagate_transforms(world);
}

/// Puts switchable `entity` in its state `state`: that state's transform, and `Hidden` on
/// it and its descendants when the state hides it. Returns whether anything changed (not
/// when it already was in that state). The caller propagates transforms (`tick` does)
/// and re-bakes the probes whose hash moved.
pub fn set_switch(world: &mut World, entity: Entity, state: usize) -> bool {
    let Ok(switchable) = world.get::<&Switchable>(entity).map(|s| (*s).clone()) else {
        return false;
    };
    let Some(target) = switchable.states.get(state) else {
        return false;
    };
    let hidden_now = world.get::<&Hidden>(entity).is_ok();
    let changed = switchable.current != state
        || world
            .get::<&Transform>(entity)
            .map(|t| *t != target.transform)
            .unwrap_or(true)
        || hidden_now != target.hidden;
    if let Ok(mut s) = world.get::<&mut Switchable>(entity) {
        s.current = state;
    }
    let _ = world.insert_one(entity, target.transform);
    for e in crate::hierarchy::with_descendants(world, entity) {
        if target.hidden {
            let _ = world.insert_one(e, Hidden);
        } else {
            let _ = world.remove_one::<Hidden>(e);
        }
    }
    changed
}

pub use crate::hierarchy::propagate_transforms;

/// Advances the animations by `dt` seconds: `PathFollow` (position along its loop),
/// `Spin` (rotation), `Bob` (height offset on top of both) and `DayCycle` (the sun's
/// direction). Bob offsets are taken off first and put back last, so an entity that
/// both follows a path and bobs bobs about the path.
pub fn animate(world: &mut World, dt: f32) {
    for (transform, bob) in world.query_mut::<(&mut Transform, &mut Bob)>() {
        transform.translation.y -= bob.applied;
        bob.applied = 0.0;
    }
    for (transform, path) in world.query_mut::<(&mut Transform, &mut PathFollow)>() {
        path.travelled = (path.travelled + path.speed * dt).rem_euclid(path.length().max(1e-6));
        transform.translation = path.point_at(path.travelled);
    }
    for (transform, spin) in world.query_mut::<(&mut Transform, &Spin)>() {
        let axis = glam::Vec3::from(spin.axis).normalize_or(glam::Vec3::Y);
        let turn = glam::Quat::from_axis_angle(axis, (spin.deg_per_second * dt).to_radians());
        transform.rotation = (turn * transform.rotation).normalize();
    }
    for (transform, bob) in world.query_mut::<(&mut Transform, &mut Bob)>() {
        bob.phase_s = (bob.phase_s + dt).rem_euclid(bob.period_s);
        bob.applied = bob.offset();
        transform.translation.y += bob.applied;
    }
    for (transform, day) in world.query_mut::<(&mut Transform, &mut DayCycle)>() {
        if !day.paused && day.seconds_per_hour > 0.0 {
            day.advance(dt / day.seconds_per_hour);
        }
        aim_sun(transform, day);
    }
}

/// Moves every `DayCycle` clock by `hours` (keys that scrub the time of day).
pub fn scrub_day(world: &mut World, hours: f32) {
    for (transform, day) in world.query_mut::<(&mut Transform, &mut DayCycle)>() {
        day.advance(hours);
        aim_sun(transform, day);
    }
}

/// Points a directional light (which shines along its -Z) away from the sun.
pub fn aim_sun(transform: &mut Transform, day: &DayCycle) {
    transform.rotation = Transform::looking_at(Vec3::ZERO, -day.to_sun(), Vec3::Y).rotation;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::components::{Light, LightKind};

    fn close(a: Vec3, b: Vec3) -> bool {
        a.distance(b) < 1e-4
    }

    #[test]
    fn the_sun_rises_east_culminates_toward_noon_and_loops_over_daylight() {
        let mut day = DayCycle {
            hour: 12.0,
            seconds_per_hour: 10.0,
            noon_azimuth_deg: 0.0,
            noon_elevation_deg: 60.0,
            sunrise: 6.0,
            sunset: 18.0,
            paused: false,
        };
        let el = 60f32.to_radians();
        assert!(
            close(day.to_sun(), Vec3::new(0.0, el.sin(), el.cos())),
            "{:?}",
            day.to_sun()
        );
        day.hour = 6.0;
        assert!(close(day.to_sun(), Vec3::X), "sunrise in the east: {:?}", day.to_sun());
        day.advance(13.0); // 06:00 + 13 h wraps past sunset to 07:00
        assert!((day.hour - 7.0).abs() < 1e-5, "{}", day.hour);
        day.advance(-2.0);
        assert!((day.hour - 17.0).abs() < 1e-5, "{}", day.hour);

        // animate: 10 s at 10 s per hour is one hour; the light shines away from the sun.
        let mut world = World::new();
        let sun = world.spawn((
            Transform::IDENTITY,
            Light {
                kind: LightKind::Directional,
                color: [1.0; 3],
                intensity: 1.0,
                softness: 0.0,
                lc_shadows: true,
            },
            DayCycle { hour: 11.0, ..day },
        ));
        animate(&mut world, 10.0);
        let t = *world.get::<&Transform>(sun).unwrap();
        let forward = t.rotation * Vec3::NEG_Z;
        assert!(close(forward, -Vec3::new(0.0, el.sin(), el.cos())), "{forward:?}");
        world.get::<&mut DayCycle>(sun).unwrap().paused = true;
        animate(&mut world, 100.0);
        assert_eq!(world.get::<&DayCycle>(sun).unwrap().hour, 12.0);
        scrub_day(&mut world, 3.0);
        assert_eq!(world.get::<&DayCycle>(sun).unwrap().hour, 15.0);
    }

    #[test]
    fn paths_loop_at_constant_speed_and_bob_returns_to_rest() {
        let mut world = World::new();
        let e = world.spawn((
            Transform::IDENTITY,
            PathFollow {
                points: vec![[0.0, 1.0, 0.0], [4.0, 1.0, 0.0], [4.0, 1.0, 3.0]],
                speed: 2.0,
                travelled: 0.0,
            },
            Bob {
                height: 0.5,
                period_s: 2.0,
                phase_s: 0.0,
                applied: 0.0,
            },
        ));
        animate(&mut world, 0.5); // 1 m along, a quarter period up
        let p = world.get::<&Transform>(e).unwrap().translation;
        assert!(close(p, Vec3::new(1.0, 1.5, 0.0)), "{p:?}");
        animate(&mut world, 2.5); // 6 m: 4 along x, 2 up the second leg; bob back at rest
        let p = world.get::<&Transform>(e).unwrap().translation;
        assert!(close(p, Vec3::new(4.0, 1.0, 2.0)), "{p:?}");
        animate(&mut world, 3.0); // loop length 12 m: 12 m travelled is back at the start
        let p = world.get::<&Transform>(e).unwrap().translation;
        assert!(close(p, Vec3::new(0.0, 1.0, 0.0)), "{p:?}");
    }
}
