//! Render settings: read from the scene file's `settings: (...)` block and overridable
//! per run with `--set KEY=VALUE`. [`SETTINGS`] is the one table of them: each key, its
//! type and allowed values, its help, and whether the play HUD and the editor show it;
//! `set`, the `--set` help, the HUD's rows and number keys and the editor's render panel
//! are all read from it. Keys that were merged into others still parse, with a warning
//! ([`DEPRECATED`]).

use crate::error::{EngineError, Result};
use serde::{Deserialize, Serialize};
use std::ops::RangeInclusive;
use std::str::FromStr;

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

/// What renders shadows. LC shadows cover the room's boundary (baked in the probes'
/// transmittance), shadow maps the interior objects; `Shadowmap` maps everything.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum ShadowMode {
    /// LC shadows for the room's boundary, shadow maps for interior objects.
    #[default]
    Lc,
    /// LC shadows only: interior objects cast no shadow.
    LcOnly,
    /// Shadow maps for interior objects only: the boundary casts no shadow.
    InteriorMaps,
    /// Shadow maps for everything, the static shell included (what a renderer without
    /// LC must do when the light moves).
    Shadowmap,
    /// No shadows.
    None,
}

impl ShadowMode {
    /// Whether LC shadows are on.
    pub fn lc_on(self) -> bool {
        matches!(self, ShadowMode::Lc | ShadowMode::LcOnly)
    }

    /// Whether shadow maps are on (for the casters the mode gives them).
    pub fn maps_on(self) -> bool {
        matches!(self, ShadowMode::Lc | ShadowMode::InteriorMaps | ShadowMode::Shadowmap)
    }

    /// The LC-family mode with LC shadows and interior shadow maps each on or off.
    pub fn with_parts(lc: bool, maps: bool) -> ShadowMode {
        match (lc, maps) {
            (true, true) => ShadowMode::Lc,
            (true, false) => ShadowMode::LcOnly,
            (false, true) => ShadowMode::InteriorMaps,
            (false, false) => ShadowMode::None,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ShadowSettings {
    pub mode: ShadowMode,
    /// Shadow map edge in texels.
    pub map_size: u32,
    /// PCF kernel edge in taps (1 = a single comparison).
    pub pcf: u32,
}

impl Default for ShadowSettings {
    fn default() -> Self {
        ShadowSettings {
            mode: ShadowMode::Lc,
            map_size: 1024,
            pcf: 3,
        }
    }
}

impl ShadowSettings {
    /// Whether LC shadows are on.
    pub fn lc_on(&self) -> bool {
        self.mode.lc_on()
    }

    /// Whether shadow maps are on (for the casters the mode gives them).
    pub fn maps_on(&self) -> bool {
        self.mode.maps_on()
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

/// Local-cubemap lookups (reflections are `reflections.lc`, shadows `shadows.mode`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LcSettings {
    /// Ray-box local correction of every lookup (off: the "infinite" cubemap lookup).
    pub correction: bool,
    /// Refraction through transmissive materials from the probes (off: they show the
    /// ambient term through them).
    pub refraction: bool,
}

impl Default for LcSettings {
    fn default() -> Self {
        LcSettings {
            correction: true,
            refraction: true,
        }
    }
}

impl RenderSettings {
    /// Whether any technique looks up the probes this frame.
    pub fn uses_probes(&self) -> bool {
        self.reflections.lc || self.lc.refraction || self.shadows.lc_on()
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
    /// Re-bakes during play.
    pub bake: BakeSettings,
    /// What the forward pass outputs: the shaded image, or one term of it (editor views).
    /// A view setting, not part of a scene file.
    #[serde(skip)]
    pub debug_view: DebugView,
}

/// Background re-bakes (`engine::rebake`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BakeSettings {
    /// Milliseconds of bake work a frame may spend (at least one bake step runs while a
    /// re-bake is due, so a slow GPU still makes progress).
    pub budget_ms: f32,
}

impl Default for BakeSettings {
    fn default() -> Self {
        // A quarter of a 60 Hz frame.
        BakeSettings { budget_ms: 4.0 }
    }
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

/// The forward shader's `DEBUG_VIEW` values (`shaders/common/variant.wgsl`'s
/// `DEBUG_VIEW_*`).
pub const DEBUG_VIEW_NONE: u32 = 0;
pub const DEBUG_VIEW_LC_VISIBILITY: u32 = 1;
pub const DEBUG_VIEW_REFLECTION: u32 = 2;

impl DebugView {
    /// The forward shader's `DEBUG_VIEW` override constant.
    pub fn code(self) -> u32 {
        match self {
            DebugView::None => DEBUG_VIEW_NONE,
            DebugView::LcVisibility => DEBUG_VIEW_LC_VISIBILITY,
            DebugView::Reflection => DEBUG_VIEW_REFLECTION,
        }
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
            bake: BakeSettings::default(),
            debug_view: DebugView::None,
        }
    }
}

/// An enumeration whose values have names on the command line and in the UI.
pub trait Named: Copy + PartialEq + Sized + 'static {
    /// Every value's name; a value may have two (an alias), the first is its own.
    const NAMES: &'static [(&'static str, Self)];

    fn name(self) -> &'static str {
        Self::NAMES
            .iter()
            .find(|(_, v)| *v == self)
            .map(|(n, _)| *n)
            .expect("every value is named")
    }

    fn parse_name(name: &str) -> std::result::Result<Self, String> {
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

macro_rules! parse_by_name {
    ($($t:ty),*) => {$(
        impl FromStr for $t {
            type Err = String;
            fn from_str(name: &str) -> std::result::Result<Self, String> {
                <$t as Named>::parse_name(name)
            }
        }
    )*};
}
parse_by_name!(Tonemap, ShadowMode, PlanarMode, DebugView, ReflectionPreset);

impl Named for Tonemap {
    const NAMES: &'static [(&'static str, Self)] = &[
        ("aces", Tonemap::Aces),
        ("reinhard", Tonemap::Reinhard),
        ("clamp", Tonemap::Clamp),
    ];
}

impl Named for ShadowMode {
    const NAMES: &'static [(&'static str, Self)] = &[
        ("lc", ShadowMode::Lc),
        ("lc-only", ShadowMode::LcOnly),
        ("interior-maps", ShadowMode::InteriorMaps),
        ("shadowmap", ShadowMode::Shadowmap),
        ("none", ShadowMode::None),
    ];
}

impl Named for PlanarMode {
    const NAMES: &'static [(&'static str, Self)] = &[
        ("off", PlanarMode::Off),
        ("dynamic", PlanarMode::Dynamic),
        ("all", PlanarMode::All),
    ];
}

impl Named for DebugView {
    /// `shaded` is the editor's word for the plain image.
    const NAMES: &'static [(&'static str, Self)] = &[
        ("none", DebugView::None),
        ("shaded", DebugView::None),
        ("lc-visibility", DebugView::LcVisibility),
        ("reflection", DebugView::Reflection),
    ];
}

/// Both reflection techniques at once, for benchmarks: `reflections.mode`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReflectionPreset {
    /// Local cubemaps alone.
    Lc,
    /// Local cubemaps for the room, planar for dynamic objects (the default).
    LcPlanar,
    /// The classic technique: a planar view of everything, no cubemaps.
    PlanarAll,
}

impl Named for ReflectionPreset {
    const NAMES: &'static [(&'static str, Self)] = &[
        ("lc", ReflectionPreset::Lc),
        ("lc+planar", ReflectionPreset::LcPlanar),
        ("planar-all", ReflectionPreset::PlanarAll),
    ];
}

impl ReflectionPreset {
    /// Sets both reflection techniques as the preset has them.
    pub fn apply(self, reflections: &mut ReflectionSettings) {
        (reflections.lc, reflections.planar) = self.parts();
    }

    fn parts(self) -> (bool, PlanarMode) {
        match self {
            ReflectionPreset::Lc => (true, PlanarMode::Off),
            ReflectionPreset::LcPlanar => (true, PlanarMode::Dynamic),
            ReflectionPreset::PlanarAll => (false, PlanarMode::All),
        }
    }

    /// The preset `reflections` amounts to, if any.
    fn of(reflections: &ReflectionSettings) -> Option<ReflectionPreset> {
        [
            ReflectionPreset::Lc,
            ReflectionPreset::LcPlanar,
            ReflectionPreset::PlanarAll,
        ]
        .into_iter()
        .find(|p| p.parts() == (reflections.lc, reflections.planar))
    }
}

/// The first name of each value of `T`, in order: the choices a UI offers.
pub fn choices<T: Named>() -> Vec<&'static str> {
    let mut out: Vec<(&'static str, T)> = Vec::new();
    for &(name, value) in T::NAMES {
        if !out.iter().any(|(_, v)| *v == value) {
            out.push((name, value));
        }
    }
    out.into_iter().map(|(n, _)| n).collect()
}

/// A setting's type, with its accessors into [`RenderSettings`].
#[derive(Clone)]
pub enum Kind {
    Bool {
        get: fn(&RenderSettings) -> bool,
        set: fn(&mut RenderSettings, bool),
    },
    /// One of named values (a [`Named`] enum). `get` gives the current name, none when
    /// the settings match no value (as a preset may not).
    Choice {
        names: fn() -> Vec<&'static str>,
        get: fn(&RenderSettings) -> Option<&'static str>,
        set: fn(&mut RenderSettings, &str) -> std::result::Result<(), String>,
    },
    Number {
        range: RangeInclusive<f32>,
        /// The lower end itself is not allowed (exposure > 0).
        above_min: bool,
        get: fn(&RenderSettings) -> f32,
        set: fn(&mut RenderSettings, f32),
    },
    /// A whole number that `valid` accepts; the editor offers `offered`.
    Whole {
        valid: fn(u32) -> bool,
        offered: &'static [u32],
        get: fn(&RenderSettings) -> u32,
        set: fn(&mut RenderSettings, u32),
    },
    Rgb {
        get: fn(&RenderSettings) -> [f32; 3],
        set: fn(&mut RenderSettings, [f32; 3]),
    },
}

/// Where a setting is shown besides `--set` and the scene file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shown {
    /// A row of the play HUD, switched by its number key (1, 2, ... in table order).
    pub hud: bool,
    /// A row of the editor's render settings panel.
    pub editor: bool,
}

const NOWHERE: Shown = Shown {
    hud: false,
    editor: false,
};
const EDITOR: Shown = Shown {
    hud: false,
    editor: true,
};
const HUD_AND_EDITOR: Shown = Shown {
    hud: true,
    editor: true,
};

/// One setting: its key, what it takes, its help, its label in the HUD and the editor.
#[derive(Clone)]
pub struct Setting {
    pub key: &'static str,
    /// What the value is, for the `--set` help (`true | false`, `number > 0`, ...); a
    /// choice lists its names itself.
    pub values: &'static str,
    pub help: &'static str,
    /// The short name the HUD and the editor show (and the editor's widget is named by).
    pub label: &'static str,
    pub kind: Kind,
    pub shown: Shown,
}

macro_rules! choice {
    ($t:ty, |$s:ident| $field:expr) => {
        Kind::Choice {
            names: choices::<$t>,
            get: |$s: &RenderSettings| Some(Named::name($field)),
            set: |$s: &mut RenderSettings, name: &str| {
                $field = <$t as Named>::parse_name(name)?;
                Ok(())
            },
        }
    };
}

macro_rules! flag {
    (|$s:ident| $field:expr) => {
        Kind::Bool {
            get: |$s: &RenderSettings| $field,
            set: |$s: &mut RenderSettings, on: bool| $field = on,
        }
    };
}

/// Every setting, in the order the help, the HUD and the editor list them.
pub static SETTINGS: &[Setting] = &[
    Setting {
        key: "exposure",
        values: "number > 0",
        help: "linear multiplier before tone mapping",
        label: "exposure",
        kind: Kind::Number {
            range: 0.0..=64.0,
            above_min: true,
            get: |s| s.exposure,
            set: |s, v| s.exposure = v,
        },
        shown: EDITOR,
    },
    Setting {
        key: "tonemap",
        values: "",
        help: "tone curve (clamp: none, for tests against closed-form shading)",
        label: "tone map",
        kind: choice!(Tonemap, |s| s.tonemap),
        shown: NOWHERE,
    },
    Setting {
        key: "ambient.sky",
        values: "r,g,b",
        help: "hemisphere ambient from above, also the background",
        label: "sky",
        kind: Kind::Rgb {
            get: |s| s.ambient.sky,
            set: |s, v| s.ambient.sky = v,
        },
        shown: NOWHERE,
    },
    Setting {
        key: "ambient.ground",
        values: "r,g,b",
        help: "hemisphere ambient from below",
        label: "ground",
        kind: Kind::Rgb {
            get: |s| s.ambient.ground,
            set: |s, v| s.ambient.ground = v,
        },
        shown: NOWHERE,
    },
    Setting {
        key: "ambient.intensity",
        values: "number >= 0",
        help: "scale of the hemisphere ambient",
        label: "ambient",
        kind: Kind::Number {
            range: 0.0..=64.0,
            above_min: false,
            get: |s| s.ambient.intensity,
            set: |s, v| s.ambient.intensity = v,
        },
        shown: NOWHERE,
    },
    Setting {
        key: "reflections.lc",
        values: "true | false",
        help: "reflections from the local cubemaps (off: the ambient, or the planar view alone)",
        label: "LC reflections",
        kind: flag!(|s| s.reflections.lc),
        shown: HUD_AND_EDITOR,
    },
    Setting {
        key: "lc.correction",
        values: "true | false",
        help: "ray-box local correction of every probe lookup (off: the infinite-cubemap lookup)",
        label: "LC correction",
        kind: flag!(|s| s.lc.correction),
        shown: HUD_AND_EDITOR,
    },
    Setting {
        key: "shadows.mode",
        values: "",
        help: "lc: LC shadows for the room, shadow maps for interior objects; lc-only and interior-maps: one of the two; shadowmap: maps for everything",
        label: "shadows",
        kind: choice!(ShadowMode, |s| s.shadows.mode),
        shown: HUD_AND_EDITOR,
    },
    Setting {
        key: "reflections.planar",
        values: "",
        help: "the planar reflector's mirrored view: dynamic objects only (the room comes from the cubemap), or everything",
        label: "planar",
        kind: choice!(PlanarMode, |s| s.reflections.planar),
        shown: HUD_AND_EDITOR,
    },
    Setting {
        key: "lc.refraction",
        values: "true | false",
        help: "refraction through transmissive materials from the probes (off: the ambient shows through)",
        label: "LC refraction",
        kind: flag!(|s| s.lc.refraction),
        shown: HUD_AND_EDITOR,
    },
    Setting {
        key: "shadows.map_size",
        values: "power of two in 128..=8192",
        help: "shadow map edge in texels",
        label: "map size",
        kind: Kind::Whole {
            valid: |v| (128..=8192).contains(&v) && v.is_power_of_two(),
            offered: &[512, 1024, 2048, 4096],
            get: |s| s.shadows.map_size,
            set: |s, v| s.shadows.map_size = v,
        },
        shown: EDITOR,
    },
    Setting {
        key: "shadows.pcf",
        values: "odd number in 1..=9",
        help: "PCF kernel edge in taps (1: a single comparison)",
        label: "PCF",
        kind: Kind::Whole {
            valid: |v| (1..=9).contains(&v) && !v.is_multiple_of(2),
            offered: &[1, 3, 5],
            get: |s| s.shadows.pcf,
            set: |s, v| s.shadows.pcf = v,
        },
        shown: EDITOR,
    },
    Setting {
        key: "reflections.mode",
        values: "",
        help: "reflections.lc and reflections.planar at once, for benchmarks",
        label: "reflections",
        kind: Kind::Choice {
            names: choices::<ReflectionPreset>,
            get: |s| ReflectionPreset::of(&s.reflections).map(Named::name),
            set: |s, name| {
                (s.reflections.lc, s.reflections.planar) = ReflectionPreset::parse_name(name)?.parts();
                Ok(())
            },
        },
        shown: NOWHERE,
    },
    Setting {
        key: "profiling",
        values: "true | false",
        help: "GPU timestamp queries per pass",
        label: "profiling",
        kind: flag!(|s| s.profiling),
        shown: NOWHERE,
    },
    Setting {
        key: "bake.budget_ms",
        values: "number in 0..=1000",
        help: "milliseconds of background re-bake work per frame (at least one step runs)",
        label: "bake budget",
        kind: Kind::Number {
            range: 0.0..=1000.0,
            above_min: false,
            get: |s| s.bake.budget_ms,
            set: |s, v| s.bake.budget_ms = v,
        },
        shown: NOWHERE,
    },
    Setting {
        key: "debug.view",
        values: "",
        help: "one term of the shading in place of the image (the editor's debug views)",
        label: "debug view",
        kind: choice!(DebugView, |s| s.debug_view),
        shown: NOWHERE,
    },
];

/// A key merged into another: what to use instead, and how the old value applies.
pub struct Deprecated {
    pub key: &'static str,
    pub instead: &'static str,
    apply: fn(&mut RenderSettings, bool),
}

/// Keys that still parse, with a warning, since they were merged into others.
pub static DEPRECATED: &[Deprecated] = &[
    Deprecated {
        key: "shadows.lc",
        instead: "shadows.mode (lc, lc-only, interior-maps, shadowmap, none)",
        // Only the LC family has LC shadows to switch; in shadowmap and none modes the
        // old flag did nothing.
        apply: |s, on| {
            if !matches!(s.shadows.mode, ShadowMode::Shadowmap | ShadowMode::None) {
                s.shadows.mode = ShadowMode::with_parts(on, s.shadows.maps_on());
            }
        },
    },
    Deprecated {
        key: "shadows.map",
        instead: "shadows.mode (lc, lc-only, interior-maps, shadowmap, none)",
        apply: |s, on| {
            s.shadows.mode = match s.shadows.mode {
                ShadowMode::Shadowmap | ShadowMode::None if !on => ShadowMode::None,
                ShadowMode::Shadowmap => ShadowMode::Shadowmap,
                mode => ShadowMode::with_parts(mode.lc_on(), on),
            }
        },
    },
    Deprecated {
        key: "lc.probes",
        instead: "reflections.lc, lc.refraction and shadows.mode",
        apply: |s, on| {
            s.reflections.lc = on;
            s.lc.refraction = on;
            if !matches!(s.shadows.mode, ShadowMode::Shadowmap | ShadowMode::None) {
                s.shadows.mode = ShadowMode::with_parts(on, s.shadows.maps_on());
            }
        },
    },
];

fn bad(key: &str, message: String) -> EngineError {
    EngineError::Setting {
        key: key.to_string(),
        message,
    }
}

fn parse_f32(value: &str) -> std::result::Result<f32, String> {
    value
        .trim()
        .parse::<f32>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| format!("`{value}` is not a finite number"))
}

fn parse_bool(value: &str) -> std::result::Result<bool, String> {
    match value.trim() {
        "true" | "on" | "1" => Ok(true),
        "false" | "off" | "0" => Ok(false),
        _ => Err(format!("`{value}` is not true/false")),
    }
}

/// The largest component of a colour setting (linear radiance of the ambient sky).
pub const MAX_RGB: f32 = 1000.0;

fn parse_rgb(value: &str) -> std::result::Result<[f32; 3], String> {
    let parts: Vec<&str> = value.split(',').collect();
    if parts.len() != 3 {
        return Err(format!("`{value}` is not r,g,b"));
    }
    let mut out = [0.0; 3];
    for (o, p) in out.iter_mut().zip(parts) {
        *o = parse_f32(p)?;
    }
    Ok(out)
}

impl Setting {
    /// The setting of `key`, if there is one.
    pub fn find(key: &str) -> Option<&'static Setting> {
        SETTINGS.iter().find(|s| s.key == key)
    }

    /// Parses `value` and writes it into `settings` if the setting allows it (else
    /// `settings` is left as it was).
    pub fn apply(&self, settings: &mut RenderSettings, value: &str) -> std::result::Result<(), String> {
        let mut next = *settings;
        match &self.kind {
            Kind::Bool { set, .. } => set(&mut next, parse_bool(value)?),
            Kind::Choice { set, .. } => set(&mut next, value)?,
            Kind::Number { set, .. } => set(&mut next, parse_f32(value)?),
            Kind::Whole { set, .. } => set(
                &mut next,
                value
                    .trim()
                    .parse()
                    .map_err(|_| format!("`{value}` is not a whole number"))?,
            ),
            Kind::Rgb { set, .. } => set(&mut next, parse_rgb(value)?),
        }
        self.check(&next)?;
        *settings = next;
        Ok(())
    }

    /// Whether the value `settings` holds is one this setting allows: `apply` checks a
    /// `--set` through it, and a scene's `settings:` block (read by serde) too.
    pub fn check(&self, settings: &RenderSettings) -> std::result::Result<(), String> {
        match &self.kind {
            Kind::Bool { .. } | Kind::Choice { .. } => Ok(()),
            Kind::Number {
                range, above_min, get, ..
            } => {
                let v = get(settings);
                let low_ok = if *above_min {
                    v > *range.start()
                } else {
                    v >= *range.start()
                };
                if low_ok && v <= *range.end() {
                    return Ok(());
                }
                let low = if *above_min { ">" } else { ">=" };
                Err(format!("{v} must be {low} {} and <= {}", range.start(), range.end()))
            }
            Kind::Whole { valid, get, .. } => {
                let v = get(settings);
                if valid(v) {
                    Ok(())
                } else {
                    Err(format!("{v} is not {}", self.values()))
                }
            }
            Kind::Rgb { get, .. } => {
                let rgb = get(settings);
                if rgb.iter().all(|c| (0.0..=MAX_RGB).contains(c)) {
                    Ok(())
                } else {
                    Err(format!("{rgb:?} must have each component in [0, {MAX_RGB}]"))
                }
            }
        }
    }

    /// What the setting takes, for help texts.
    pub fn values(&self) -> String {
        match &self.kind {
            Kind::Choice { names, .. } => names().join(" | "),
            _ => self.values.to_string(),
        }
    }

    /// The current value as `--set` would write it.
    pub fn value(&self, settings: &RenderSettings) -> String {
        match &self.kind {
            Kind::Bool { get, .. } => get(settings).to_string(),
            Kind::Choice { get, .. } => get(settings).unwrap_or("-").to_string(),
            Kind::Number { get, .. } => format!("{}", get(settings)),
            Kind::Whole { get, .. } => get(settings).to_string(),
            Kind::Rgb { get, .. } => {
                let [r, g, b] = get(settings);
                format!("{r},{g},{b}")
            }
        }
    }
}

/// The `--set` help: every key with its values, default and meaning, one per line.
pub fn help() -> String {
    let defaults = RenderSettings::default();
    let mut out = String::new();
    for s in SETTINGS {
        out.push_str(&format!(
            "  {} = {} (default {}): {}\n",
            s.key,
            s.values(),
            s.value(&defaults),
            s.help
        ));
    }
    for d in DEPRECATED {
        out.push_str(&format!("  {} (deprecated: use {})\n", d.key, d.instead));
    }
    out
}

impl RenderSettings {
    /// Applies one `KEY=VALUE` override.
    pub fn set(&mut self, key: &str, value: &str) -> Result<()> {
        if let Some(setting) = Setting::find(key) {
            return setting.apply(self, value).map_err(|e| bad(key, e));
        }
        if let Some(old) = DEPRECATED.iter().find(|d| d.key == key) {
            let on = parse_bool(value).map_err(|e| bad(key, e))?;
            log::warn!("setting `{key}` is deprecated: use {}", old.instead);
            (old.apply)(self, on);
            return Ok(());
        }
        let known: Vec<&str> = SETTINGS.iter().map(|s| s.key).collect();
        Err(bad(key, format!("unknown setting; known: {}", known.join(", "))))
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

    /// The settings the play HUD shows, in the order of their number keys (1, 2, ...).
    pub fn hud_settings() -> impl Iterator<Item = &'static Setting> {
        SETTINGS.iter().filter(|s| s.shown.hud)
    }

    /// Number key `n` (1-based) of the HUD: flips its flag, or steps its choice on.
    pub fn toggle_hud_setting(&mut self, n: usize) {
        let Some(setting) = Self::hud_settings().nth(n.wrapping_sub(1)) else {
            return;
        };
        match &setting.kind {
            Kind::Bool { get, set } => set(self, !get(self)),
            Kind::Choice { names, get, set } => {
                let names = names();
                let at = get(self).and_then(|n| names.iter().position(|x| *x == n));
                let next = names[at.map(|i| (i + 1) % names.len()).unwrap_or(0)];
                set(self, next).expect("a listed name parses");
            }
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_setting_reads_back_what_it_writes_and_rejects_nonsense() {
        for s in SETTINGS {
            let mut settings = RenderSettings::default();
            let value = s.value(&settings);
            if value != "-" {
                s.apply(&mut settings, &value)
                    .unwrap_or_else(|e| panic!("{}={value}: {e}", s.key));
                assert_eq!(settings, RenderSettings::default(), "{}", s.key);
            }
            assert!(
                s.apply(&mut settings, "nonsense").is_err(),
                "{} accepts nonsense",
                s.key
            );
        }
    }

    #[test]
    fn deprecated_keys_map_onto_the_merged_ones() {
        let mut s = RenderSettings::default();
        s.set("shadows.lc", "false").unwrap();
        assert_eq!(s.shadows.mode, ShadowMode::InteriorMaps);
        s.set("shadows.map", "false").unwrap();
        assert_eq!(s.shadows.mode, ShadowMode::None);
        s.set("shadows.mode", "lc").unwrap();
        s.set("shadows.map", "off").unwrap();
        assert_eq!(s.shadows.mode, ShadowMode::LcOnly);
        let mut s = RenderSettings::default();
        s.set("lc.probes", "false").unwrap();
        assert!(!s.uses_probes(), "{s:?}");
        assert_eq!(s.shadows.mode, ShadowMode::InteriorMaps, "the shadow maps stay");
        s.set("lc.probes", "true").unwrap();
        assert!(s.reflections.lc && s.lc.refraction && s.shadows.lc_on());
    }

    #[test]
    fn hud_number_keys_switch_the_hud_rows() {
        let mut s = RenderSettings::default();
        let shadows = RenderSettings::hud_settings()
            .position(|x| x.key == "shadows.mode")
            .unwrap()
            + 1;
        let mut seen = vec![s.shadows.mode];
        for _ in 0..5 {
            s.toggle_hud_setting(shadows);
            seen.push(s.shadows.mode);
        }
        assert_eq!(seen.first(), seen.last(), "five modes cycle back");
        assert_eq!(seen.len() - 1, choices::<ShadowMode>().len());
        let reflections = RenderSettings::hud_settings()
            .position(|x| x.key == "reflections.lc")
            .unwrap()
            + 1;
        s.toggle_hud_setting(reflections);
        assert!(!s.reflections.lc);
    }

    /// The README lists every key, and the HUD's number keys as many as the table has.
    #[test]
    fn the_readme_lists_every_key() {
        let readme = include_str!("../../README.md");
        for s in SETTINGS {
            assert!(readme.contains(&format!("`{}`", s.key)), "README lacks `{}`", s.key);
        }
        let hud_rows = RenderSettings::hud_settings().count();
        assert!(
            readme.contains(&format!("| 1 – {hud_rows} | the HUD's rows")),
            "README's number keys"
        );
    }

    #[test]
    fn choices_are_the_first_name_of_each_value() {
        assert_eq!(choices::<DebugView>(), ["none", "lc-visibility", "reflection"]);
        assert_eq!("shaded".parse::<DebugView>(), Ok(DebugView::None));
    }
}
