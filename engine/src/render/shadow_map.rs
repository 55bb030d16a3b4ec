//! Shadow maps: renders the depth of the shadow casters from each directional or spot
//! light (up to four, in light order) into one layer of a depth-texture array, and from
//! each point light (up to `shadows.point_lights`, brightest at the camera first) into
//! the six faces of a cube, six layers of a second array (`shadows.point_map_size`
//! texels a face). A point light's faces take every caster, the room's boundary
//! included: LC shadows cannot shadow a light inside a probe's box, which is where a lamp
//! usually stands. A layer whose view and casters are those it already holds is kept
//! (`shadows.keep_unchanged`): a lamp that does not move, with nothing moving in its
//! range, draws its faces once. The bake draws its lamps' maps with an instance of this
//! pass of its own (`probes/bake_shadows.rs`).
//!
//! Inputs: the prepared draws and, per map, the casters it submits (interior objects, or
//! everything in `shadows.mode = shadowmap`, culled by `visibility.rs` to those whose
//! shadow can be seen), the views (`shadow_views.rs`: a directional light's box fitted to
//! the seen receivers, a spot's frustum, a lamp's faces). Output: the depth arrays and the
//! uniforms the forward pass samples them with (PCF, normal offset, slope-scaled raster
//! bias), and what it drew ([`ShadowWork`]). Shader: `shaders/shadow_map.wgsl`; lookups
//! in `shaders/common/shadows.wgsl`.

use super::context::PassContext;
use super::gpu_scene::{vertex_layout, DrawItem, GpuScene, ViewBinding};
use super::shadow_views::{light_view_proj, point_face_views, shadow_uniforms, ShadowView};
use super::uniforms::{FrameUniforms, ShadowUniforms, MAX_POINT_SHADOWS, MAX_SHADOW_MAPS, POINT_SHADOW_LAYERS};
use super::visibility::ViewDraws;
use crate::assets::Aabb;
use crate::components::{GlobalTransform, Light, LightKind};
use crate::error::Result;
use crate::settings::RenderSettings;
use crate::shaders;
use glam::Vec3;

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

pub struct ShadowMapPass {
    pipeline: wgpu::RenderPipeline,
    views: Vec<ViewBinding>,
    point_views: Vec<ViewBinding>,
    pub uniforms: wgpu::Buffer,
    pub sampler: wgpu::Sampler,
    /// The depth array, `MAX_SHADOW_MAPS` layers of `size` squared.
    pub texture: wgpu::Texture,
    pub size: u32,
    /// The point lights' faces, `point_layers` (six a light of the budget, at most
    /// `POINT_SHADOW_LAYERS`) of `point_size` squared.
    point_texture: wgpu::Texture,
    point_size: u32,
    point_layers: usize,
    /// What each layer of the two arrays holds ([`layer_content`]), once drawn.
    held: [Option<u64>; MAX_SHADOW_MAPS],
    point_held: [Option<u64>; POINT_SHADOW_LAYERS],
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
            point_texture: depth_array(device, size, 6),
            point_size: size,
            point_layers: 6,
            held: [None; MAX_SHADOW_MAPS],
            point_held: [None; POINT_SHADOW_LAYERS],
        })
    }

    /// Which lights get maps this frame, per light (in light order): one view for a
    /// directional or spot light (the first `MAX_SHADOW_MAPS`, directional ones fitted to
    /// `receivers` when given), six for a point light (up to `shadows.point_lights`),
    /// none for the others. `seen`: what the views see and the camera's position, when
    /// there is a camera; then a point light whose range reaches nothing seen gets no
    /// map, and the budget goes to the lamps brightest at the camera (intensity over
    /// squared distance: nearest and brightest first), else in light order.
    pub fn plan(
        &self,
        lights: &[(Light, GlobalTransform)],
        bounds: &Aabb,
        receivers: Option<&Aabb>,
        seen: Option<(&Aabb, Vec3)>,
        settings: &RenderSettings,
    ) -> Vec<Vec<ShadowView>> {
        let point_budget = (settings.shadows.point_lights as usize).min(MAX_POINT_SHADOWS);
        let mut lamps: Vec<(usize, f32)> = lights
            .iter()
            .enumerate()
            .filter_map(|(i, (light, global))| {
                let LightKind::Point { range } = light.kind else {
                    return None;
                };
                let at = global.translation();
                let brightness = light.intensity * Vec3::from(light.color).max_element();
                match seen {
                    Some((seen, camera)) => {
                        let nearest = at.clamp(seen.min, seen.max);
                        (!seen.is_empty() && nearest.distance_squared(at) < range * range)
                            .then(|| (i, brightness / at.distance_squared(camera).max(1e-4)))
                    }
                    None => Some((i, 0.0)),
                }
            })
            .collect();
        // Stable: equal scores keep light order.
        lamps.sort_by(|a, b| b.1.total_cmp(&a.1));
        lamps.truncate(point_budget);
        let mut maps = 0u32;
        lights
            .iter()
            .enumerate()
            .map(|(i, (light, global))| match light.kind {
                LightKind::Point { range } => match lamps.iter().position(|(lamp, _)| *lamp == i) {
                    Some(k) => point_face_views(
                        global.translation(),
                        range,
                        settings.shadows.point_map_size,
                        settings.shadows.pcf_radius(),
                        k as u32,
                    )
                    .to_vec(),
                    None => Vec::new(),
                },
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

    /// Renders the maps of `views` (each drawing its `casters`), looked up with a PCF
    /// kernel of `pcf_radius` taps. A layer whose view and casters (each one's mesh and
    /// world matrix) are those it already holds is kept, not drawn again: a lamp that
    /// does not move, with nothing moving in its range, renders its faces once.
    pub fn record(
        &mut self,
        ctx: &PassContext,
        encoder: &mut wgpu::CommandEncoder,
        views: &[ShadowView],
        casters: &[ViewDraws],
        pcf_radius: u32,
    ) -> (Option<ShadowMaps>, ShadowWork) {
        let mut work = ShadowWork::default();
        if views.is_empty() {
            return (None, work);
        }
        let (device, queue, settings) = (ctx.device, ctx.queue, ctx.settings);
        // Only the arrays this frame draws into grow to their size: a bake, which draws
        // point faces alone, keeps a 1x1 directional array.
        let size = settings.shadows.map_size;
        if size != self.size && views.iter().any(|v| !v.point) {
            self.texture = depth_array(device, size, MAX_SHADOW_MAPS);
            self.size = size;
            self.held.iter_mut().for_each(|h| *h = None);
        }
        // Six layers a point light the budget allows, not the most any budget allows.
        let point_size = settings.shadows.point_map_size;
        let point_layers = views.iter().filter(|v| v.point).map(|v| v.layer as usize / 6 + 1).max();
        if let Some(lights) = point_layers {
            let layers = 6 * lights
                .max(settings.shadows.point_lights as usize)
                .min(MAX_POINT_SHADOWS);
            if point_size != self.point_size || layers != self.point_layers {
                self.point_texture = depth_array(device, point_size, layers);
                (self.point_size, self.point_layers) = (point_size, layers);
                self.point_held.iter_mut().for_each(|h| *h = None);
            }
        }
        let uniforms = shadow_uniforms(views, (self.size, self.point_size), pcf_radius);
        queue.write_buffer(&self.uniforms, 0, bytemuck::bytes_of(&uniforms));
        let texel_bytes = SHADOW_FORMAT.block_copy_size(None).unwrap_or(4) as u64;
        for (view, casters) in views.iter().zip(casters) {
            let layer = view.layer as usize;
            let (binding, texture, edge, held) = match view.point {
                true => (
                    &self.point_views[layer],
                    &self.point_texture,
                    self.point_size,
                    &mut self.point_held[layer],
                ),
                false => (&self.views[layer], &self.texture, self.size, &mut self.held[layer]),
            };
            let content = layer_content(view, edge, casters.iter(ctx.draws), ctx.scene.assets_generation());
            if settings.shadows.keep_unchanged && *held == Some(content) {
                work.layers_kept += 1;
                continue;
            }
            *held = Some(content);
            work.layers_rendered += 1;
            work.draws_submitted += casters.counts().submitted;
            work.bytes_written += edge as u64 * edge as u64 * texel_bytes;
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
        (Some(maps), work)
    }
}

/// What one run of the shadow pass did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ShadowWork {
    /// Depth bytes written (every texel of every layer drawn).
    pub bytes_written: u64,
    /// Layers (a directional or spot map, a point light's face) drawn.
    pub layers_rendered: u32,
    /// Layers kept as the frame before drew them (the same view, the same casters).
    pub layers_kept: u32,
    /// Casters submitted into the layers drawn (a kept layer's casters are not drawn).
    pub draws_submitted: u32,
}

/// What a layer drawn for `view` on an `edge`-texel map holds: the view, and each
/// caster's mesh and world matrix (`generation`: the scene's assets, whose handles a
/// reload renumbers). Equal hashes, equal depths; in memory only, never stored.
fn layer_content<'a>(
    view: &ShadowView,
    edge: u32,
    casters: impl Iterator<Item = &'a DrawItem>,
    generation: u64,
) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    (edge, generation).hash(&mut h);
    bytemuck::bytes_of(&view.view_proj.to_cols_array()).hash(&mut h);
    for d in casters {
        d.mesh.0.hash(&mut h);
        bytemuck::bytes_of(&d.uniforms.model).hash(&mut h);
    }
    h.finish()
}
