//! `#[repr(C)]` twins of the WGSL uniform structs. Each is built from domain types by a
//! constructor here; a test compares every size with the WGSL struct's size from naga.

use crate::components::{GlobalTransform, Light, LightKind, Material};
use crate::settings::{RenderSettings, Tonemap};
use bytemuck::{Pod, Zeroable};
use glam::{Mat3, Mat4, Vec3};

pub const MAX_LIGHTS: usize = 8;
/// `DrawUniforms::flags[1]` when the draw is not pinned to a probe.
pub const NO_PROBE: u32 = u32::MAX;

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct GpuLight {
    pub position_kind: [f32; 4],
    pub direction_range: [f32; 4],
    pub radiance_cos_outer: [f32; 4],
    pub params: [f32; 4],
}

impl GpuLight {
    /// `shadow_map`: the light's layer in the shadow-map array, if it has one.
    pub fn new(light: &Light, global: &GlobalTransform, shadow_map: Option<u32>) -> Self {
        let p = global.translation();
        let d = global.forward();
        let radiance = Vec3::from(light.color) * light.intensity;
        let (kind, range, cos_outer, cos_inner) = match light.kind {
            LightKind::Directional => (0.0, 0.0, -1.0, -1.0),
            LightKind::Point { range } => (1.0, range, -1.0, -1.0),
            LightKind::Spot {
                range,
                inner_deg,
                outer_deg,
            } => (2.0, range, outer_deg.to_radians().cos(), inner_deg.to_radians().cos()),
        };
        GpuLight {
            position_kind: [p.x, p.y, p.z, kind],
            direction_range: [d.x, d.y, d.z, range],
            radiance_cos_outer: [radiance.x, radiance.y, radiance.z, cos_outer],
            params: [
                cos_inner,
                light.softness,
                shadow_map.map(|i| i as f32).unwrap_or(-1.0),
                light.lc_shadows as u32 as f32,
            ],
        }
    }
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct FrameUniforms {
    pub view_proj: [[f32; 4]; 4],
    pub camera_position: [f32; 4],
    pub ambient_sky: [f32; 4],
    pub ambient_ground: [f32; 4],
    pub light_count: u32,
    /// `SHADOWS_LC | SHADOWS_MAP | REFLECTIONS_LC | REFRACTION_LC` bits.
    pub flags: u32,
    /// `DebugView::code`: 0 the image, 1 LC visibility, 2 reflection only.
    pub debug_view: u32,
    pub _pad: u32,
    pub lights: [GpuLight; MAX_LIGHTS],
}

/// `FrameUniforms::flags`: LC shadows from the probes' transmittance.
pub const SHADOWS_LC: u32 = 1;
/// `FrameUniforms::flags`: shadow maps.
pub const SHADOWS_MAP: u32 = 2;
/// `FrameUniforms::flags`: reflections from the probes.
pub const REFLECTIONS_LC: u32 = 4;
/// `FrameUniforms::flags`: refraction from the probes.
pub const REFRACTION_LC: u32 = 8;

impl FrameUniforms {
    /// Lights beyond [`MAX_LIGHTS`] are dropped (with a warning from the caller).
    pub fn new(view_proj: Mat4, camera_position: Vec3, settings: &RenderSettings, lights: &[GpuLight]) -> Self {
        let a = &settings.ambient;
        let sky = Vec3::from(a.sky) * a.intensity;
        let ground = Vec3::from(a.ground) * a.intensity;
        let mut out = FrameUniforms {
            view_proj: view_proj.to_cols_array_2d(),
            camera_position: camera_position.extend(1.0).into(),
            ambient_sky: sky.extend(0.0).into(),
            ambient_ground: ground.extend(0.0).into(),
            light_count: lights.len().min(MAX_LIGHTS) as u32,
            flags: settings.shadows.flags()
                | if settings.reflections.lc { REFLECTIONS_LC } else { 0 }
                | if settings.lc.refraction { REFRACTION_LC } else { 0 },
            debug_view: settings.debug_view.code(),
            _pad: 0,
            lights: [GpuLight::default(); MAX_LIGHTS],
        };
        for (dst, src) in out.lights.iter_mut().zip(lights) {
            *dst = *src;
        }
        out
    }
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct DrawUniforms {
    pub model: [[f32; 4]; 4],
    pub normal_cols: [[f32; 4]; 3],
    pub base_color: [f32; 4],
    pub emissive_metallic: [f32; 4],
    pub params: [f32; 4],
    pub flags: [u32; 4],
    /// x: metres per texture repeat of world-aligned UVs (0: the mesh's UVs); yzw unused.
    pub uv_params: [f32; 4],
}

impl DrawUniforms {
    /// `pinned_probe`: the probe slot this draw is pinned to, if any.
    pub fn new(model: &Mat4, material: &Material, pinned_probe: Option<u32>, planar_receiver: bool) -> Self {
        let normal = Mat3::from_mat4(*model).inverse().transpose();
        let col = |v: Vec3| [v.x, v.y, v.z, 0.0];
        let e = material.emissive;
        DrawUniforms {
            model: model.to_cols_array_2d(),
            normal_cols: [col(normal.x_axis), col(normal.y_axis), col(normal.z_axis)],
            base_color: material.base_color,
            emissive_metallic: [e[0], e[1], e[2], material.metallic],
            params: [
                material.roughness,
                material.normal_scale,
                material.transmission,
                material.ior,
            ],
            flags: [
                material.double_sided as u32,
                pinned_probe.unwrap_or(NO_PROBE),
                material.dispersion.to_bits(),
                planar_receiver as u32,
            ],
            uv_params: [material.world_uv_tile, 0.0, 0.0, 0.0],
        }
    }
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct TonemapUniforms {
    pub exposure: f32,
    pub curve: u32,
    pub encode_srgb: u32,
    pub _pad: u32,
}

impl TonemapUniforms {
    pub fn new(settings: &RenderSettings, output_is_srgb: bool) -> Self {
        TonemapUniforms {
            exposure: settings.exposure,
            curve: match settings.tonemap {
                Tonemap::Aces => 0,
                Tonemap::Reinhard => 1,
                Tonemap::Clamp => 2,
            },
            encode_srgb: (!output_is_srgb) as u32,
            _pad: 0,
        }
    }
}

/// (WGSL struct name, shader file, size of the Rust twin) for the layout test.
pub const LAYOUTS: &[(&str, &str, usize)] = &[
    ("FrameUniforms", "forward.wgsl", std::mem::size_of::<FrameUniforms>()),
    ("GpuLight", "forward.wgsl", std::mem::size_of::<GpuLight>()),
    ("DrawUniforms", "forward.wgsl", std::mem::size_of::<DrawUniforms>()),
    (
        "TonemapUniforms",
        "tonemap.wgsl",
        std::mem::size_of::<TonemapUniforms>(),
    ),
];

pub const MAX_PROBES: usize = 8;

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct GpuProbe {
    pub proxy_world_to_box: [[f32; 4]; 4],
    pub influence_world_to_local: [[f32; 4]; 4],
    pub bake_position_layer: [f32; 4],
    pub influence_half_margin: [f32; 4],
    pub params: [f32; 4],
}

impl GpuProbe {
    pub fn new(
        probe: &crate::components::ReflectionProbe,
        layer: u32,
        local_correction: bool,
        transmittance_mips: u32,
    ) -> Self {
        let c = probe.bake_position;
        let half = probe.influence.size * 0.5;
        GpuProbe {
            proxy_world_to_box: probe.proxy.world_to_unit().to_cols_array_2d(),
            influence_world_to_local: probe.influence.world_to_local().to_cols_array_2d(),
            bake_position_layer: [c.x, c.y, c.z, layer as f32],
            influence_half_margin: [half.x, half.y, half.z, probe.blend_margin],
            params: [
                probe.mips as f32,
                local_correction as u32 as f32,
                transmittance_mips as f32,
                0.0,
            ],
        }
    }
}

impl Default for GpuProbe {
    fn default() -> Self {
        Zeroable::zeroed()
    }
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct ProbeUniforms {
    pub count: u32,
    pub _pad: [u32; 3],
    pub probes: [GpuProbe; MAX_PROBES],
}

impl ProbeUniforms {
    pub fn new(probes: &[GpuProbe]) -> Self {
        let mut out: ProbeUniforms = Zeroable::zeroed();
        out.count = probes.len().min(MAX_PROBES) as u32;
        for (dst, src) in out.probes.iter_mut().zip(probes) {
            *dst = *src;
        }
        out
    }
}

/// Per-face uniforms of the prefilter pass.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct PrefilterUniforms {
    /// Cube face (0..6, WebGPU order +X, -X, +Y, -Y, +Z, -Z).
    pub face: u32,
    pub sample_count: u32,
    pub roughness: f32,
    /// Size of the source cube's base level, for the filtered-importance-sampling LOD.
    pub source_size: f32,
    /// Source level read by the downsample (the level above the one written).
    pub source_level: f32,
    pub _pad: [f32; 3],
}

pub const MAX_SHADOW_MAPS: usize = 4;

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct ShadowUniforms {
    pub light_view_proj: [[[f32; 4]; 4]; MAX_SHADOW_MAPS],
    /// x: 1 / map size; y: PCF radius in taps; z: normal offset (m); w: depth bias.
    pub params: [f32; 4],
}

/// How the forward pass finds the planar reflection (group 3, binding 8).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct PlanarUniforms {
    /// 1 / (the view's size in pixels): screen uv of a fragment.
    pub inv_view_size: [f32; 2],
    /// 1 when a planar reflection was rendered this frame.
    pub enabled: f32,
    pub _pad: f32,
}
