// What one pipeline variant of the scene shaders contains: pipeline-overridable
// constants, set per pipeline by engine/src/render/variant.rs (same names). naga replaces
// them with constants when the pipeline is created and the driver folds the branches on
// them, so a variant holds only the code of the features it has; a switched-off path is
// not branched around at run time. Every default is "off".

// Frame features: what the frame renders.
override LC_REFLECTIONS: bool = false;
override LOCAL_CORRECTION: bool = false;
override LC_REFRACTION: bool = false;
override LC_SHADOWS: bool = false;
override SHADOW_MAPS: bool = false;
// PCF kernel radius in taps (edge 2r + 1); a constant, so the loop unrolls.
override PCF_RADIUS: i32 = 0;
override PLANAR_REFLECTION: bool = false;
override DISTANCE_ROUGHNESS: bool = false;
override NORMAL_BLEND: bool = false;
// DEBUG_VIEW_* below: the shaded image or one term of it (editor views).
override DEBUG_VIEW: u32 = 0u;

// Material features: what the draw's material uses.
override BASE_COLOR_TEXTURE: bool = false;
override NORMAL_TEXTURE: bool = false;
override EMISSIVE_TEXTURE: bool = false;
override TRANSMISSION: bool = false;
override DISPERSION: bool = false;
override DOUBLE_SIDED: bool = false;
override PLANAR_RECEIVER: bool = false;
override PINNED_PROBE: bool = false;

const DEBUG_VIEW_NONE: u32 = 0u;
const DEBUG_VIEW_LC_VISIBILITY: u32 = 1u;
const DEBUG_VIEW_REFLECTION: u32 = 2u;
const DEBUG_VIEW_PROXY_ERROR: u32 = 3u;
