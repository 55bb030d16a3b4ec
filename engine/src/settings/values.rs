//! The settings' values, below the table that names them (`table.rs`) and the parser
//! that reads them (`parse.rs`): [`RenderSettings`] and its groups with their defaults,
//! the named choices (tone maps, shadow modes, presets …) and how each is written.
//! Input: none (serde reads them); output: the types.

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
    /// Point lights with a cube shadow map at most (in light order).
    pub point_lights: u32,
    /// A point light's cube face edge in texels.
    pub point_map_size: u32,
    /// PCF kernel edge in taps (1 = a single comparison).
    pub pcf: u32,
    /// A directional light's map covers what the camera and the mirror see (with the
    /// casters between them and the light), not the whole scene: its texel density
    /// follows the view.
    pub fit_view: bool,
    /// A layer (a map, a lamp's face) whose view and casters are those it holds is not
    /// drawn again: off, every map is drawn every frame (to measure what keeping saves).
    pub keep_unchanged: bool,
}

impl Default for ShadowSettings {
    fn default() -> Self {
        ShadowSettings {
            mode: ShadowMode::Lc,
            map_size: 1024,
            point_lights: 2,
            point_map_size: 512,
            pcf: 3,
            fit_view: true,
            keep_unchanged: true,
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
    /// Planar views a frame renders at most (1..=`MAX_PLANAR_VIEWS`): the reflectors
    /// covering the most of the screen get them; the others show the probes' reflection.
    pub planar_views: u32,
    /// Local-cubemap reflections (off: the hemisphere ambient, or the planar view alone).
    pub lc: bool,
}

impl Default for ReflectionSettings {
    fn default() -> Self {
        ReflectionSettings {
            planar: PlanarMode::Dynamic,
            // Each view re-renders what its mirror shows: two suit a phone.
            planar_views: 2,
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
    /// Glossy probe lookups sharpen near what they reflect (distance-based roughness).
    pub distance_roughness: bool,
    /// Where probes overlap, a surface takes nothing from one whose bake point is behind
    /// it (normal-aware blending; off: by the influence boxes alone).
    pub normal_blend: bool,
}

impl Default for LcSettings {
    fn default() -> Self {
        LcSettings {
            correction: true,
            refraction: true,
            distance_roughness: true,
            normal_blend: true,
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
    /// Samples per pixel of the camera view (1, 2 or 4): its depth prepass, shading and
    /// HDR target multisampled, resolved before tone mapping.
    pub msaa: u32,
    pub ambient: AmbientSettings,
    pub lc: LcSettings,
    pub shadows: ShadowSettings,
    pub reflections: ReflectionSettings,
    /// GPU timestamp queries per pass (costs a little; off unless asked).
    pub profiling: bool,
    /// Re-bakes during play.
    pub bake: BakeSettings,
    /// Which draws each view skips (all on; off only to measure what they save, or to
    /// compare images).
    pub culling: CullingSettings,
    /// The 3D view's resolution against the output's.
    pub render: RenderScaleSettings,
    /// What the forward pass outputs: the shaded image, or one term of it (editor views).
    /// A view setting, not part of a scene file.
    #[serde(skip)]
    pub debug_view: DebugView,
}

/// Background re-bakes (`engine::render::probes::rebake`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BakeSettings {
    /// Milliseconds of bake work a frame may spend (at least one bake step runs while a
    /// re-bake is due, so a slow GPU still makes progress).
    pub budget_ms: f32,
    /// How probe cubes are stored on the GPU and in bake files.
    pub format: ProbeStorage,
    /// Probes relit a frame at most while lights change (the sun's day cycle, a moving
    /// lamp); 0: the radiance keeps the light it was baked or loaded with.
    pub relights_per_frame: u32,
}

impl Default for BakeSettings {
    fn default() -> Self {
        BakeSettings {
            // A quarter of a 60 Hz frame.
            budget_ms: 4.0,
            format: ProbeStorage::default(),
            // One dispatch and a prefilter: well under a millisecond on a GPU at 128².
            relights_per_frame: 1,
        }
    }
}

/// How probe cubes are stored (`bake.format`; `render/probes/atlas.rs`, `ProbeFormats`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum ProbeStorage {
    /// The smallest of the formats below that the adapter holds in hardware: `Bc6h`
    /// where it samples BC formats and is not a software rasterizer (which decodes blocks
    /// in software and has no bandwidth to save) and the build can encode them (native),
    /// else `Packed` (`render/probes/atlas.rs`, `ProbeFormats::for_adapter`).
    #[default]
    Auto,
    /// Radiance `Rg11b10Ufloat`, transmittance `Rgba8Unorm`: 4 bytes a texel each, half
    /// of `Float16`, and every reference test keeps its limits.
    Packed,
    /// Both `Rgba16Float` (8 bytes a texel), as before packing.
    Float16,
    /// Radiance BC6H (1 byte a texel, encoded on the CPU after each bake; native builds
    /// on adapters that sample BC formats), transmittance `Rgba8Unorm`.
    Bc6h,
}

/// Culling (`render/visibility.rs`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CullingSettings {
    /// Each view (camera, mirror, shadow map, bake face) skips the draws outside its
    /// frustum, and a shadow map the casters whose shadow cannot reach a seen receiver.
    pub frustum: bool,
    /// The camera's view and each bake face also skip the draws of rooms (probe proxy
    /// boxes) that no chain of openings in view reaches (`render/rooms.rs`). Only with
    /// `frustum`.
    pub rooms: bool,
}

impl CullingSettings {
    /// Whether views skip the rooms no opening in view leads to.
    pub fn culls_rooms(&self) -> bool {
        self.frustum && self.rooms
    }
}

impl Default for CullingSettings {
    fn default() -> Self {
        CullingSettings {
            frustum: true,
            rooms: true,
        }
    }
}

/// A single term of the shading in place of the image (editor debug views).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum DebugView {
    #[default]
    None,
    /// The LC shadow visibility of the direct lights that LC shadows (light-weighted; RGB
    /// shows tints); a lamp without LC shadows does not weigh in.
    LcVisibility,
    /// The reflection term alone (local cubemaps + planar, before Fresnel).
    Reflection,
    /// Each surface by how wrong its probes' corrected lookup of it is, seen from the
    /// camera (green 0°, yellow 3°, red 10° and more; grey where no probe applies).
    ProxyError,
}

/// The forward shader's `DEBUG_VIEW` values (`shaders/common/variant.wgsl`'s
/// `DEBUG_VIEW_*`).
pub const DEBUG_VIEW_NONE: u32 = 0;
pub const DEBUG_VIEW_LC_VISIBILITY: u32 = 1;
pub const DEBUG_VIEW_REFLECTION: u32 = 2;
pub const DEBUG_VIEW_PROXY_ERROR: u32 = 3;

impl DebugView {
    /// The forward shader's `DEBUG_VIEW` override constant.
    pub fn code(self) -> u32 {
        match self {
            DebugView::None => DEBUG_VIEW_NONE,
            DebugView::LcVisibility => DEBUG_VIEW_LC_VISIBILITY,
            DebugView::Reflection => DEBUG_VIEW_REFLECTION,
            DebugView::ProxyError => DEBUG_VIEW_PROXY_ERROR,
        }
    }
}

impl Default for RenderSettings {
    fn default() -> Self {
        RenderSettings {
            exposure: 1.0,
            msaa: 4,
            tonemap: Tonemap::default(),
            ambient: AmbientSettings::default(),
            lc: LcSettings::default(),
            shadows: ShadowSettings::default(),
            reflections: ReflectionSettings::default(),
            profiling: false,
            bake: BakeSettings::default(),
            culling: CullingSettings::default(),
            render: RenderScaleSettings::default(),
            debug_view: DebugView::None,
        }
    }
}

/// The 3D view's resolution against the output's (`render.*`, `render/scale.rs`): drawn
/// at a fixed fraction of the output's size and scaled up in tone mapping, or at one the
/// dynamic mode moves to hold a frame-time target. The HUD is drawn at the output's.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RenderScaleSettings {
    /// The fraction of the output's width and height the 3D view is drawn at: fixed, or
    /// the top of the dynamic range.
    pub scale: f32,
    /// Move the fraction between `min_scale` and `scale` to hold `target_ms`.
    pub dynamic: bool,
    /// The bottom of the dynamic range.
    pub min_scale: f32,
    /// The frame time, in milliseconds, the dynamic mode holds.
    pub target_ms: f32,
}

impl Default for RenderScaleSettings {
    fn default() -> Self {
        RenderScaleSettings {
            scale: 1.0,
            dynamic: false,
            min_scale: 0.5,
            // 30 frames a second: a phone's budget (the web build's default there).
            target_ms: 33.3,
        }
    }
}
