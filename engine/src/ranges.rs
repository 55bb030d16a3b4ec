//! The range every number of a scene file must lie in, and why. Input: a value read from
//! a scene; output: whether it is allowed, and the range written as the scene manual's
//! table (`docs/scenes.md`) writes it. `build.rs` checks each field against the range named here, so the
//! table below is the whole rule (a test holds docs/scenes.md to it). Below the scene loader
//! and the camera paths, which both check against it.

/// An interval of allowed values; NaN and infinities are in none.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    pub min: f32,
    pub max: f32,
    /// The lower end itself is not allowed (a size must be > 0).
    pub min_excluded: bool,
}

impl Range {
    /// `[min, max]`.
    pub const fn closed(min: f32, max: f32) -> Range {
        Range {
            min,
            max,
            min_excluded: false,
        }
    }

    /// `(min, max]`.
    pub const fn above(min: f32, max: f32) -> Range {
        Range {
            min,
            max,
            min_excluded: true,
        }
    }

    pub fn contains(&self, v: f32) -> bool {
        let low = if self.min_excluded { v > self.min } else { v >= self.min };
        low && v <= self.max
    }

    /// The first of `values` outside the range, if any.
    pub fn first_outside(&self, values: &[f32]) -> Option<f32> {
        values.iter().copied().find(|v| !self.contains(*v))
    }
}

impl std::fmt::Display for Range {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let open = if self.min_excluded { '(' } else { '[' };
        write!(f, "{open}{}, {}]", self.min, self.max)
    }
}

/// Positions in metres: beyond 100 km an f32 position is coarser than a centimetre.
pub const POSITION: Range = Range::closed(-1.0e5, 1.0e5);
/// Euler angles in degrees: one turn either way.
pub const ANGLE_DEG: Range = Range::closed(-360.0, 360.0);
/// Scale factors: positive (a negative scale would turn faces inside out, zero cannot be
/// inverted), within eight orders of magnitude.
pub const SCALE: Range = Range::closed(1.0e-4, 1.0e4);
/// Box sizes and distances in metres (influence sizes, light ranges, collect radii).
pub const SIZE: Range = Range::above(0.0, 2.0e5);
/// Margins in metres that may be zero (a probe's blend margin).
pub const MARGIN: Range = Range::closed(0.0, 100.0);
/// Albedo and material factors: glTF's range.
pub const UNIT: Range = Range::closed(0.0, 1.0);
/// Emitted radiance, linear: high-dynamic-range glow, not a light source.
pub const EMISSIVE: Range = Range::closed(0.0, 1.0e3);
/// A light's intensity (its colour is `UNIT`).
pub const INTENSITY: Range = Range::closed(0.0, 1.0e5);
/// LC shadow softness, transmittance mips per metre.
pub const SOFTNESS: Range = Range::closed(0.0, 64.0);
/// Index of refraction: vacuum to beyond diamond.
pub const IOR: Range = Range::closed(1.0, 4.0);
/// IOR spread between red and blue.
pub const DISPERSION: Range = Range::closed(0.0, 0.5);
/// Metres per texture repeat of world-aligned coordinates.
pub const WORLD_UV_TILE: Range = Range::above(0.0, 1.0e4);
/// Times in seconds (path keys and events, bob phases).
pub const TIME_S: Range = Range::closed(0.0, 1.0e6);
/// Durations in seconds that must pass (a bob's period).
pub const PERIOD_S: Range = Range::above(0.0, 1.0e6);
/// Speeds in metres per second.
pub const SPEED: Range = Range::closed(0.0, 1.0e3);
/// Spin rates in degrees per second, either way.
pub const SPIN_RATE: Range = Range::closed(-3.6e4, 3.6e4);
/// A bob's height in metres, either way.
pub const BOB_HEIGHT: Range = Range::closed(-1.0e3, 1.0e3);
/// Hours of the day.
pub const HOUR: Range = Range::closed(0.0, 24.0);
/// Seconds of play per hour of the day cycle (0: the sun stands still).
pub const SECONDS_PER_HOUR: Range = Range::closed(0.0, 1.0e6);
/// The sun's elevation at noon.
pub const NOON_ELEVATION_DEG: Range = Range::closed(0.0, 90.0);
/// A camera's near plane in metres.
pub const NEAR: Range = Range::above(0.0, 1.0e3);
/// A camera's far plane in metres (and after its near plane).
pub const FAR: Range = Range::above(0.0, 1.0e6);
/// A camera's vertical field of view.
pub const FOV_Y_DEG: Range = Range::above(0.0, 179.0);
/// A planar reflector's resolution relative to the view's.
pub const PLANAR_SCALE: Range = Range::above(0.0, 2.0);

/// One row of the scene values table (`docs/scenes.md`): the fields, their range, the unit or the reason.
pub struct FieldRange {
    pub fields: &'static str,
    pub range: Range,
    pub note: &'static str,
}

/// Every number a scene takes, with its range (the "Scene values" table of `docs/scenes.md`).
pub const FIELDS: &[FieldRange] = &[
    FieldRange {
        fields: "`translation`, `look_at`, `bake_point`, influence `center`, path `points`, camera path `position` and `look_at`, spin `axis`",
        range: POSITION,
        note: "metres; beyond 100 km an f32 position is coarser than a centimetre",
    },
    FieldRange {
        fields: "`rotation_deg` (entity, switch state, influence), day cycle `noon_azimuth_deg`",
        range: ANGLE_DEG,
        note: "degrees",
    },
    FieldRange {
        fields: "`scale` (entity, switch state)",
        range: SCALE,
        note: "positive: a negative scale turns faces inside out, zero cannot be inverted",
    },
    FieldRange {
        fields: "influence `size`, light `range`, collectible `radius`",
        range: SIZE,
        note: "metres",
    },
    FieldRange {
        fields: "probe `blend_margin`",
        range: MARGIN,
        note: "metres",
    },
    FieldRange {
        fields: "`base_color` (RGBA), `metallic`, `roughness`, `transmission`, light `color`",
        range: UNIT,
        note: "linear; a light's brightness is its intensity",
    },
    FieldRange {
        fields: "`emissive`",
        range: EMISSIVE,
        note: "linear radiance",
    },
    FieldRange {
        fields: "light `intensity`",
        range: INTENSITY,
        note: "scales the light's colour",
    },
    FieldRange {
        fields: "light `softness`",
        range: SOFTNESS,
        note: "transmittance mips per metre",
    },
    FieldRange {
        fields: "`ior`",
        range: IOR,
        note: "vacuum to beyond diamond",
    },
    FieldRange {
        fields: "`dispersion`",
        range: DISPERSION,
        note: "IOR spread red to blue",
    },
    FieldRange {
        fields: "`world_uv`",
        range: WORLD_UV_TILE,
        note: "metres per repeat",
    },
    FieldRange {
        fields: "camera path key `time`, event `time` (and within its path), bob `phase_s`",
        range: TIME_S,
        note: "seconds",
    },
    FieldRange {
        fields: "bob `period_s`",
        range: PERIOD_S,
        note: "seconds",
    },
    FieldRange {
        fields: "path `speed`",
        range: SPEED,
        note: "metres per second",
    },
    FieldRange {
        fields: "spin `deg_per_second`",
        range: SPIN_RATE,
        note: "either way",
    },
    FieldRange {
        fields: "bob `height`",
        range: BOB_HEIGHT,
        note: "metres, either way",
    },
    FieldRange {
        fields: "day cycle `hour`, `sunrise`, `sunset` (sunrise before sunset)",
        range: HOUR,
        note: "hours",
    },
    FieldRange {
        fields: "day cycle `seconds_per_hour`",
        range: SECONDS_PER_HOUR,
        note: "0: the sun stands still",
    },
    FieldRange {
        fields: "day cycle `noon_elevation_deg`",
        range: NOON_ELEVATION_DEG,
        note: "degrees",
    },
    FieldRange {
        fields: "camera `near`",
        range: NEAR,
        note: "metres",
    },
    FieldRange {
        fields: "camera `far` (beyond `near`)",
        range: FAR,
        note: "metres",
    },
    FieldRange {
        fields: "camera `fov_y_deg`",
        range: FOV_Y_DEG,
        note: "degrees",
    },
    FieldRange {
        fields: "planar reflector `resolution_scale`",
        range: PLANAR_SCALE,
        note: "of the view's resolution",
    },
];

/// The table as `docs/scenes.md` writes it.
pub fn markdown_table() -> String {
    let mut out = String::from("| field | allowed | note |\n| --- | --- | --- |\n");
    for f in FIELDS {
        out.push_str(&format!("| {} | {} | {} |\n", f.fields, f.range, f.note));
    }
    out
}
