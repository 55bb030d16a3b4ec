//! Render settings: read from the scene file's `settings: (...)` block and overridable
//! per run with `--set KEY=VALUE`. Every key that `set` accepts is listed in [`KEYS`].

use crate::error::{EngineError, Result};
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Tonemap {
    /// ACES filmic fit (Narkowicz 2015): the default for viewing.
    #[default]
    Aces,
    Reinhard,
    /// No curve, only clamp to [0, 1]: lets tests compare against closed-form shading.
    Clamp,
}

/// Hemisphere ambient: `sky` from above, `ground` from below, blended by the normal's Y.
/// Stands in for indirect light until local cubemaps provide it; also the background.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AmbientSettings {
    pub sky: [f32; 3],
    pub ground: [f32; 3],
    pub intensity: f32,
}

impl Default for AmbientSettings {
    fn default() -> Self {
        AmbientSettings {
            sky: [0.55, 0.65, 0.8],
            ground: [0.25, 0.22, 0.2],
            intensity: 0.3,
        }
    }
}

/// What renders shadows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum ShadowMode {
    /// LC shadows for the room's boundary, shadow maps for interior objects.
    #[default]
    Lc,
    /// Shadow maps for everything, the static shell included (what a renderer without
    /// LC must do when the light moves).
    Shadowmap,
    /// No shadows.
    None,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ShadowSettings {
    pub mode: ShadowMode,
    /// LC shadows (with mode `Lc`).
    pub lc: bool,
    /// Shadow maps (with modes `Lc` and `Shadowmap`).
    pub map: bool,
    /// Shadow map edge in texels.
    pub map_size: u32,
    /// PCF kernel edge in taps (1 = a single comparison).
    pub pcf: u32,
}

impl Default for ShadowSettings {
    fn default() -> Self {
        ShadowSettings {
            mode: ShadowMode::Lc,
            lc: true,
            map: true,
            map_size: 1024,
            pcf: 3,
        }
    }
}

impl ShadowSettings {
    /// Whether LC shadows are on.
    pub fn lc_on(&self) -> bool {
        self.mode == ShadowMode::Lc && self.lc
    }

    /// Whether shadow maps are on (for the casters the mode gives them).
    pub fn maps_on(&self) -> bool {
        self.mode != ShadowMode::None && self.map
    }

    /// The PCF kernel's radius in taps (its edge is `pcf` = 2r + 1).
    pub fn pcf_radius(&self) -> u32 {
        self.pcf.max(1) / 2
    }
}

/// What a planar reflector's mirrored view draws.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum PlanarMode {
    Off,
    /// Dynamic entities only, over a transparent target: the static room comes from the
    /// local cubemap.
    #[default]
    Dynamic,
    /// The whole scene (the classic technique, for comparison).
    All,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ReflectionSettings {
    pub planar: PlanarMode,
    /// Local-cubemap reflections (off: the hemisphere ambient, or the planar view alone).
    pub lc: bool,
}

impl Default for ReflectionSettings {
    fn default() -> Self {
        ReflectionSettings {
            planar: PlanarMode::Dynamic,
            lc: true,
        }
    }
}

/// Local-cubemap lookups.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LcSettings {
    /// Probes contribute reflections and refractions (off: hemisphere ambient only).
    pub probes: bool,
    /// Ray-box local correction of every lookup (off: the "infinite" cubemap lookup).
    pub correction: bool,
    /// Refraction through transmissive materials from the probes (off: they show the
    /// ambient term through them).
    pub refraction: bool,
}

impl Default for LcSettings {
    fn default() -> Self {
        LcSettings {
            probes: true,
            correction: true,
            refraction: true,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RenderSettings {
    /// Linear multiplier applied before tone mapping.
    pub exposure: f32,
    pub tonemap: Tonemap,
    pub ambient: AmbientSettings,
    pub lc: LcSettings,
    pub shadows: ShadowSettings,
    pub reflections: ReflectionSettings,
    /// GPU timestamp queries per pass (costs a little; off unless asked).
    pub profiling: bool,
    /// What the forward pass outputs: the shaded image, or one term of it (editor views).
    /// A view setting, not part of a scene file.
    #[serde(skip)]
    pub debug_view: DebugView,
}

/// A single term of the shading in place of the image (editor debug views).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum DebugView {
    #[default]
    None,
    /// The LC shadow visibility of the direct lights (light-weighted; RGB shows tints).
    LcVisibility,
    /// The reflection term alone (local cubemaps + planar, before Fresnel).
    Reflection,
}

impl DebugView {
    /// Each view's names (`--set debug.view=NAME`, `game edit --view NAME`); `shaded` is
    /// the editor's word for the plain image.
    pub const NAMES: &[(&str, DebugView)] = &[
        ("none", DebugView::None),
        ("shaded", DebugView::None),
        ("lc-visibility", DebugView::LcVisibility),
        ("reflection", DebugView::Reflection),
    ];

    /// The forward shader's `DEBUG_VIEW` constant (`shaders/common/variant.wgsl`).
    pub fn code(self) -> u32 {
        match self {
            DebugView::None => 0,
            DebugView::LcVisibility => 1,
            DebugView::Reflection => 2,
        }
    }
}

impl std::str::FromStr for DebugView {
    type Err = String;

    fn from_str(name: &str) -> std::result::Result<Self, String> {
        let name = name.trim().to_ascii_lowercase();
        Self::NAMES
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, v)| *v)
            .ok_or_else(|| {
                let names: Vec<&str> = Self::NAMES.iter().map(|(n, _)| *n).collect();
                format!("`{name}` is not one of {}", names.join(", "))
            })
    }
}

impl Default for RenderSettings {
    fn default() -> Self {
        RenderSettings {
            exposure: 1.0,
            tonemap: Tonemap::default(),
            ambient: AmbientSettings::default(),
            lc: LcSettings::default(),
            shadows: ShadowSettings::default(),
            reflections: ReflectionSettings::default(),
            profiling: false,
            debug_view: DebugView::None,
        }
    }
}

/// Keys accepted by [`RenderSettings::set`], with the value each takes.
pub const KEYS: &[(&str, &str)] = &[
    ("exposure", "number > 0"),
    ("tonemap", "aces | reinhard | clamp"),
    ("ambient.sky", "r,g,b"),
    ("ambient.ground", "r,g,b"),
    ("ambient.intensity", "number >= 0"),
    ("lc.probes", "true | false"),
    ("lc.correction", "true | false"),
    ("lc.refraction", "true | false"),
    ("shadows.mode", "lc | shadowmap | none"),
    ("shadows.lc", "true | false"),
    ("shadows.map", "true | false"),
    ("shadows.map_size", "power of two in 128..=8192"),
    ("shadows.pcf", "odd number in 1..=9"),
    ("reflections.planar", "off | dynamic | all"),
    ("reflections.lc", "on | off"),
    ("reflections.mode", "lc | lc+planar | planar-all"),
    ("profiling", "true | false"),
    ("debug.view", "none | shaded | lc-visibility | reflection"),
];

fn bad(key: &str, message: String) -> EngineError {
    EngineError::Setting {
        key: key.to_string(),
        message,
    }
}

fn parse_f32(key: &str, value: &str) -> Result<f32> {
    value
        .trim()
        .parse::<f32>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| bad(key, format!("`{value}` is not a finite number")))
}

fn parse_rgb(key: &str, value: &str) -> Result<[f32; 3]> {
    let parts: Vec<&str> = value.split(',').collect();
    if parts.len() != 3 {
        return Err(bad(key, format!("`{value}` is not r,g,b")));
    }
    let mut out = [0.0; 3];
    for (o, p) in out.iter_mut().zip(parts) {
        *o = parse_f32(key, p)?;
        if *o < 0.0 {
            return Err(bad(key, format!("`{value}` has a negative component")));
        }
    }
    Ok(out)
}

fn parse_bool(key: &str, value: &str) -> Result<bool> {
    match value.trim() {
        "true" | "on" | "1" => Ok(true),
        "false" | "off" | "0" => Ok(false),
        _ => Err(bad(key, format!("`{value}` is not true/false"))),
    }
}

impl RenderSettings {
    /// Applies one `KEY=VALUE` override.
    pub fn set(&mut self, key: &str, value: &str) -> Result<()> {
        match key {
            "exposure" => {
                let v = parse_f32(key, value)?;
                if v <= 0.0 {
                    return Err(bad(key, format!("{v} must be > 0")));
                }
                self.exposure = v;
            }
            "tonemap" => {
                self.tonemap = match value.trim().to_ascii_lowercase().as_str() {
                    "aces" => Tonemap::Aces,
                    "reinhard" => Tonemap::Reinhard,
                    "clamp" => Tonemap::Clamp,
                    _ => return Err(bad(key, format!("`{value}` is not one of aces, reinhard, clamp"))),
                }
            }
            "ambient.sky" => self.ambient.sky = parse_rgb(key, value)?,
            "ambient.ground" => self.ambient.ground = parse_rgb(key, value)?,
            "ambient.intensity" => {
                let v = parse_f32(key, value)?;
                if v < 0.0 {
                    return Err(bad(key, format!("{v} must be >= 0")));
                }
                self.ambient.intensity = v;
            }
            "lc.probes" => self.lc.probes = parse_bool(key, value)?,
            "lc.correction" => self.lc.correction = parse_bool(key, value)?,
            "lc.refraction" => self.lc.refraction = parse_bool(key, value)?,
            "shadows.mode" => {
                self.shadows.mode = match value.trim().to_ascii_lowercase().as_str() {
                    "lc" => ShadowMode::Lc,
                    "shadowmap" => ShadowMode::Shadowmap,
                    "none" => ShadowMode::None,
                    _ => return Err(bad(key, format!("`{value}` is not one of lc, shadowmap, none"))),
                }
            }
            "shadows.lc" => self.shadows.lc = parse_bool(key, value)?,
            "shadows.map" => self.shadows.map = parse_bool(key, value)?,
            "shadows.map_size" => {
                let v: u32 = value
                    .trim()
                    .parse()
                    .map_err(|_| bad(key, format!("`{value}` is not a whole number")))?;
                if !(128..=8192).contains(&v) || !v.is_power_of_two() {
                    return Err(bad(key, format!("{v} must be a power of two in 128..=8192")));
                }
                self.shadows.map_size = v;
            }
            "shadows.pcf" => {
                let v: u32 = value
                    .trim()
                    .parse()
                    .map_err(|_| bad(key, format!("`{value}` is not a whole number")))?;
                if !(1..=9).contains(&v) || v.is_multiple_of(2) {
                    return Err(bad(key, format!("{v} must be odd, in 1..=9")));
                }
                self.shadows.pcf = v;
            }
            "reflections.planar" => {
                self.reflections.planar = match value.trim().to_ascii_lowercase().as_str() {
                    "off" => PlanarMode::Off,
                    "dynamic" => PlanarMode::Dynamic,
                    "all" => PlanarMode::All,
                    _ => return Err(bad(key, format!("`{value}` is not one of off, dynamic, all"))),
                }
            }
            "reflections.lc" => self.reflections.lc = parse_bool(key, value)?,
            "reflections.mode" => {
                (self.reflections.lc, self.reflections.planar) = match value.trim().to_ascii_lowercase().as_str() {
                    "lc" => (true, PlanarMode::Off),
                    "lc+planar" => (true, PlanarMode::Dynamic),
                    "planar-all" => (false, PlanarMode::All),
                    _ => return Err(bad(key, format!("`{value}` is not one of lc, lc+planar, planar-all"))),
                }
            }
            "profiling" => self.profiling = parse_bool(key, value)?,
            "debug.view" => self.debug_view = value.parse().map_err(|e| bad(key, e))?,
            _ => {
                let known: Vec<&str> = KEYS.iter().map(|(k, _)| *k).collect();
                return Err(bad(key, format!("unknown setting; known: {}", known.join(", "))));
            }
        }
        Ok(())
    }

    /// Applies `KEY=VALUE` strings in order (as given on the command line).
    pub fn apply_overrides<S: AsRef<str>>(&mut self, overrides: &[S]) -> Result<()> {
        for o in overrides {
            let o = o.as_ref();
            let (k, v) = o
                .split_once('=')
                .ok_or_else(|| bad(o, "expected KEY=VALUE".to_string()))?;
            self.set(k.trim(), v)?;
        }
        Ok(())
    }
}
