//! Shadow maps: each frame, renders the depth of the shadow casters from each directional
//! or spot light (up to four, in light order) into one layer of a depth-texture array,
//! and from each point light (up to `shadows.point_lights`, in light order) into the six
//! faces of a cube, six layers of a second array (`shadows.point_map_size` texels a face).
//! A point light's faces take every caster, the room's boundary included: LC shadows
//! cannot shadow a light inside a probe's box, which is where a lamp usually stands.
//!
//! Inputs: the prepared draws and, per map, the casters it submits (interior objects, or
//! everything in `shadows.mode = shadowmap`, culled by `visibility.rs` to those whose
//! shadow can be seen), the lights, the bounds of the scene and of what the views see (a
//! directional light's orthographic frustum is fitted to the seen receivers and the
//! casters toward the light, or to the scene with `shadows.fit_view` off). Output: the depth array and the uniforms the
//! forward pass samples it with (PCF, normal offset, slope-scaled raster bias). Shader:
//! `shaders/shadow_map.wgsl`; lookups in `shaders/common/shadows.wgsl`.

use super::context::PassContext;
use super::gpu_scene::{vertex_layout, GpuScene, ViewBinding};
use super::uniforms::{FrameUniforms, ShadowUniforms, MAX_POINT_SHADOWS, MAX_SHADOW_MAPS, POINT_SHADOW_LAYERS};
use super::visibility::{ShadowCulling, ShadowReach, ViewDraws};
use crate::assets::Aabb;
use crate::bounds::Frustum;
use crate::components::{GlobalTransform, Light, LightKind};
use crate::error::Result;
use crate::settings::RenderSettings;
use crate::shaders;
use glam::{Mat4, Vec3};

pub const SHADOW_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// What the shadow pass hands over to the passes that sample its maps: handles to the
/// depth array, its comparison sampler and the uniforms (light matrices, offsets).
#[derive(Clone, PartialEq)]
pub struct ShadowMaps {
    pub depth: wgpu::Texture,
    /// The point lights' cube faces (`POINT_SHADOW_LAYERS` layers).
    pub point_depth: wgpu::Texture,
    pub sampler: wgpu::Sampler,
    pub uniforms: wgpu::Buffer,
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

pub struct ShadowMapPass {
    pipeline: wgpu::RenderPipeline,
    views: Vec<ViewBinding>,
    point_views: Vec<ViewBinding>,
    pub uniforms: wgpu::Buffer,
    pub sampler: wgpu::Sampler,
    /// The depth array, `MAX_SHADOW_MAPS` layers of `size` squared.
    pub texture: wgpu::Texture,
    pub size: u32,
    /// The point lights' faces, `POINT_SHADOW_LAYERS` layers of `point_size` squared.
    point_texture: wgpu::Texture,
    point_size: u32,
}

fn depth_array(device: &wgpu::Device, size: u32, layers: usize) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some("shadow maps"),
        size: wgpu::Extent3d {
            width: size,
            height: size,
            depth_or_array_layers: layers as u32,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: SHADOW_FORMAT,
        // COPY_SRC: the editor's shadow-map debug view reads it back.
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT
            | wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    })
}

impl ShadowMapPass {
    /// The pass's name in CPU and GPU timings (the HUD, `bench`, the `hud:` report).
    pub const NAME: &'static str = "shadow_map";

    pub fn new(device: &wgpu::Device, scene: &GpuScene) -> Result<Self> {
        let module = shaders::create_module(device, "shadow_map.wgsl")?;
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("shadow map layout"),
            bind_group_layouts: &[Some(&scene.layouts.frame), Some(&scene.layouts.draw)],
            immediate_size: 0,
        });
        let pipeline = shaders::validated(device, "shadow_map.wgsl", "pipeline", || {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("shadow map"),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some("vs_depth"),
                    compilation_options: Default::default(),
                    buffers: &[Some(vertex_layout())],
                },
                primitive: wgpu::PrimitiveState {
                    // Both faces cast: thin or open casters must not leak light.
                    cull_mode: None,
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: SHADOW_FORMAT,
                    depth_write_enabled: Some(true),
                    depth_compare: Some(wgpu::CompareFunction::Less),
                    stencil: Default::default(),
                    // Slope-scaled bias: grazing surfaces need more (acne), facing ones less.
                    bias: wgpu::DepthBiasState {
                        constant: 2,
                        slope_scale: 1.5,
                        clamp: 0.0,
                    },
                }),
                multisample: Default::default(),
                fragment: None,
                multiview_mask: None,
                cache: None,
            })
        })?;
        let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("shadow uniforms"),
            size: std::mem::size_of::<ShadowUniforms>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("shadow comparison sampler"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            compare: Some(wgpu::CompareFunction::LessEqual),
            ..Default::default()
        });
        let size = 1;
        Ok(ShadowMapPass {
            pipeline,
            views: (0..MAX_SHADOW_MAPS)
                .map(|i| ViewBinding::new(device, &scene.layouts, &format!("shadow view {i}")))
                .collect(),
            point_views: (0..POINT_SHADOW_LAYERS)
                .map(|i| ViewBinding::new(device, &scene.layouts, &format!("point shadow face {i}")))
                .collect(),
            uniforms,
            sampler,
            texture: depth_array(device, size, MAX_SHADOW_MAPS),
            size,
            point_texture: depth_array(device, size, POINT_SHADOW_LAYERS),
            point_size: size,
        })
    }

    /// Picks the shadowed lights (directional and spot, first four) and their matrices
    /// (directional ones fitted to `receivers` when given). Returns, per light in order,
    /// its shadow view if it has one.
    /// Which lights get maps this frame, per light (in light order): one view for a
    /// directional or spot light (up to `MAX_SHADOW_MAPS`), six for a point light (up to
    /// `shadows.point_lights`), none for the others.
    pub fn plan(
        &self,
        lights: &[(Light, GlobalTransform)],
        bounds: &Aabb,
        receivers: Option<&Aabb>,
        settings: &RenderSettings,
    ) -> Vec<Vec<ShadowView>> {
        let (mut maps, mut points) = (0u32, 0u32);
        let point_budget = settings.shadows.point_lights.min(MAX_POINT_SHADOWS as u32);
        lights
            .iter()
            .map(|(light, global)| match light.kind {
                LightKind::Point { range } => {
                    if points >= point_budget {
                        return Vec::new();
                    }
                    points += 1;
                    let size = settings.shadows.point_map_size;
                    point_face_views(
                        global.translation(),
                        range,
                        size,
                        settings.shadows.pcf_radius(),
                        points - 1,
                    )
                    .to_vec()
                }
                _ => {
                    if maps as usize >= MAX_SHADOW_MAPS {
                        return Vec::new();
                    }
                    let Some(mut view) = light_view_proj(light, global, bounds, receivers, settings.shadows.map_size)
                    else {
                        return Vec::new();
                    };
                    view.layer = maps;
                    maps += 1;
                    vec![view]
                }
            })
            .collect()
    }

    pub fn record(
        &mut self,
        ctx: &PassContext,
        encoder: &mut wgpu::CommandEncoder,
        views: &[ShadowView],
        casters: &[ViewDraws],
    ) -> (Option<ShadowMaps>, u64) {
        if views.is_empty() {
            return (None, 0);
        }
        let (device, queue, settings) = (ctx.device, ctx.queue, ctx.settings);
        let size = settings.shadows.map_size;
        if size != self.size {
            self.texture = depth_array(device, size, MAX_SHADOW_MAPS);
            self.size = size;
        }
        let point_size = settings.shadows.point_map_size;
        if point_size != self.point_size {
            self.point_texture = depth_array(device, point_size, POINT_SHADOW_LAYERS);
            self.point_size = point_size;
        }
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
        let radius = settings.shadows.pcf_radius() as f32;
        // One and a half texels of normal offset (more with a wider PCF kernel, which
        // reaches further from the shaded point); the raster state carries the slope bias.
        uniforms.texel_size = 1.0 / size as f32;
        uniforms.normal_offset = texel_world * (1.5 + radius);
        uniforms.point_texel_size = 1.0 / point_size as f32;
        uniforms.point_normal_offset = point_texel_world * (1.5 + radius);
        uniforms.depth_bias = 0.0005;
        queue.write_buffer(&self.uniforms, 0, bytemuck::bytes_of(&uniforms));
        let mut bytes_written = 0u64;
        let texel_bytes = SHADOW_FORMAT.block_copy_size(None).unwrap_or(4) as u64;
        for (view, casters) in views.iter().zip(casters) {
            let (binding, texture, edge) = match view.point {
                true => (&self.point_views[view.layer as usize], &self.point_texture, point_size),
                false => (&self.views[view.layer as usize], &self.texture, size),
            };
            bytes_written += edge as u64 * edge as u64 * texel_bytes;
            let frame = FrameUniforms::new(view.view_proj, Vec3::ZERO, settings, &[]);
            binding.write(queue, &frame);
            let layer = super::target::layer_view(texture, view.layer, "shadow map layer");
            let query = ctx.begin_query(Self::NAME, encoder);
            {
                let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("shadow map"),
                    color_attachments: &[],
                    depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                        view: &layer,
                        depth_ops: Some(wgpu::Operations {
                            load: wgpu::LoadOp::Clear(1.0),
                            store: wgpu::StoreOp::Store,
                        }),
                        stencil_ops: None,
                    }),
                    timestamp_writes: query.as_ref().and_then(|q| q.render_pass_timestamp_writes()),
                    occlusion_query_set: None,
                    multiview_mask: None,
                });
                pass.set_pipeline(&self.pipeline);
                pass.set_bind_group(0, &binding.bind_group, &[]);
                ctx.scene.record_draws_geometry(&mut pass, casters.iter(ctx.draws));
            }
            ctx.end_query(encoder, query);
        }
        let maps = ShadowMaps {
            depth: self.texture.clone(),
            point_depth: self.point_texture.clone(),
            sampler: self.sampler.clone(),
            uniforms: self.uniforms.clone(),
        };
        (Some(maps), bytes_written)
    }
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
