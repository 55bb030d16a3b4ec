//! Scripted camera paths: named key sequences in a scene file (`camera_paths`), played by
//! `game play --path NAME` so tests, benchmarks and the README see the level the same
//! way every run. Positions and look-at targets follow uniform Catmull-Rom splines
//! through the keys, so the camera moves smoothly through every key; before the first
//! and after the last key it holds still.

use crate::components::Transform;
use glam::Vec3;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraPath {
    pub name: String,
    pub keys: Vec<CameraKey>,
    /// Switches made at given times, so a scripted run is reproducible.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub events: Vec<PathEvent>,
}

/// At `time` seconds into the path, put switchable `switch` in state `state`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PathEvent {
    pub time: f32,
    pub switch: String,
    pub state: String,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraKey {
    /// Seconds from the start of the path; strictly increasing.
    pub time: f32,
    pub position: [f32; 3],
    pub look_at: [f32; 3],
}

impl CameraPath {
    /// Why the path cannot be played, if it cannot.
    pub fn problem(&self) -> Option<String> {
        if self.keys.len() < 2 {
            return Some(format!("camera path `{}` needs at least two keys", self.name));
        }
        for (i, k) in self.keys.iter().enumerate() {
            use crate::ranges::{POSITION, TIME_S};
            if !TIME_S.contains(k.time) {
                return Some(format!(
                    "camera path `{}`: key {i} time {} is outside {TIME_S}",
                    self.name, k.time
                ));
            }
            for (what, point) in [("position", k.position), ("look_at", k.look_at)] {
                if let Some(v) = POSITION.first_outside(&point) {
                    return Some(format!(
                        "camera path `{}`: key {i} {what} {point:?} has {v}, outside {POSITION}",
                        self.name
                    ));
                }
            }
            if Vec3::from(k.position).distance(Vec3::from(k.look_at)) < 1e-4 {
                return Some(format!(
                    "camera path `{}`: key {i} looks at its own position",
                    self.name
                ));
            }
            if i > 0 && k.time <= self.keys[i - 1].time {
                return Some(format!(
                    "camera path `{}`: key {i} time {} is not after key {} time {}",
                    self.name,
                    k.time,
                    i - 1,
                    self.keys[i - 1].time
                ));
            }
        }
        None
    }

    pub fn duration(&self) -> f32 {
        self.keys.last().map_or(0.0, |k| k.time)
    }

    /// The camera transform `t` seconds into the path.
    pub fn sample(&self, t: f32) -> Transform {
        let keys = &self.keys;
        let last = keys.len() - 1;
        let i = keys
            .iter()
            .rposition(|k| k.time <= t)
            .unwrap_or(0)
            .min(last.saturating_sub(1));
        let (k1, k2) = (&keys[i], &keys[(i + 1).min(last)]);
        let span = (k2.time - k1.time).max(1e-6);
        let u = ((t - k1.time) / span).clamp(0.0, 1.0);
        let k0 = &keys[i.saturating_sub(1)];
        let k3 = &keys[(i + 2).min(last)];
        let position = catmull_rom(k0.position, k1.position, k2.position, k3.position, u);
        let target = catmull_rom(k0.look_at, k1.look_at, k2.look_at, k3.look_at, u);
        Transform::looking_at(position, target, Vec3::Y)
    }
}

fn catmull_rom(p0: [f32; 3], p1: [f32; 3], p2: [f32; 3], p3: [f32; 3], u: f32) -> Vec3 {
    let (p0, p1, p2, p3) = (Vec3::from(p0), Vec3::from(p1), Vec3::from(p2), Vec3::from(p3));
    let (u2, u3) = (u * u, u * u * u);
    0.5 * (2.0 * p1 + (p2 - p0) * u + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * u2 + (3.0 * p1 - p0 - 3.0 * p2 + p3) * u3)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn path() -> CameraPath {
        let key = |time, x: f32| CameraKey {
            time,
            position: [x, 1.0, 0.0],
            look_at: [x, 1.0, -5.0],
        };
        CameraPath {
            name: "p".into(),
            keys: vec![key(0.0, 0.0), key(1.0, 2.0), key(3.0, 3.0)],
            events: Vec::new(),
        }
    }

    #[test]
    fn passes_through_every_key_and_holds_at_the_ends() {
        let p = path();
        assert!(p.problem().is_none());
        for k in &p.keys {
            let t = p.sample(k.time);
            assert!(t.translation.distance(k.position.into()) < 1e-5, "{:?}", t.translation);
        }
        assert!(p.sample(-1.0).translation.distance(Vec3::new(0.0, 1.0, 0.0)) < 1e-5);
        assert!(p.sample(10.0).translation.distance(Vec3::new(3.0, 1.0, 0.0)) < 1e-5);
        let forward = p.sample(0.5).rotation * Vec3::NEG_Z;
        assert!(forward.distance(Vec3::NEG_Z) < 1e-4, "{forward:?}");
    }

    #[test]
    fn rejects_unplayable_paths() {
        let mut p = path();
        p.keys[2].time = 1.0;
        assert!(p.problem().unwrap().contains("not after"));
        p.keys.truncate(1);
        assert!(p.problem().unwrap().contains("two keys"));
    }
}
