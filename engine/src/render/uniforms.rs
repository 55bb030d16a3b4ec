//! `#[repr(C)]` twins of the WGSL uniform structs, field for field with the same names.
//! Each is built from domain types by a constructor here; a test compares every size
//! with the WGSL struct's size from naga. What a pipeline variant contains is not here:
//! it is in its pipeline-overridable constants (`variant.rs`).

use crate::assets::Aabb;
use crate::components::{GlobalTransform, Light, LightKind, Material};
use crate::settings::{RenderSettings, Tonemap};
use bytemuck::{Pod, Zeroable};
use glam::{Mat3, Mat4, Vec3};

pub const MAX_LIGHTS: usize = 8;
/// `GpuLight::shadow_layer` of a light without a shadow map.
pub const NO_SHADOW_MAP: i32 = -1;
/// `GpuLight::kind` values.
pub const LIGHT_DIRECTIONAL: u32 = 0;
pub const LIGHT_POINT: u32 = 1;
pub const LIGHT_SPOT: u32 = 2;

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct GpuLight {
    pub position: [f32; 3],
    pub kind: u32,
    pub direction: [f32; 3],
    pub range: f32,
    pub radiance: [f32; 3],
    pub cos_outer: f32,
    pub cos_inner: f32,
    pub lc_softness: f32,
    pub shadow_layer: i32,
    pub lc_shadows: u32,
}

impl GpuLight {
    /// `shadow_map`: the light's layer in the shadow-map array, if it has one.
    pub fn new(light: &Light, global: &GlobalTransform, shadow_map: Option<u32>) -> Self {
        let radiance = Vec3::from(light.color) * light.intensity;
        let (kind, range, cos_outer, cos_inner) = match light.kind {
            LightKind::Directional => (LIGHT_DIRECTIONAL, 0.0, -1.0, -1.0),
            LightKind::Point { range } => (LIGHT_POINT, range, -1.0, -1.0),
            LightKind::Spot {
                range,
                inner_deg,
                outer_deg,
            } => (
                LIGHT_SPOT,
                range,
                outer_deg.to_radians().cos(),
                inner_deg.to_radians().cos(),
            ),
        };
        // What a kind's shading does not read is zero, so the bytes (and the bake key,
        // which hashes them) change only with what lights the scene: a directional
        // light has no position, a point light no direction.
        let position = if kind == LIGHT_DIRECTIONAL {
            Vec3::ZERO
        } else {
            global.translation()
        };
        let direction = if kind == LIGHT_POINT {
            Vec3::ZERO
        } else {
            global.forward()
        };
        GpuLight {
            position: position.into(),
            kind,
            direction: direction.into(),
            range,
            radiance: radiance.into(),
            cos_outer,
            cos_inner,
            lc_softness: light.softness,
            shadow_layer: shadow_map.map_or(NO_SHADOW_MAP, |layer| layer as i32),
            lc_shadows: light.lc_shadows as u32,
        }
    }

    /// Whether the light can reach anything inside `bounds`: a directional light always;
    /// a point or spot light when its range sphere touches the box (its window is zero
    /// beyond the range, so skipping it there changes nothing).
    pub fn reaches(&self, bounds: &Aabb) -> bool {
        if self.kind == LIGHT_DIRECTIONAL {
            return true;
        }
        let p = Vec3::from(self.position);
        let nearest = p.clamp(bounds.min, bounds.max);
        nearest.distance_squared(p) < self.range * self.range
    }
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct FrameUniforms {
    pub view_proj: [[f32; 4]; 4],
    pub camera_position: [f32; 3],
    pub _pad0: f32,
    pub ambient_sky: [f32; 3],
    pub _pad1: f32,
    pub ambient_ground: [f32; 3],
    pub _pad2: f32,
    pub lights: [GpuLight; MAX_LIGHTS],
}

impl FrameUniforms {
    /// Lights beyond [`MAX_LIGHTS`] are dropped (with a warning from the caller).
    pub fn new(view_proj: Mat4, camera_position: Vec3, settings: &RenderSettings, lights: &[GpuLight]) -> Self {
        let a = &settings.ambient;
        let mut out = FrameUniforms {
            view_proj: view_proj.to_cols_array_2d(),
            camera_position: camera_position.into(),
            _pad0: 0.0,
            ambient_sky: (Vec3::from(a.sky) * a.intensity).into(),
            _pad1: 0.0,
            ambient_ground: (Vec3::from(a.ground) * a.intensity).into(),
            _pad2: 0.0,
            lights: [GpuLight::default(); MAX_LIGHTS],
        };
        for (dst, src) in out.lights.iter_mut().zip(lights) {
            *dst = *src;
        }
        out
    }
}

/// At most this many probes shade one draw.
pub const MAX_DRAW_PROBES: usize = 4;

/// The probes and lights one draw is shaded with, chosen on the CPU from its bounds.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DrawReach {
    /// Atlas slots of the probes whose influence overlaps the draw, largest overlap first.
    pub probe_slots: [u32; MAX_DRAW_PROBES],
    pub probe_count: u32,
    /// The probe a pinned draw reflects and refracts alone.
    pub pinned_probe: Option<u32>,
    /// Bit i: frame light i can reach the draw.
    pub light_mask: u32,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct DrawUniforms {
    pub model: [[f32; 4]; 4],
    /// Inverse transpose of the model's upper 3x3 (WGSL `mat3x3`: columns padded to 16 bytes).
    pub normal_matrix: [[f32; 4]; 3],
    pub base_color: [f32; 4],
    pub emissive: [f32; 3],
    pub metallic: f32,
    pub roughness: f32,
    pub normal_scale: f32,
    pub transmission: f32,
    pub ior: f32,
    pub dispersion: f32,
    pub world_uv_tile: f32,
    pub probe_count: u32,
    pub pinned_probe: u32,
    pub probe_slots: [u32; 4],
    pub light_mask: u32,
    /// A planar reflector's view this frame: its layer of the planar target plus one; 0
    /// when it has none (the probes' reflection shows alone). Set per frame by
    /// `frame_inputs.rs`; 0 on every other draw.
    pub planar_view: u32,
    pub _pad: [u32; 2],
}

impl DrawUniforms {
    /// These uniforms as the pipeline of variant `key` reads them: what the variant
    /// compiles out is zero. The bake uploads its draws this way and its key hashes them
    /// (`render/probes/key.rs`), so editing a value the bake's shader never reads (the IOR of a
    /// surface the bake draws without refraction) leaves the bake current. A field not
    /// named here is kept: as far as the key knows, it is read.
    pub fn as_read_by(mut self, key: &super::variant::VariantKey) -> Self {
        use super::variant::{FrameFeatures as F, MaterialFeatures as M};
        let (frame, material) = (key.frame.features, key.material);
        // The IOR and dispersion bend refraction only (VariantKey clears TRANSMISSION
        // and DISPERSION without LC_REFRACTION).
        let refracts = frame.contains(F::LC_REFRACTION) && material.contains(M::TRANSMISSION);
        if !refracts {
            self.ior = 0.0;
        }
        if !(refracts && material.contains(M::DISPERSION)) {
            self.dispersion = 0.0;
        }
        // Scales the normal map's tangent-space xy: nothing without a normal map.
        if !material.contains(M::NORMAL_TEXTURE) {
            self.normal_scale = 0.0;
        }
        // Places texture coordinates: nothing without a texture.
        if !material.intersects(M::BASE_COLOR_TEXTURE | M::NORMAL_TEXTURE | M::EMISSIVE_TEXTURE) {
            self.world_uv_tile = 0.0;
        }
        if !material.contains(M::PINNED_PROBE) {
            self.pinned_probe = 0;
        }
        // Which planar view a receiver shows: only where planar reflections are drawn.
        if !(frame.contains(F::PLANAR_REFLECTION) && material.contains(M::PLANAR_RECEIVER)) {
            self.planar_view = 0;
        }
        self
    }

    pub fn new(model: &Mat4, material: &Material, reach: &DrawReach) -> Self {
        let normal = Mat3::from_mat4(*model).inverse().transpose();
        let col = |v: Vec3| [v.x, v.y, v.z, 0.0];
        DrawUniforms {
            model: model.to_cols_array_2d(),
            normal_matrix: [col(normal.x_axis), col(normal.y_axis), col(normal.z_axis)],
            base_color: material.base_color,
            emissive: material.emissive,
            metallic: material.metallic,
            roughness: material.roughness,
            normal_scale: material.normal_scale,
            transmission: material.transmission,
            ior: material.ior,
            dispersion: material.dispersion,
            world_uv_tile: material.world_uv_tile,
            probe_count: reach.probe_count,
            // Read only by pinned variants, which always have one.
            pinned_probe: reach.pinned_probe.unwrap_or(0),
            probe_slots: reach.probe_slots,
            light_mask: reach.light_mask,
            planar_view: 0,
            _pad: [0; 2],
        }
    }
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct TonemapUniforms {
    pub exposure: f32,
    pub curve: u32,
    pub encode_srgb: u32,
    pub _pad0: u32,
    /// 1 / the output's size in pixels.
    pub inv_output_size: [f32; 2],
    pub _pad: [f32; 2],
}

/// `TonemapUniforms::curve`'s values (`shaders/tonemap.wgsl`'s `TONE_CURVE_*`).
pub const TONE_CURVE_ACES: u32 = 0;
pub const TONE_CURVE_REINHARD: u32 = 1;
pub const TONE_CURVE_CLAMP: u32 = 2;

impl TonemapUniforms {
    /// The uniforms of a pass writing an output of `output_size` (sRGB or not).
    pub fn new(settings: &RenderSettings, output_is_srgb: bool, output_size: (u32, u32)) -> Self {
        TonemapUniforms {
            exposure: settings.exposure,
            curve: match settings.tonemap {
                Tonemap::Aces => TONE_CURVE_ACES,
                Tonemap::Reinhard => TONE_CURVE_REINHARD,
                Tonemap::Clamp => TONE_CURVE_CLAMP,
            },
            encode_srgb: (!output_is_srgb) as u32,
            _pad0: 0,
            inv_output_size: [1.0 / output_size.0.max(1) as f32, 1.0 / output_size.1.max(1) as f32],
            _pad: [0.0; 2],
        }
    }
}

/// (WGSL struct name, shader file, size of the Rust twin) for the layout test.
pub const LAYOUTS: &[(&str, &str, usize)] = &[
    ("FrameUniforms", "forward.wgsl", std::mem::size_of::<FrameUniforms>()),
    ("GpuLight", "forward.wgsl", std::mem::size_of::<GpuLight>()),
    ("DrawUniforms", "forward.wgsl", std::mem::size_of::<DrawUniforms>()),
    ("GpuProbe", "forward.wgsl", std::mem::size_of::<GpuProbe>()),
    ("ProbeUniforms", "forward.wgsl", std::mem::size_of::<ProbeUniforms>()),
    ("ShadowUniforms", "forward.wgsl", std::mem::size_of::<ShadowUniforms>()),
    ("PlanarUniforms", "forward.wgsl", std::mem::size_of::<PlanarUniforms>()),
    (
        "TonemapUniforms",
        "tonemap.wgsl",
        std::mem::size_of::<TonemapUniforms>(),
    ),
    (
        "PrefilterUniforms",
        "probes/prefilter.wgsl",
        std::mem::size_of::<PrefilterUniforms>(),
    ),
];

pub use crate::limits::{MAX_PROBES, MAX_SCENE_PROBES};

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct GpuProbe {
    pub proxy_world_to_box: [[f32; 4]; 4],
    pub influence_world_to_local: [[f32; 4]; 4],
    pub bake_position: [f32; 3],
    pub radiance_mips: f32,
    pub influence_half_extents: [f32; 3],
    pub blend_margin: f32,
    pub transmittance_mips: f32,
    pub _pad: [f32; 3],
}

impl GpuProbe {
    pub fn new(probe: &crate::components::ReflectionProbe, transmittance_mips: u32) -> Self {
        GpuProbe {
            proxy_world_to_box: probe.proxy.world_to_unit().to_cols_array_2d(),
            influence_world_to_local: probe.influence.world_to_local().to_cols_array_2d(),
            bake_position: probe.bake_position.into(),
            radiance_mips: probe.mips as f32,
            influence_half_extents: (probe.influence.size * 0.5).into(),
            blend_margin: probe.blend_margin,
            transmittance_mips: transmittance_mips as f32,
            _pad: [0.0; 3],
        }
    }

    /// The same probe applying everywhere at full weight (a bake shadows every surface it
    /// draws through the baked probe's own transmittance).
    pub fn everywhere(mut self) -> Self {
        self.influence_world_to_local = Mat4::IDENTITY.to_cols_array_2d();
        self.influence_half_extents = [1e6; 3];
        self.blend_margin = 1.0;
        self
    }
}

impl Default for GpuProbe {
    fn default() -> Self {
        Zeroable::zeroed()
    }
}

/// Indexed by atlas slot.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct ProbeUniforms {
    pub probes: [GpuProbe; MAX_PROBES],
}

impl ProbeUniforms {
    /// `probes`: (atlas slot, probe); slots at or past [`MAX_PROBES`] are ignored (the
    /// atlas never hands them out).
    pub fn new(probes: impl IntoIterator<Item = (u32, GpuProbe)>) -> Self {
        let mut out: ProbeUniforms = Zeroable::zeroed();
        for (slot, probe) in probes {
            if let Some(dst) = out.probes.get_mut(slot as usize) {
                *dst = probe;
            }
        }
        out
    }
}

/// Per-level uniforms of the prefilter pass.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct PrefilterUniforms {
    pub sample_count: u32,
    pub roughness: f32,
    /// Size of the source cube's base level, for the filtered-importance-sampling LOD.
    pub source_size: f32,
    /// Edge in texels of the level written.
    pub target_size: u32,
}

pub const MAX_SHADOW_MAPS: usize = 4;
pub use crate::limits::{MAX_PLANAR_VIEWS, MAX_POINT_SHADOWS};
/// Layers of the point-shadow array.
pub const POINT_SHADOW_LAYERS: usize = 6 * MAX_POINT_SHADOWS;

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct ShadowUniforms {
    pub light_view_proj: [[[f32; 4]; 4]; MAX_SHADOW_MAPS],
    /// Each point-shadow face's view-projection (`6 * k + face` for point map k).
    pub point_view_proj: [[[f32; 4]; 4]; POINT_SHADOW_LAYERS],
    /// 1 / the map's edge in texels.
    pub texel_size: f32,
    /// Metres the lookup point moves along the normal (about 1.5 texels plus the kernel).
    pub normal_offset: f32,
    pub depth_bias: f32,
    /// 1 / a point-shadow face's edge in texels.
    pub point_texel_size: f32,
    /// The point maps' normal offset, from their own texel size.
    pub point_normal_offset: f32,
    pub _pad: [f32; 3],
}

/// How a fragment of the camera view finds its texel in one planar view's layer:
/// `uv = screen_position * screen_to_uv_scale + screen_to_uv_offset`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct PlanarViewUniforms {
    pub screen_to_uv_scale: [f32; 2],
    pub screen_to_uv_offset: [f32; 2],
    /// How much of the view shows over the probes' reflection (0..1: it fades in and out
    /// as the view is gained or lost).
    pub weight: f32,
    pub _pad: [f32; 3],
}

/// How the forward pass finds the planar reflections (group 3, binding 8): one entry
/// per layer of the planar target; a receiver draw names its layer (`planar_view`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct PlanarUniforms {
    pub views: [PlanarViewUniforms; crate::limits::MAX_PLANAR_VIEWS],
}
