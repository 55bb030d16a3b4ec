//! Shadow views, on the CPU: where each shadow map looks from (a directional light's
//! orthographic box fitted to what the views see, a spot light's perspective frustum, a
//! point light's six cube faces), where a light's shadows can fall (for culling casters
//! whose shadow no view sees), and the uniforms the shading samples the maps with. The
//! frame's shadow pass (`shadow_map.rs`) draws these views; the bake's lamp shadows
//! (`probes/bake_shadows.rs`) and its key compute the same ones without drawing.
//!
//! Inputs: lights and their transforms, the bounds of the scene and of what the views
//! see, map sizes and the PCF radius. Outputs: [`ShadowView`]s, [`ShadowCulling`] and
//! [`ShadowUniforms`].

use super::uniforms::ShadowUniforms;
use crate::assets::Aabb;
use crate::bounds::Frustum;
use crate::components::{GlobalTransform, Light, LightKind};
use glam::{Mat4, Vec3};

/// Where a shadow-casting light's shadows go, for testing which casters can cast a seen
/// shadow.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ShadowReach {
    /// Parallel light along `direction` (unit); no shadow is longer than `length` (the
    /// scene's diagonal).
    Directional { direction: Vec3, length: f32 },
    /// Light from `position`; nothing beyond `range` is lit by it.
    Spot { position: Vec3, range: f32 },
}

impl ShadowReach {
    /// Whether the shadow of a caster bounded by `b` can fall inside the view `seen`: the
    /// box swept away from the light (to the shadow's furthest reach) meets the frustum.
    /// For a spot, every shadow point lies on a ray from the light through a box point,
    /// at most `range` from the light, so within the hull of the box and its copy scaled
    /// about the light by `range / (nearest box distance)`.
    pub fn may_shadow(&self, b: &Aabb, seen: &Frustum) -> bool {
        let corners = b.corners();
        let mut hull = [Vec3::ZERO; 16];
        hull[..8].copy_from_slice(&corners);
        match *self {
            ShadowReach::Directional { direction, length } => {
                for (i, c) in corners.iter().enumerate() {
                    hull[8 + i] = *c + direction * length;
                }
            }
            ShadowReach::Spot { position, range } => {
                let nearest = b.min.max(position.min(b.max)).distance(position);
                if nearest <= 1e-4 {
                    // The light is inside the caster: its shadow goes everywhere.
                    return true;
                }
                let scale = (range / nearest).max(1.0);
                for (i, c) in corners.iter().enumerate() {
                    hull[8 + i] = position + (*c - position) * scale;
                }
            }
        }
        seen.intersects_hull(&hull)
    }
}

/// One shadow map's view for culling: its own frustum and where its shadows go.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShadowCulling {
    pub frustum: Frustum,
    pub reach: ShadowReach,
    /// How far (world units) a seen receiver's lookup reaches past its own point: the
    /// normal offset, the PCF kernel and the bilinear footprint. Casters are grown by it,
    /// so no texel a visible receiver samples loses its caster.
    pub margin: f32,
}

/// A light that gets a shadow map this frame: its layer and view-projection.
#[derive(Clone, Copy, Debug)]
pub struct ShadowView {
    /// Its layer: of the directional and spot maps, or of the point faces (`point`).
    pub layer: u32,
    /// A face of a point light's cube map.
    pub point: bool,
    pub view_proj: Mat4,
    /// World size of one shadow-map texel (at the light's range midpoint for spots).
    pub texel_world: f32,
    /// Where the light's shadows go (which casters can cast a seen shadow).
    pub reach: ShadowReach,
}

impl ShadowView {
    /// The map's view as culling sees it, with lookups of PCF radius `pcf_radius` taps.
    pub fn culling(&self, pcf_radius: u32) -> ShadowCulling {
        // Normal offset (1.5 + r texels), the kernel (r), bilinear (1) and a texel to
        // spare, doubled: a spot's `texel_world` is its size at half its range.
        let texels = 2.0 * (2.0 * pcf_radius as f32 + 3.5);
        ShadowCulling {
            frustum: Frustum::from_view_proj(&self.view_proj),
            reach: self.reach,
            margin: self.texel_world * texels,
        }
    }
}

/// The view-projection of a shadow-casting light, or None for point lights. A
/// directional light's orthographic box covers `receivers` (what the views see, when
/// given and not empty) and every caster between them and the light, else the scene.
pub fn light_view_proj(
    light: &Light,
    global: &GlobalTransform,
    scene_bounds: &Aabb,
    receivers: Option<&Aabb>,
    map_size: u32,
) -> Option<ShadowView> {
    let dir = global.forward();
    let up = if dir.y.abs() > 0.99 { Vec3::Z } else { Vec3::Y };
    match light.kind {
        LightKind::Directional => {
            if scene_bounds.is_empty() {
                return None;
            }
            let center = scene_bounds.center();
            let radius = (scene_bounds.max - scene_bounds.min).length() * 0.5;
            let eye = center - dir * (radius * 2.0);
            let view = glam::camera::rh::view::look_to_mat4(eye, dir, up);
            // Fit the orthographic box to the bounds as the light sees them.
            let scene = scene_bounds.transformed(&view);
            let (min, max) = match receivers.filter(|r| !r.is_empty()) {
                Some(r) => fitted_box(&r.transformed(&view), &scene, map_size),
                None => (scene.min, scene.max),
            };
            let proj = glam::camera::rh::proj::directx::orthographic(min.x, max.x, min.y, max.y, -max.z, -min.z);
            let texel_world = (max.x - min.x).max(max.y - min.y) / map_size as f32;
            Some(ShadowView {
                layer: 0,
                point: false,
                view_proj: proj * view,
                texel_world,
                reach: ShadowReach::Directional {
                    direction: dir,
                    length: radius * 2.0,
                },
            })
        }
        LightKind::Spot { range, outer_deg, .. } => {
            let eye = global.translation();
            let view = glam::camera::rh::view::look_to_mat4(eye, dir, up);
            let fov = (outer_deg * 2.0 + 2.0).to_radians().min(std::f32::consts::PI * 0.95);
            let near = (range * 0.002).max(0.01);
            let proj = glam::camera::rh::proj::directx::perspective(fov, 1.0, near, range);
            let texel_world = 2.0 * (fov * 0.5).tan() * range * 0.5 / map_size as f32;
            Some(ShadowView {
                layer: 0,
                point: false,
                view_proj: proj * view,
                texel_world,
                reach: ShadowReach::Spot { position: eye, range },
            })
        }
        LightKind::Point { .. } => None,
    }
}

/// The six face views of a point light at `position` reaching `range`, on faces of
/// `face_size` texels whose lookups reach `pcf_radius` taps: the cube's faces (the bake's
/// face cameras, `probes/inputs.rs`), each a little wider than 90 degrees so a kernel
/// near a face's edge stays on the face. Layers `6 * index..`.
pub fn point_face_views(position: Vec3, range: f32, face_size: u32, pcf_radius: u32, index: u32) -> [ShadowView; 6] {
    // The kernel, bilinear filtering, the normal offset's texel and a spare one.
    let margin_texels = pcf_radius as f32 + 3.0;
    let half_extent = 1.0 + 2.0 * margin_texels / face_size as f32;
    let fov = 2.0 * half_extent.atan();
    let near = (range * 0.002).max(0.01);
    let proj = glam::camera::rh::proj::directx::perspective(fov, 1.0, near, range);
    let texel_world = 2.0 * half_extent * range * 0.5 / face_size as f32;
    std::array::from_fn(|face| ShadowView {
        layer: 6 * index + face as u32,
        point: true,
        view_proj: proj * super::probes::inputs::face_view(face, position),
        texel_world,
        reach: ShadowReach::Spot { position, range },
    })
}

/// The light-space box of a map fitted to the receivers `r` (light space, `scene` the
/// scene's): across the light, `r`'s footprint and a texel, its size rounded up to an
/// eighth of an octave and its centre snapped to whole texels (the map keeps still while the camera
/// moves a little: no shimmering edges); along the light, from the scene's side nearest
/// the light (every caster that can shadow `r`) to `r`'s far side.
fn fitted_box(r: &Aabb, scene: &Aabb, map_size: u32) -> (Vec3, Vec3) {
    let half = ((r.max.x - r.min.x).max(r.max.y - r.min.y) * 0.5).max(1e-3);
    let step = 2f32.powf(half.log2().floor()) / 8.0;
    // A texel more on each side: snapping the centre moves it by at most half of one.
    let half = (half / step).ceil() * step * map_size as f32 / (map_size as f32 - 2.0);
    let texel = 2.0 * half / map_size as f32;
    let centre = ((r.min + r.max) * 0.5 / texel).round() * texel;
    (
        Vec3::new(centre.x - half, centre.y - half, r.min.z),
        Vec3::new(centre.x + half, centre.y + half, scene.max.z),
    )
}

/// The uniforms the passes sample `views` with: their matrices, and the texel sizes and
/// normal offsets of the arrays (edges `map_size` and `point_map_size`), for a PCF
/// kernel of `pcf_radius` taps. A bake's relight hashes them into its key.
pub fn shadow_uniforms(
    views: &[ShadowView],
    (map_size, point_map_size): (u32, u32),
    pcf_radius: u32,
) -> ShadowUniforms {
    let mut uniforms: ShadowUniforms = bytemuck::Zeroable::zeroed();
    let (mut texel_world, mut point_texel_world): (f32, f32) = (0.0, 0.0);
    for view in views {
        let matrix = view.view_proj.to_cols_array_2d();
        if view.point {
            uniforms.point_view_proj[view.layer as usize] = matrix;
            point_texel_world = point_texel_world.max(view.texel_world);
        } else {
            uniforms.light_view_proj[view.layer as usize] = matrix;
            texel_world = texel_world.max(view.texel_world);
        }
    }
    let radius = pcf_radius as f32;
    // One and a half texels of normal offset (more with a wider PCF kernel, which
    // reaches further from the shaded point); the raster state carries the slope bias.
    uniforms.texel_size = 1.0 / map_size as f32;
    uniforms.normal_offset = texel_world * (1.5 + radius);
    uniforms.point_texel_size = 1.0 / point_map_size as f32;
    uniforms.point_normal_offset = point_texel_world * (1.5 + radius);
    uniforms.depth_bias = 0.0005;
    uniforms
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_fitted_map_covers_its_receivers_and_moves_by_whole_texels() {
        let scene = Aabb {
            min: Vec3::new(-50.0, -50.0, -100.0),
            max: Vec3::new(50.0, 50.0, -1.0),
        };
        let receivers = Aabb {
            min: Vec3::new(1.0, 2.0, -30.0),
            max: Vec3::new(5.0, 4.5, -20.0),
        };
        let (min, max) = fitted_box(&receivers, &scene, 1024);
        assert!(min.x <= receivers.min.x && min.y <= receivers.min.y);
        assert!(max.x >= receivers.max.x && max.y >= receivers.max.y);
        // From the receivers' far side to the scene's side nearest the light.
        assert_eq!((min.z, max.z), (receivers.min.z, scene.max.z));
        // Far tighter than the scene's 100 m.
        assert!(max.x - min.x < 6.0, "{min} {max}");
        let texel = (max.x - min.x) / 1024.0;
        for k in 1..20 {
            let shift = Vec3::X * (k as f32 * 0.13 * texel);
            let moved = Aabb {
                min: receivers.min + shift,
                max: receivers.max + shift,
            };
            let (min2, max2) = fitted_box(&moved, &scene, 1024);
            assert!(
                ((max2.x - min2.x) - (max.x - min.x)).abs() < 1e-5,
                "the size keeps still"
            );
            let texels = (min2.x - min.x) / texel;
            assert!((texels - texels.round()).abs() < 1e-2, "moved by {texels} texels");
            assert!(min2.x <= moved.min.x && max2.x >= moved.max.x);
        }
    }
}
