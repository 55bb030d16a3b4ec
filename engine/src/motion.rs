//! The components that move an entity over time: a spin about an axis, a loop of
//! waypoints, a bob up and down, and the sun's daily arc. Scene files set them (their
//! fields are the file's); `systems::animate` applies them each frame. Input: the scene's
//! values and the time passed; output: where each says its entity is (or, for the sun,
//! where the light comes from). `components.rs` names them with the other components.

use glam::Vec3;
use serde::{Deserialize, Serialize};

/// Turns the entity about a world axis through its own position at a constant rate
/// (a sun crossing the sky, a rotating object). Applied by `systems::animate`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spin {
    pub axis: [f32; 3],
    pub deg_per_second: f32,
}

/// Moves the entity around a closed loop of world-space waypoints at a constant speed
/// (a patrolling sled, a rolling ball). Applied by `systems::animate`; with `Spin` or
/// `Bob` on the same entity, those apply on top.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PathFollow {
    pub points: Vec<[f32; 3]>,
    /// Metres per second along the loop.
    pub speed: f32,
    /// Metres travelled so far (state, not scene data).
    #[serde(skip)]
    pub travelled: f32,
}

impl PathFollow {
    /// Length of the closed loop.
    pub fn length(&self) -> f32 {
        let n = self.points.len();
        (0..n)
            .map(|i| Vec3::from(self.points[i]).distance(Vec3::from(self.points[(i + 1) % n])))
            .sum()
    }

    /// The point `distance` metres along the closed loop (wrapping).
    pub fn point_at(&self, distance: f32) -> Vec3 {
        let n = self.points.len();
        let length = self.length();
        if n == 0 {
            return Vec3::ZERO;
        }
        if length <= 0.0 {
            return self.points[0].into();
        }
        let mut left = distance.rem_euclid(length);
        for i in 0..n {
            let (a, b) = (Vec3::from(self.points[i]), Vec3::from(self.points[(i + 1) % n]));
            let segment = a.distance(b);
            if left <= segment && segment > 0.0 {
                return a.lerp(b, left / segment);
            }
            left -= segment;
        }
        self.points[0].into()
    }
}

/// Bobs the entity up and down about where it started (a floating crystal).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bob {
    /// Metres from the rest height to the top (and bottom) of the motion.
    pub height: f32,
    pub period_s: f32,
    /// Seconds into the motion (state; the scene may set it to desynchronise entities).
    #[serde(default)]
    pub phase_s: f32,
    /// The offset currently applied to the translation (state).
    #[serde(skip)]
    pub applied: f32,
}

impl Bob {
    pub fn offset(&self) -> f32 {
        self.height * libm::sinf(std::f32::consts::TAU * self.phase_s / self.period_s)
    }
}

/// Drives a directional light along the sun's daily arc: time of day. The sun rises in
/// the east at `sunrise`, culminates at `noon_elevation_deg` above the horizon toward
/// `noon_azimuth_deg` at the midpoint, and sets in the west at `sunset`; the clock
/// loops over daylight only (night is skipped: a dark indoor level is no use). Advanced
/// by `systems::animate` unless paused; `systems::scrub_day` moves it by hand.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DayCycle {
    /// Hour of day now (in [sunrise, sunset)).
    pub hour: f32,
    /// Real seconds per in-game hour.
    pub seconds_per_hour: f32,
    /// Heading of the noon sun, degrees about +Y: 0 means it stands toward +Z, 90 toward +X.
    #[serde(default)]
    pub noon_azimuth_deg: f32,
    pub noon_elevation_deg: f32,
    #[serde(default = "default_sunrise")]
    pub sunrise: f32,
    #[serde(default = "default_sunset")]
    pub sunset: f32,
    #[serde(default)]
    pub paused: bool,
}

fn default_sunrise() -> f32 {
    6.0
}
fn default_sunset() -> f32 {
    18.0
}

impl DayCycle {
    /// Unit vector from the scene toward the sun at the current hour.
    pub fn to_sun(&self) -> Vec3 {
        let az = self.noon_azimuth_deg.to_radians();
        let el = self.noon_elevation_deg.to_radians();
        // libm, as everywhere the bake hash looks (the sun's direction is in it).
        let noon = Vec3::new(libm::sinf(az), 0.0, libm::cosf(az));
        // East is to the left of someone facing the noon sun (north of the tropics).
        let east = Vec3::Y.cross(noon);
        let theta = std::f32::consts::PI * (self.hour - self.sunrise) / (self.sunset - self.sunrise);
        let arc_top = noon * libm::cosf(el) + Vec3::Y * libm::sinf(el);
        (east * libm::cosf(theta) + arc_top * libm::sinf(theta)).normalize()
    }

    /// Moves the clock by `hours`, looping over daylight.
    pub fn advance(&mut self, hours: f32) {
        let day = self.sunset - self.sunrise;
        self.hour = self.sunrise + (self.hour - self.sunrise + hours).rem_euclid(day);
    }
}
