//! Player controller for `play`. Two modes:
//! - walk (the default): first person, WASD on the ground plane, Shift runs, Space jumps,
//!   mouse look (with the cursor grabbed), collision with the level (`collision.rs`);
//! - fly (F toggles): free camera, WASD + Q/E down/up, Shift faster, right mouse button
//!   looks, left button orbits around the point ahead, the wheel dollies; no collision.
//!
//! Input is collected from window events and applied once per frame with the frame's
//! time step, so motion does not depend on the frame rate.

use crate::play::collision::{move_body, Body};
use engine::assets::Aabb;
use engine::components::Transform;
use engine::glam::{Quat, Vec2, Vec3};
use std::collections::HashSet;
use winit::keyboard::KeyCode;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    Walk,
    Fly,
}

/// Walking speeds and the body's physics.
pub const WALK_SPEED: f32 = 2.5;
pub const RUN_SPEED: f32 = 5.5;
pub const JUMP_SPEED: f32 = 4.2;
pub const GRAVITY: f32 = 9.81;
/// Eye height above the feet.
pub const EYE_HEIGHT: f32 = 1.6;

#[derive(Clone, Debug)]
pub struct CameraController {
    pub mode: Mode,
    /// The eye (camera) position.
    pub position: Vec3,
    pub body: Body,
    pub vertical_velocity: f32,
    pub grounded: bool,
    /// Mouse motion looks without a button held (walk mode, cursor grabbed).
    pub mouse_look: bool,
    /// Radians about +Y; 0 looks down -Z.
    pub yaw: f32,
    /// Radians; positive looks up. Kept inside (-89°, 89°).
    pub pitch: f32,
    /// Distance to the orbit pivot in front of the camera.
    pub orbit_distance: f32,
    /// Metres per second when flying.
    pub speed: f32,
    /// Radians per pixel of mouse motion.
    pub sensitivity: f32,
    keys: HashSet<KeyCode>,
    look: bool,
    orbit: bool,
    mouse_delta: Vec2,
    scroll: f32,
}

const MAX_PITCH: f32 = 89.0 * std::f32::consts::PI / 180.0;

impl CameraController {
    pub fn from_transform(t: &Transform, orbit_distance: f32) -> Self {
        let forward = t.rotation * Vec3::NEG_Z;
        let pitch = forward.y.clamp(-1.0, 1.0).asin().clamp(-MAX_PITCH, MAX_PITCH);
        let yaw = (-forward.x).atan2(-forward.z);
        CameraController {
            mode: Mode::Fly,
            position: t.translation,
            body: Body::default(),
            vertical_velocity: 0.0,
            grounded: false,
            mouse_look: false,
            yaw,
            pitch,
            orbit_distance: orbit_distance.max(0.1),
            speed: (orbit_distance * 0.5).clamp(1.0, 50.0),
            sensitivity: 0.004,
            keys: HashSet::new(),
            look: false,
            orbit: false,
            mouse_delta: Vec2::ZERO,
            scroll: 0.0,
        }
    }

    pub fn rotation(&self) -> Quat {
        Quat::from_rotation_y(self.yaw) * Quat::from_rotation_x(self.pitch)
    }

    pub fn forward(&self) -> Vec3 {
        self.rotation() * Vec3::NEG_Z
    }

    pub fn transform(&self) -> Transform {
        Transform {
            translation: self.position,
            rotation: self.rotation(),
            scale: Vec3::ONE,
        }
    }

    pub fn key(&mut self, code: KeyCode, pressed: bool) {
        if pressed {
            self.keys.insert(code);
        } else {
            self.keys.remove(&code);
        }
    }

    /// Left button orbits, right button looks.
    pub fn mouse_button(&mut self, left: bool, pressed: bool) {
        if left {
            self.orbit = pressed;
        } else {
            self.look = pressed;
        }
    }

    /// Switches between walking and flying; walking starts from the feet below the eye.
    pub fn set_mode(&mut self, mode: Mode) {
        self.mode = mode;
        self.vertical_velocity = 0.0;
        self.orbit = false;
    }

    pub fn feet(&self) -> Vec3 {
        self.position - Vec3::Y * EYE_HEIGHT
    }

    pub fn mouse_motion(&mut self, delta: Vec2) {
        if self.look || self.orbit || self.mouse_look {
            self.mouse_delta += delta;
        }
    }

    pub fn scroll(&mut self, lines: f32) {
        self.scroll += lines;
    }

    /// Forgets held keys and buttons (e.g. when the window loses focus).
    pub fn release_all(&mut self) {
        self.keys.clear();
        self.look = false;
        self.orbit = false;
    }

    /// Applies this frame's input over `dt` seconds; walking collides with `colliders`.
    pub fn update<'a>(&mut self, dt: f32, colliders: impl Iterator<Item = &'a Aabb> + Clone) {
        let dt = dt.clamp(0.0, 0.25);
        let rotate = self.mouse_delta * self.sensitivity;
        self.mouse_delta = Vec2::ZERO;
        if self.orbit && self.mode == Mode::Fly {
            let pivot = self.position + self.forward() * self.orbit_distance;
            self.yaw -= rotate.x;
            self.pitch = (self.pitch - rotate.y).clamp(-MAX_PITCH, MAX_PITCH);
            self.position = pivot - self.forward() * self.orbit_distance;
        } else if self.look || self.mouse_look {
            self.yaw -= rotate.x;
            self.pitch = (self.pitch - rotate.y).clamp(-MAX_PITCH, MAX_PITCH);
        }
        match self.mode {
            Mode::Fly => self.fly(dt),
            Mode::Walk => self.walk(dt, colliders),
        }
    }

    fn held(&self, k: KeyCode) -> f32 {
        if self.keys.contains(&k) {
            1.0
        } else {
            0.0
        }
    }

    fn running(&self) -> bool {
        self.keys.contains(&KeyCode::ShiftLeft) || self.keys.contains(&KeyCode::ShiftRight)
    }

    fn fly(&mut self, dt: f32) {
        if self.scroll != 0.0 {
            // Each wheel line moves 10% of the way to the pivot, never through it.
            let step = self.orbit_distance * (1.0 - 0.9f32.powf(self.scroll));
            let step = step.min(self.orbit_distance - 0.1);
            self.position += self.forward() * step;
            self.orbit_distance -= step;
            self.scroll = 0.0;
        }
        let right = self.rotation() * Vec3::X;
        let forward = self.forward();
        let wish = forward * (self.held(KeyCode::KeyW) - self.held(KeyCode::KeyS))
            + right * (self.held(KeyCode::KeyD) - self.held(KeyCode::KeyA))
            + Vec3::Y * (self.held(KeyCode::KeyE) - self.held(KeyCode::KeyQ));
        if wish != Vec3::ZERO {
            let boost = if self.running() { 4.0 } else { 1.0 };
            self.position += wish.normalize() * self.speed * boost * dt;
        }
    }

    /// Walking moves on the ground plane along the view's heading (looking up or down
    /// does not slow it), at walking or running speed.
    fn walk<'a>(&mut self, dt: f32, colliders: impl Iterator<Item = &'a Aabb> + Clone) {
        self.scroll = 0.0;
        let heading = Quat::from_rotation_y(self.yaw);
        let forward = heading * Vec3::NEG_Z;
        let right = heading * Vec3::X;
        let wish = forward * (self.held(KeyCode::KeyW) - self.held(KeyCode::KeyS))
            + right * (self.held(KeyCode::KeyD) - self.held(KeyCode::KeyA));
        let speed = if self.running() { RUN_SPEED } else { WALK_SPEED };
        let horizontal = wish.normalize_or_zero() * speed * dt;
        if self.grounded && self.keys.contains(&KeyCode::Space) {
            self.vertical_velocity = JUMP_SPEED;
            self.grounded = false;
        }
        let moved = move_body(
            colliders,
            &self.body,
            self.feet(),
            horizontal,
            self.vertical_velocity,
            GRAVITY,
            dt,
        );
        self.vertical_velocity = moved.vertical_velocity;
        self.grounded = moved.grounded;
        self.position = moved.feet + Vec3::Y * EYE_HEIGHT;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn approx(a: Vec3, b: Vec3) -> bool {
        (a - b).length() < 1e-4
    }

    #[test]
    fn round_trips_a_look_at_transform() {
        let t = Transform::looking_at(Vec3::new(1.0, 2.0, 3.0), Vec3::new(-2.0, 0.5, -1.0), Vec3::Y);
        let c = CameraController::from_transform(&t, 5.0);
        let expected = (Vec3::new(-2.0, 0.5, -1.0) - Vec3::new(1.0, 2.0, 3.0)).normalize();
        assert!(approx(c.forward(), expected), "{:?} vs {expected:?}", c.forward());
        assert!(approx(c.transform().translation, t.translation));
    }

    #[test]
    fn w_moves_forward_at_speed() {
        let mut c = CameraController::from_transform(&Transform::IDENTITY, 4.0);
        c.speed = 4.0;
        c.key(KeyCode::KeyW, true);
        c.update(0.25, std::iter::empty());
        assert!(approx(c.position, Vec3::new(0.0, 0.0, -1.0)), "{:?}", c.position);
        c.key(KeyCode::KeyW, false);
        c.key(KeyCode::KeyD, true);
        c.update(0.25, std::iter::empty());
        assert!(approx(c.position, Vec3::new(1.0, 0.0, -1.0)), "{:?}", c.position);
    }

    #[test]
    fn orbit_keeps_the_pivot_fixed() {
        let mut c = CameraController::from_transform(&Transform::from_translation(Vec3::new(0.0, 0.0, 5.0)), 5.0);
        let pivot = c.position + c.forward() * c.orbit_distance;
        c.mouse_button(true, true);
        c.mouse_motion(Vec2::new(200.0, -50.0));
        c.update(0.016, std::iter::empty());
        let pivot_after = c.position + c.forward() * c.orbit_distance;
        assert!(approx(pivot, pivot_after), "{pivot:?} vs {pivot_after:?}");
        assert!((c.position - pivot).length() - 5.0 < 1e-4);
        assert!(c.yaw.abs() > 0.1);
    }

    #[test]
    fn pitch_is_clamped_and_motion_without_buttons_is_ignored() {
        let mut c = CameraController::from_transform(&Transform::IDENTITY, 1.0);
        c.mouse_motion(Vec2::new(1000.0, 1000.0));
        c.update(0.016, std::iter::empty());
        assert_eq!(c.yaw, 0.0);
        c.mouse_button(false, true);
        c.mouse_motion(Vec2::new(0.0, -100000.0));
        c.update(0.016, std::iter::empty());
        assert!(c.pitch <= MAX_PITCH + 1e-6);
    }

    fn walker(yaw_deg: f32) -> CameraController {
        let mut c = CameraController::from_transform(&Transform::from_translation(Vec3::Y * EYE_HEIGHT), 5.0);
        c.set_mode(Mode::Walk);
        c.yaw = yaw_deg.to_radians();
        c
    }

    fn floor() -> Vec<Aabb> {
        vec![Aabb {
            min: Vec3::new(-100.0, 0.0, -100.0),
            max: Vec3::new(100.0, 0.0, 100.0),
        }]
    }

    #[test]
    fn walking_keys_map_to_ground_motion_along_the_heading() {
        let ground = floor();
        let mut c = walker(90.0); // yaw 90°: facing -X
        c.pitch = -0.7; // looking down does not tilt or slow the walk
        c.key(KeyCode::KeyW, true);
        for _ in 0..30 {
            c.update(1.0 / 30.0, ground.iter());
        }
        assert!(
            approx(c.position, Vec3::new(-WALK_SPEED, EYE_HEIGHT, 0.0)),
            "{:?}",
            c.position
        );
        c.key(KeyCode::ShiftLeft, true);
        for _ in 0..30 {
            c.update(1.0 / 30.0, ground.iter());
        }
        assert!(
            approx(c.position, Vec3::new(-WALK_SPEED - RUN_SPEED, EYE_HEIGHT, 0.0)),
            "{:?}",
            c.position
        );
        c.release_all();
        c.key(KeyCode::KeyD, true); // strafe right of -X is -Z
        for _ in 0..30 {
            c.update(1.0 / 30.0, ground.iter());
        }
        assert!((c.position.z + WALK_SPEED).abs() < 1e-3, "{:?}", c.position);
        assert!(c.grounded);
    }

    #[test]
    fn space_jumps_only_from_the_ground_and_mouse_look_needs_the_grab() {
        let ground = floor();
        let mut c = walker(0.0);
        c.update(1.0 / 30.0, ground.iter());
        c.key(KeyCode::Space, true);
        c.update(1.0 / 30.0, ground.iter());
        assert!(c.position.y > EYE_HEIGHT && !c.grounded);
        let mut peak = 0.0f32;
        for _ in 0..60 {
            c.update(1.0 / 30.0, ground.iter()); // holding Space: lands, jumps again
            peak = peak.max(c.position.y - EYE_HEIGHT);
        }
        let jump_height = JUMP_SPEED * JUMP_SPEED / (2.0 * GRAVITY);
        assert!(peak <= jump_height + 0.05 && peak > jump_height * 0.8, "{peak}");
        c.mouse_motion(Vec2::new(100.0, 0.0));
        c.update(1.0 / 30.0, ground.iter());
        assert_eq!(c.yaw, 0.0);
        c.mouse_look = true;
        c.mouse_motion(Vec2::new(100.0, 0.0));
        c.update(1.0 / 30.0, ground.iter());
        assert!(c.yaw < -0.1);
    }

    /// The shipped level: from the start camera, walking (and running, and jumping) in
    /// any of 24 headings for 12 s never leaves the hall or the alcove.
    #[test]
    fn collision_keeps_the_player_inside_the_level() {
        use crate::play::collision::Colliders;
        let scene = engine::scene::Scene::load(&engine::scene::default_scene_path().unwrap()).unwrap();
        let colliders = Colliders::of_static(&scene.world, &scene.assets);
        let camera = scene.camera(Some("main")).unwrap();
        let start = *scene.world.get::<&Transform>(camera).unwrap();
        let inside = |p: Vec3| {
            let hall = p.x > -8.0 && p.x < 8.4 && p.z > -6.0 && p.z < 6.0;
            let alcove = p.x >= 8.0 && p.x < 13.0 && p.z > -2.5 && p.z < 2.5;
            (hall || alcove) && p.y >= EYE_HEIGHT - 1e-3 && p.y < 5.0
        };
        for i in 0..24 {
            let mut c = CameraController::from_transform(&start, 5.0);
            c.set_mode(Mode::Walk);
            c.yaw += i as f32 * 15f32.to_radians();
            c.key(KeyCode::KeyW, true);
            if i % 2 == 0 {
                c.key(KeyCode::ShiftLeft, true);
            }
            if i % 3 == 0 {
                c.key(KeyCode::Space, true);
            }
            for frame in 0..360 {
                // Turn a little now and then, to scrape along the walls.
                if frame % 90 == 45 {
                    c.yaw += 0.6;
                }
                c.update(1.0 / 30.0, colliders.boxes.iter());
                assert!(
                    inside(c.position),
                    "heading {i}, frame {frame}: {:?} left the level",
                    c.position
                );
            }
        }
    }
}
