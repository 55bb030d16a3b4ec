//! The lamp shadows a bake shades with. LC shadows cannot shadow a light inside the
//! probe's box, and a lamp's light would otherwise pass through the walls of its room
//! into the bake of the next one; so the radiance bake and the relight look point lights
//! up in cube shadow maps of the static scene, as the frame does with its own maps. The
//! lamps are those whose range reaches the probe's proxy box, nearest the bake point
//! first, as many as `shadows.point_lights` allows (none with shadow maps off). Every
//! static draw casts, whatever its shadow role (the walls are what stops the lamp), and
//! nothing dynamic: a bake holds the static scene.
//!
//! Inputs: the probe, the bake's lights, the draws, the settings. Outputs: the lights
//! with their maps' layers, the maps' face views and casters, and the uniforms the bake
//! samples them with; the bake pass (`bake_pass.rs`) draws them with the frame's shadow
//! pass (`render/shadow_map.rs`; the views are `render/shadow_views.rs`), and the light key (`key.rs`) hashes the same values.

use super::inputs::RADIANCE_FRAME;
use crate::bounds::Frustum;
use crate::components::{Mobility, ReflectionProbe};
use crate::render::gpu_scene::DrawItem;
use crate::render::shadow_views::{point_face_views, shadow_uniforms, ShadowView};
use crate::render::uniforms::{GpuLight, ShadowUniforms, LIGHT_POINT, MAX_POINT_SHADOWS, NO_SHADOW_MAP};
use crate::settings::RenderSettings;
use glam::Vec3;

/// `lights` as a bake of `probe` reads them: the lamps it shadows get the first layer of
/// their six faces (`6 * k`, k in order of distance from the bake point), every other
/// light none.
pub fn shadowed_lights(probe: &ReflectionProbe, lights: &[GpuLight], settings: &RenderSettings) -> Vec<GpuLight> {
    let budget = match settings.shadows.maps_on() {
        true => (settings.shadows.point_lights as usize).min(MAX_POINT_SHADOWS),
        false => 0,
    };
    let reach = probe.proxy.bounds();
    let c = probe.bake_position;
    let mut lamps: Vec<(usize, f32)> = lights
        .iter()
        .enumerate()
        .filter(|(_, l)| l.kind == LIGHT_POINT && l.reaches(&reach))
        .map(|(i, l)| (i, Vec3::from(l.position).distance_squared(c)))
        .collect();
    // Stable: lamps as far away keep light order.
    lamps.sort_by(|a, b| a.1.total_cmp(&b.1));
    lamps.truncate(budget);
    lights
        .iter()
        .enumerate()
        .map(|(i, l)| GpuLight {
            shadow_layer: lamps
                .iter()
                .position(|(lamp, _)| *lamp == i)
                .map_or(NO_SHADOW_MAP, |k| 6 * k as i32),
            ..*l
        })
        .collect()
}

/// The face views of the maps `lights` (from [`shadowed_lights`]) are looked up in.
pub fn shadow_views(lights: &[GpuLight], settings: &RenderSettings) -> Vec<ShadowView> {
    lights
        .iter()
        .filter(|l| l.shadow_layer != NO_SHADOW_MAP)
        .flat_map(|l| {
            point_face_views(
                Vec3::from(l.position),
                l.range,
                settings.shadows.point_map_size,
                RADIANCE_FRAME.pcf_radius,
                l.shadow_layer as u32 / 6,
            )
        })
        .collect()
}

/// Whether `d` is drawn into the face `view`, of frustum `frustum`: static, and in the
/// face's frustum (whose far plane is the lamp's range).
pub fn casts(d: &DrawItem, frustum: &Frustum) -> bool {
    d.mobility == Mobility::Static && frustum.intersects(&d.bounds)
}

/// The uniforms the bake samples the maps of `views` with.
pub fn uniforms(views: &[ShadowView], settings: &RenderSettings) -> ShadowUniforms {
    // The directional array is not drawn in a bake: its edge is a stand-in's.
    shadow_uniforms(views, (1, settings.shadows.point_map_size), RADIANCE_FRAME.pcf_radius)
}
