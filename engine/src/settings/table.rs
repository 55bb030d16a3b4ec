//! The one table of settings, [`SETTINGS`]: each key, its type and allowed values (with
//! accessors into `RenderSettings`), its help, and whether the play HUD and the editor
//! show it; and [`DEPRECATED`], keys merged into others that still parse. Input: none
//! (static data); output: the rows `--set`, the help, the HUD and the editor read.

use super::named::*;
use super::values::*;
use std::ops::RangeInclusive;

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

macro_rules! number {
    ($range:expr, |$s:ident| $field:expr) => {
        number!(@ $range, false, |$s| $field)
    };
    ($range:expr, above_min, |$s:ident| $field:expr) => {
        number!(@ $range, true, |$s| $field)
    };
    (@ $range:expr, $above_min:expr, |$s:ident| $field:expr) => {
        Kind::Number {
            range: $range,
            above_min: $above_min,
            get: |$s: &RenderSettings| $field,
            set: |$s: &mut RenderSettings, v: f32| $field = v,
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
        kind: number!(0.0..=64.0, above_min, |s| s.exposure),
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
        kind: number!(0.0..=64.0, |s| s.ambient.intensity),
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
        key: "reflections.planar_views",
        values: "whole number in 1..=4",
        help: "planar views a frame renders at most: the reflectors covering the most of the screen get them, the others show the probes' reflection",
        label: "planar views",
        kind: Kind::Whole {
            valid: |v| (1..=crate::limits::MAX_PLANAR_VIEWS).contains(&(v as usize)),
            offered: &[1, 2, 4],
            get: |s| s.reflections.planar_views,
            set: |s, v| s.reflections.planar_views = v,
        },
        shown: EDITOR,
    },
    Setting {
        key: "render.scale",
        values: "number in 0.25..=1",
        help: "the 3D view's size as a fraction of the output's (scaled up in tone mapping; the HUD stays sharp): fixed, or the top of the dynamic range",
        label: "render scale",
        kind: number!(0.25..=1.0, |s| s.render.scale),
        shown: EDITOR,
    },
    Setting {
        key: "render.dynamic",
        values: "true | false",
        help: "move the render scale between render.min_scale and render.scale to hold render.target_ms (the web build's default on touch screens)",
        label: "dynamic scale",
        kind: flag!(|s| s.render.dynamic),
        shown: EDITOR,
    },
    Setting {
        key: "render.min_scale",
        values: "number in 0.25..=1",
        help: "the bottom of the dynamic render scale's range",
        label: "min scale",
        kind: number!(0.25..=1.0, |s| s.render.min_scale),
        shown: EDITOR,
    },
    Setting {
        key: "render.target_ms",
        values: "number in (0, 1000]",
        help: "the frame time, in milliseconds, the dynamic render scale holds (33.3: 30 frames a second)",
        label: "target ms",
        kind: number!(0.0..=1000.0, above_min, |s| s.render.target_ms),
        shown: EDITOR,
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
        key: "shadows.point_lights",
        values: "whole number in 0..=4",
        help: "point lights with a cube shadow map at most, the brightest at the camera first (each draws the faces that look at what is seen; the room's walls cast into them)",
        label: "point shadows",
        kind: Kind::Whole {
            valid: |v| v as usize <= crate::limits::MAX_POINT_SHADOWS,
            offered: &[0, 1, 2],
            get: |s| s.shadows.point_lights,
            set: |s, v| s.shadows.point_lights = v,
        },
        shown: EDITOR,
    },
    Setting {
        key: "shadows.point_map_size",
        values: "power of two in 64..=2048",
        help: "a point light's cube shadow face edge in texels",
        label: "point map size",
        kind: Kind::Whole {
            valid: |v| (64..=2048).contains(&v) && v.is_power_of_two(),
            offered: &[256, 512, 1024],
            get: |s| s.shadows.point_map_size,
            set: |s, v| s.shadows.point_map_size = v,
        },
        shown: EDITOR,
    },
    Setting {
        key: "shadows.fit_view",
        values: "true | false",
        help: "a directional light's shadow map covers what the view sees, not the whole scene",
        label: "fit shadows to view",
        kind: flag!(|s| s.shadows.fit_view),
        shown: NOWHERE,
    },
    Setting {
        key: "shadows.keep_unchanged",
        values: "true | false",
        help: "a shadow map layer whose view and casters did not move is kept from the frame before, not drawn again",
        label: "keep unchanged shadow maps",
        kind: flag!(|s| s.shadows.keep_unchanged),
        shown: NOWHERE,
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
        key: "culling.frustum",
        values: "true | false",
        help: "each view skips the draws outside its frustum, a shadow map the casters whose shadow cannot be seen",
        label: "frustum culling",
        kind: flag!(|s| s.culling.frustum),
        // A measuring switch (`--set`), not a look a designer picks.
        shown: NOWHERE,
    },
    Setting {
        key: "culling.rooms",
        values: "true | false",
        help: "the camera skips the rooms (probe proxy boxes) no opening in view leads to (with culling.frustum)",
        label: "room culling",
        kind: flag!(|s| s.culling.rooms),
        // A measuring switch (`--set`), not a look a designer picks.
        shown: NOWHERE,
    },
    Setting {
        key: "bake.budget_ms",
        values: "number in 0..=1000",
        help: "milliseconds of background re-bake work per frame (at least one step runs)",
        label: "bake budget",
        kind: number!(0.0..=1000.0, |s| s.bake.budget_ms),
        shown: NOWHERE,
    },
    Setting {
        key: "bake.relights_per_frame",
        values: "whole number in 0..=41",
        help: "probes relit per frame at most while lights change (the sun's day cycle, a moving lamp), the longest unlit first; 0: reflections keep the light of the bake",
        label: "relights per frame",
        kind: Kind::Whole {
            valid: |v| v as usize <= crate::limits::MAX_SCENE_PROBES,
            offered: &[0, 1, 2, 4],
            get: |s| s.bake.relights_per_frame,
            set: |s, v| s.bake.relights_per_frame = v,
        },
        shown: NOWHERE,
    },
    Setting {
        key: "bake.format",
        values: "",
        help: "how probe cubes are stored: auto (the default: bc6h on adapters that decode BC in hardware, native builds; packed elsewhere), packed (radiance 11-11-10-bit floats, transmittance 8-bit, 4 bytes a texel), float16 (8 bytes) or bc6h (radiance BC6H, 1 byte a texel, encoded after each bake; native builds on adapters with BC texture compression)",
        label: "probe format",
        kind: choice!(ProbeStorage, |s| s.bake.format),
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
    Setting {
        key: "lc.distance_roughness",
        values: "true | false",
        help: "glossy probe reflections sharpen near what they reflect (off: the same blur at every distance)",
        label: "distance-based roughness",
        kind: flag!(|s| s.lc.distance_roughness),
        shown: NOWHERE,
    },
    Setting {
        key: "lc.normal_blend",
        values: "true | false",
        help: "where probes overlap, a surface takes nothing from a probe whose bake point is behind it (off: the influence boxes alone share it)",
        label: "normal-aware probe blending",
        kind: flag!(|s| s.lc.normal_blend),
        shown: NOWHERE,
    },
    // Last, so the HUD's number keys of the rows above stay as they were.
    Setting {
        key: "msaa",
        values: "1 | 2 | 4",
        help: "samples per pixel of the camera view (anti-aliasing; 1: off)",
        label: "MSAA",
        kind: Kind::Whole {
            valid: |v| matches!(v, 1 | 2 | 4),
            offered: &[1, 2, 4],
            get: |s| s.msaa,
            set: |s, v| s.msaa = v,
        },
        shown: HUD_AND_EDITOR,
    },
];

/// A key merged into another: what to use instead, and how the old value applies.
pub struct Deprecated {
    pub key: &'static str,
    pub instead: &'static str,
    pub(super) apply: fn(&mut RenderSettings, bool),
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
