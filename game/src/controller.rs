//! Camera controller for `play`: fly with WASD (+ Q/E down/up, Shift faster), look with
//! the right mouse button, orbit around the point ahead with the left mouse button,
//! dolly with the wheel. Input is collected from window events and applied once per
//! frame with the frame's time step, so motion does not depend on the frame rate.

use engine::components::Transform;
use engine::glam::{Quat, Vec2, Vec3};
use std::collections::HashSet;
use winit::keyboard::KeyCode;

#[derive(Clone, Debug)]
pub struct CameraController {
    pub position: Vec3,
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
            position: t.translation,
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

    pub fn mouse_motion(&mut self, delta: Vec2) {
        if self.look || self.orbit {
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

    /// Applies this frame's input over `dt` seconds.
    pub fn update(&mut self, dt: f32) {
        let dt = dt.clamp(0.0, 0.25);
        let rotate = self.mouse_delta * self.sensitivity;
        self.mouse_delta = Vec2::ZERO;
        if self.orbit {
            let pivot = self.position + self.forward() * self.orbit_distance;
            self.yaw -= rotate.x;
            self.pitch = (self.pitch - rotate.y).clamp(-MAX_PITCH, MAX_PITCH);
            self.position = pivot - self.forward() * self.orbit_distance;
        } else if self.look {
            self.yaw -= rotate.x;
            self.pitch = (self.pitch - rotate.y).clamp(-MAX_PITCH, MAX_PITCH);
        }
        if self.scroll != 0.0 {
            // Each wheel line moves 10% of the way to the pivot, never through it.
            let step = self.orbit_distance * (1.0 - 0.9f32.powf(self.scroll));
            let step = step.min(self.orbit_distance - 0.1);
            self.position += self.forward() * step;
            self.orbit_distance -= step;
            self.scroll = 0.0;
        }
        let held = |k: KeyCode| if self.keys.contains(&k) { 1.0 } else { 0.0 };
        let right = self.rotation() * Vec3::X;
        let forward = self.forward();
        let wish = forward * (held(KeyCode::KeyW) - held(KeyCode::KeyS))
            + right * (held(KeyCode::KeyD) - held(KeyCode::KeyA))
            + Vec3::Y * (held(KeyCode::KeyE) - held(KeyCode::KeyQ));
        if wish != Vec3::ZERO {
            let boost = if self.keys.contains(&KeyCode::ShiftLeft) || self.keys.contains(&KeyCode::ShiftRight) {
                4.0
            } else {
                1.0
            };
            self.position += wish.normalize() * self.speed * boost * dt;
        }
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
        c.update(0.25);
        assert!(approx(c.position, Vec3::new(0.0, 0.0, -1.0)), "{:?}", c.position);
        c.key(KeyCode::KeyW, false);
        c.key(KeyCode::KeyD, true);
        c.update(0.25);
        assert!(approx(c.position, Vec3::new(1.0, 0.0, -1.0)), "{:?}", c.position);
    }

    #[test]
    fn orbit_keeps_the_pivot_fixed() {
        let mut c = CameraController::from_transform(&Transform::from_translation(Vec3::new(0.0, 0.0, 5.0)), 5.0);
        let pivot = c.position + c.forward() * c.orbit_distance;
        c.mouse_button(true, true);
        c.mouse_motion(Vec2::new(200.0, -50.0));
        c.update(0.016);
        let pivot_after = c.position + c.forward() * c.orbit_distance;
        assert!(approx(pivot, pivot_after), "{pivot:?} vs {pivot_after:?}");
        assert!((c.position - pivot).length() - 5.0 < 1e-4);
        assert!(c.yaw.abs() > 0.1);
    }

    #[test]
    fn pitch_is_clamped_and_motion_without_buttons_is_ignored() {
        let mut c = CameraController::from_transform(&Transform::IDENTITY, 1.0);
        c.mouse_motion(Vec2::new(1000.0, 1000.0));
        c.update(0.016);
        assert_eq!(c.yaw, 0.0);
        c.mouse_button(false, true);
        c.mouse_motion(Vec2::new(0.0, -100000.0));
        c.update(0.016);
        assert!(c.pitch <= MAX_PITCH + 1e-6);
    }
}
