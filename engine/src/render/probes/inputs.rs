//! What a probe's bake draws and with which views, built on the CPU: the face cameras
//! (their bases, planes and uniforms), the probe uniforms, the clear values, the frame
//! variants of the two bake passes, and which draws each pass takes. The bake pass
//! (`bake_pass.rs`) uploads these and the bake key (`key.rs`) hashes the same values, so
//! both sit above this file and neither imports the other.
//!
//! Each face culls as the camera's view does: to its frustum, and (with room culling)
//! to the rooms a walk through the openings from the bake point reaches
//! ([`face_rooms`]). The key hashes, per draw, which faces keep it, so a face that starts
//! or stops skipping a room it may see (another probe's box moved, a door closed)
//! changes the key, and an edit in a room no face reaches leaves it.
//!
//! Inputs: a probe, the world, its assets and settings, the level's rooms. Outputs:
//! [`BakeInputs`], the face views' [`FrameUniforms`], their frusta and rooms, the bake's
//! [`ProbeUniforms`] and its two [`FrameVariant`]s.

use crate::bounds::Frustum;
use crate::components::{Mobility, ReflectionProbe, ShadowRole};
use crate::render::gpu_scene::DrawItem;
use crate::render::room_view::{RoomFilter, RoomSet};
use crate::render::rooms::RoomGraph;
use crate::render::uniforms::{FrameUniforms, GpuLight, GpuProbe, ProbeUniforms};
use crate::render::variant::{FrameFeatures, FrameVariant};
use glam::{Mat4, Vec3, Vec4};

/// (right, up, forward) of each face's camera: the direction through face texel (s, t)
/// in [-1, 1]^2 (t down) is forward + s * right - t * up. Same table as
/// `cube_face_direction` in `shaders/common/cube.wgsl`.
pub const FACE_BASES: [(Vec3, Vec3, Vec3); 6] = [
    (Vec3::NEG_Z, Vec3::Y, Vec3::X),
    (Vec3::Z, Vec3::Y, Vec3::NEG_X),
    (Vec3::X, Vec3::NEG_Z, Vec3::Y),
    (Vec3::X, Vec3::Z, Vec3::NEG_Y),
    (Vec3::X, Vec3::Y, Vec3::Z),
    (Vec3::NEG_X, Vec3::Y, Vec3::NEG_Z),
];

/// World → view matrix of face `face` seen from `c` (view space looks down -Z).
pub fn face_view(face: usize, c: Vec3) -> Mat4 {
    let (right, up, forward) = FACE_BASES[face];
    let back = -forward;
    Mat4::from_cols(
        Vec4::new(right.x, up.x, back.x, 0.0),
        Vec4::new(right.y, up.y, back.y, 0.0),
        Vec4::new(right.z, up.z, back.z, 0.0),
        Vec4::new(-right.dot(c), -up.dot(c), -back.dot(c), 1.0),
    )
}

/// Near and far planes of the face cameras.
pub const FACE_NEAR: f32 = 0.02;
pub const FACE_FAR: f32 = 500.0;

/// The radiance bake's shader features: LC shadows through the probe's own
/// transmittance, always locally corrected, and the lamps' cube shadow maps of the
/// static scene (`bake_shadows.rs`), one bilinear comparison a lookup (the prefilter
/// blurs the radiance anyway, and a 3x3 kernel made a 256² relight 1.7x slower); no
/// reflections (its radiance is what is being baked), never a debug view.
pub const RADIANCE_FRAME: FrameVariant = FrameVariant {
    features: FrameFeatures::LC_SHADOWS
        .union(FrameFeatures::LOCAL_CORRECTION)
        .union(FrameFeatures::SHADOW_MAPS),
    pcf_radius: 0,
    debug_view: crate::settings::DebugView::None,
};

/// The transmittance bake's shader features: none (it writes the boundary's tint).
pub const TRANSMITTANCE_FRAME: FrameVariant = FrameVariant {
    features: FrameFeatures::empty(),
    pcf_radius: 0,
    debug_view: crate::settings::DebugView::None,
};

/// The transmittance cube's clear value: where no boundary surface is seen, light passes.
pub const TRANSMITTANCE_CLEAR: [f32; 4] = [1.0; 4];

/// What a view's colour clears to: the ambient sky's radiance (colour times intensity),
/// opaque. The camera view's HDR target, and a bake's radiance faces where the bake
/// point sees out.
pub fn sky_clear(settings: &crate::settings::RenderSettings) -> [f32; 4] {
    (Vec3::from(settings.ambient.sky) * settings.ambient.intensity)
        .extend(1.0)
        .into()
}

/// The projection of the face cameras.
pub fn face_projection() -> Mat4 {
    glam::camera::rh::proj::directx::perspective(std::f32::consts::FRAC_PI_2, 1.0, FACE_NEAR, FACE_FAR)
}

/// The frusta of the six face cameras at `c`.
pub fn face_frusta(c: Vec3) -> [Frustum; 6] {
    std::array::from_fn(|face| Frustum::from_view_proj(&(face_projection() * face_view(face, c))))
}

/// The rooms of `graph` each face of a bake from `c` may see: the walk through the
/// openings the camera's view makes, from the bake point through the face's frustum;
/// every room without room culling (`culling.rooms`, with `culling.frustum`), or when
/// the bake point stands in no room.
pub fn face_rooms(graph: &RoomGraph, c: Vec3, culling: &crate::settings::CullingSettings) -> [RoomFilter; 6] {
    std::array::from_fn(|face| {
        if culling.culls_rooms() {
            RoomFilter::new(graph, c, &(face_projection() * face_view(face, c)))
        } else {
            RoomFilter::default()
        }
    })
}

/// The faces (bit i: face i) that draw a draw bounded by `bounds`, touching the rooms
/// `touching`, where it can show: inside the face's frustum (exact: outside it, no
/// fragment) and kept by the face's rooms (`rooms`, from [`face_rooms`]).
pub fn drawing_faces(
    frusta: &[Frustum; 6],
    rooms: &[RoomFilter; 6],
    bounds: &crate::assets::Aabb,
    touching: RoomSet,
) -> u8 {
    (0..6)
        .filter(|&f| rooms[f].keeps_touching(touching) && frusta[f].intersects(bounds))
        .fold(0, |mask, f| mask | 1 << f)
}

/// The uniforms of the six face views of `probe`'s bake, lit by `lights` and the
/// settings' ambient.
pub fn face_uniforms(
    probe: &ReflectionProbe,
    settings: &crate::settings::RenderSettings,
    lights: &[GpuLight],
) -> [FrameUniforms; 6] {
    let c = probe.bake_position;
    std::array::from_fn(|face| FrameUniforms::new(face_projection() * face_view(face, c), c, settings, lights))
}

/// The probe uniforms of a bake: `probe` alone, in `slot`, applying everywhere, so every
/// baked surface is shadowed through its own transmittance.
pub fn bake_probe_uniforms(probe: &ReflectionProbe, slot: u32, transmittance_mips: u32) -> ProbeUniforms {
    ProbeUniforms::new([(slot, GpuProbe::new(probe, transmittance_mips).everywhere())])
}

/// Whether `probe`'s radiance bake draws `d`: static and not hidden from the probe.
pub fn bakes(probe: &ReflectionProbe, d: &DrawItem) -> bool {
    d.mobility == Mobility::Static && !probe.hidden.contains(&d.entity)
}

/// Whether `probe`'s transmittance bake draws `d`: the room's boundary seen from C
/// (interior objects are left to the shadow maps).
pub fn bakes_boundary(probe: &ReflectionProbe, d: &DrawItem) -> bool {
    bakes(probe, d) && d.shadow_role == ShadowRole::Boundary
}

/// The lights a bake (or a relight) shades with: the world's first
/// [`MAX_LIGHTS`](crate::render::uniforms::MAX_LIGHTS), without shadow maps.
pub fn bake_lights(world: &hecs::World) -> Vec<GpuLight> {
    world
        .query::<(&crate::components::Light, &crate::components::GlobalTransform)>()
        .iter()
        .take(crate::render::uniforms::MAX_LIGHTS)
        .map(|(l, g)| GpuLight::new(l, g, None))
        .collect()
}

/// What the bake of one probe draws: the draws, each with the bake's slot alone as its
/// probe, and the lights (no shadow maps in a bake). Built on the CPU: the bake uploads
/// it, and the bake key hashes it.
pub struct BakeInputs {
    pub draws: Vec<DrawItem>,
    pub lights: Vec<GpuLight>,
}

impl BakeInputs {
    /// The bake inputs of `world` for a bake into atlas slot `slot`; with `lit` false,
    /// without its lights (the key of the geometry alone).
    pub fn gather(world: &hecs::World, assets: &crate::assets::Assets, slot: u32, lit: bool) -> Self {
        let lights = if lit { bake_lights(world) } else { Vec::new() };
        // Every static draw: each face culls to its own frustum when it records.
        let mut draws =
            crate::render::gpu_scene::draw_list(world, assets, super::reach::ProbeChoice::Only(slot), &lights, |_| {
                true
            });
        // Both bake passes read the same draw uniforms; the transmittance pass reads a
        // subset of what the radiance pass reads.
        for d in &mut draws {
            let key = crate::render::variant::VariantKey::new(RADIANCE_FRAME, d.material);
            d.uniforms = d.uniforms.as_read_by(&key);
        }
        BakeInputs { draws, lights }
    }
}
