//! GPU copies of the scene's assets and the per-draw data every scene-drawing pass uses.
//!
//! Meshes and textures are uploaded on first use and kept (textures through
//! `material_textures.rs`); material texture bind groups are cached by their texture set. Each frame, [`GpuScene::prepare`] writes one
//! [`DrawUniforms`] per mesh entity (its material, and the probes and lights that reach
//! it: `probes/reach.rs`) into a dynamic-offset buffer and returns the draw list, each draw with
//! its material's shader features. The bind group layouts here are shared by every pass that draws scene geometry:
//! group 0 frame/view, group 1 draw, group 2 material textures.

use super::bindings;
use super::material_textures::{create_texture, solid_texture, wgpu_sampler};
use super::probes::reach::{draw_probes, light_mask, ProbeChoice};
use super::uniforms::{DrawUniforms, FrameUniforms, GpuLight};
use super::variant::MaterialFeatures;
use crate::assets::{Assets, SamplerDesc, Vertex};
use crate::components::{
    DrawBounds, GlobalTransform, Hidden, Material, MaterialTextures, MeshHandle, Mobility, PinnedProbe,
    PlanarReflector, ShadowRole, TextureHandle,
};
use hecs::World;
use std::collections::HashMap;
use wgpu::util::DeviceExt;

pub const VERTEX_ATTRIBUTES: [wgpu::VertexAttribute; 5] =
    wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x2, 3 => Float32x4, 4 => Float32x4];

pub fn vertex_layout() -> wgpu::VertexBufferLayout<'static> {
    wgpu::VertexBufferLayout {
        array_stride: std::mem::size_of::<Vertex>() as u64,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &VERTEX_ATTRIBUTES,
    }
}

pub struct GpuMesh {
    pub vertices: wgpu::Buffer,
    pub indices: wgpu::Buffer,
    pub index_count: u32,
}

/// One draw: a mesh with its material textures and its slot in the draw buffer.
#[derive(Clone, Debug)]
pub struct DrawItem {
    pub entity: hecs::Entity,
    pub mesh: MeshHandle,
    pub textures: MaterialTextures,
    /// What the draw's shaders read of it (group 1).
    pub uniforms: DrawUniforms,
    /// Its uniforms' offset in the draw buffer, once uploaded.
    pub uniform_offset: u32,
    /// What its material needs of the scene shader (its pipeline variant, with the
    /// frame's features).
    pub material: MaterialFeatures,
    pub mobility: Mobility,
    pub shadow_role: ShadowRole,
    /// World bounds (culling against a reflector's plane).
    pub bounds: crate::assets::Aabb,
    /// The surface of a planar reflector.
    pub planar: bool,
}

/// The bind group layouts of scene-drawing passes.
pub struct SceneLayouts {
    pub frame: wgpu::BindGroupLayout,
    pub draw: wgpu::BindGroupLayout,
    pub material: wgpu::BindGroupLayout,
}

/// A view's per-frame uniforms (camera and lights) with its bind group. A pass that draws
/// the scene from another viewpoint owns another one. (Cloning copies the handles.)
#[derive(Clone)]
pub struct ViewBinding {
    pub buffer: wgpu::Buffer,
    pub bind_group: wgpu::BindGroup,
}

impl ViewBinding {
    pub fn new(device: &wgpu::Device, layouts: &SceneLayouts, label: &str) -> Self {
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: std::mem::size_of::<FrameUniforms>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(label),
            layout: &layouts.frame,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: buffer.as_entire_binding(),
            }],
        });
        ViewBinding { buffer, bind_group }
    }

    pub fn write(&self, queue: &wgpu::Queue, uniforms: &FrameUniforms) {
        queue.write_buffer(&self.buffer, 0, bytemuck::bytes_of(uniforms));
    }
}

pub struct GpuScene {
    pub layouts: SceneLayouts,
    meshes: HashMap<MeshHandle, GpuMesh>,
    /// Counts [`GpuScene::forget_assets`]: a handle names the same mesh while it stays.
    assets_generation: u64,
    textures: HashMap<TextureHandle, wgpu::TextureView>,
    texture_samplers: HashMap<TextureHandle, SamplerDesc>,
    samplers: HashMap<SamplerDesc, wgpu::Sampler>,
    materials: HashMap<MaterialTextures, wgpu::BindGroup>,
    white: wgpu::TextureView,
    flat_normal: wgpu::TextureView,
    draw_buffer: wgpu::Buffer,
    draw_bind_group: wgpu::BindGroup,
    draw_capacity: usize,
    draw_stride: u32,
    draw_staging: Vec<u8>,
}

fn texture_2d() -> wgpu::BindingType {
    bindings::texture(wgpu::TextureViewDimension::D2, true)
}

/// What culling knows of a draw before its uniforms are made.
#[derive(Clone, Copy, Debug)]
pub struct DrawCandidate {
    pub bounds: crate::assets::Aabb,
    pub shadow_role: ShadowRole,
    pub mobility: Mobility,
    /// The surface of a planar reflector.
    pub planar: bool,
}

/// The draws of the world's mesh entities (hidden ones excepted) that `needed` keeps
/// (given what culling knows of each: whether some view draws it), each
/// with its uniforms: its material, the probes `probes` gives it and the mask of
/// `lights` that reach it. Draws no view needs skip that work. CPU only:
/// [`GpuScene::upload`] sends them to the GPU, and the bake key (`render/probes/key.rs`) hashes
/// the same uniforms.
pub fn draw_list(
    world: &World,
    assets: &Assets,
    probes: ProbeChoice<'_>,
    lights: &[GpuLight],
    mut needed: impl FnMut(&DrawCandidate) -> bool,
) -> Vec<DrawItem> {
    let mut draws = Vec::new();
    for (entity, mesh, material, global, placed, mobility, pinned, role, planar) in world
        .query::<(
            hecs::Entity,
            &MeshHandle,
            &Material,
            &GlobalTransform,
            Option<&DrawBounds>,
            Option<&Mobility>,
            Option<&PinnedProbe>,
            Option<&ShadowRole>,
            Option<&PlanarReflector>,
        )>()
        // A hidden entity (a switchable in a state that removes it) is not drawn.
        .without::<&Hidden>()
        .iter()
    {
        let bounds = DrawBounds::world_of(placed, &assets.mesh(*mesh).bounds, &global.0);
        let mobility = mobility.copied().unwrap_or_default();
        let shadow_role = ShadowRole::of(mobility, role.copied());
        let candidate = DrawCandidate {
            bounds,
            shadow_role,
            mobility,
            planar: planar.is_some(),
        };
        if !needed(&candidate) {
            continue;
        }
        let mut reach = draw_probes(&bounds, pinned.map(|p| p.0), probes);
        reach.light_mask = light_mask(&bounds, lights);
        draws.push(DrawItem {
            entity,
            mesh: *mesh,
            textures: material.textures(),
            uniforms: DrawUniforms::new(&global.0, material, &reach),
            uniform_offset: 0,
            material: MaterialFeatures::of(material, planar.is_some(), reach.pinned_probe.is_some()),
            mobility,
            shadow_role,
            bounds,
            planar: planar.is_some(),
        });
    }
    draws
}

impl GpuScene {
    /// Which `Assets` the handles of the uploaded meshes number (see `forget_assets`).
    pub fn assets_generation(&self) -> u64 {
        self.assets_generation
    }

    /// Drops the uploaded meshes, textures and material bind groups: for a world rebuilt
    /// with new `Assets`, whose handles number other meshes and textures.
    pub fn forget_assets(&mut self) {
        self.assets_generation += 1;
        self.meshes.clear();
        self.textures.clear();
        self.texture_samplers.clear();
        self.materials.clear();
    }

    pub fn new(device: &wgpu::Device, queue: &wgpu::Queue) -> Self {
        // Compute too: the probe relight shades with the frame's and a draw's uniforms.
        let vs_fs = wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT | wgpu::ShaderStages::COMPUTE;
        let layouts = SceneLayouts {
            frame: device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("frame layout"),
                entries: &[bindings::entry(0, vs_fs, bindings::uniform::<FrameUniforms>(false))],
            }),
            draw: device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("draw layout"),
                entries: &[bindings::entry(0, vs_fs, bindings::uniform::<DrawUniforms>(true))],
            }),
            material: device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("material layout"),
                // Base colour, normal and emissive textures, each followed by its sampler.
                entries: &[0, 2, 4]
                    .map(|b| {
                        [
                            bindings::fragment(b, texture_2d()),
                            bindings::fragment(b + 1, bindings::FILTERING_SAMPLER),
                        ]
                    })
                    .concat(),
            }),
        };
        let draw_stride = super::bindings::dynamic_stride::<DrawUniforms>(device) as u32;
        let (draw_buffer, draw_bind_group) = Self::draw_storage(device, &layouts, draw_stride, 64);
        GpuScene {
            white: solid_texture(device, queue, "white", [255; 4], true),
            flat_normal: solid_texture(device, queue, "flat normal", [128, 128, 255, 255], false),
            layouts,
            meshes: HashMap::new(),
            assets_generation: 0,
            textures: HashMap::new(),
            texture_samplers: HashMap::new(),
            samplers: HashMap::new(),
            materials: HashMap::new(),
            draw_buffer,
            draw_bind_group,
            draw_capacity: 64,
            draw_stride,
            draw_staging: Vec::new(),
        }
    }

    fn draw_storage(
        device: &wgpu::Device,
        layouts: &SceneLayouts,
        stride: u32,
        capacity: usize,
    ) -> (wgpu::Buffer, wgpu::BindGroup) {
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("draw uniforms"),
            size: stride as u64 * capacity as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("draw uniforms"),
            layout: &layouts.draw,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: &buffer,
                    offset: 0,
                    size: wgpu::BufferSize::new(std::mem::size_of::<DrawUniforms>() as u64),
                }),
            }],
        });
        (buffer, bind_group)
    }

    fn upload_mesh(&mut self, device: &wgpu::Device, assets: &Assets, handle: MeshHandle) {
        if self.meshes.contains_key(&handle) {
            return;
        }
        let mesh = assets.mesh(handle);
        let vertices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(&mesh.name),
            contents: bytemuck::cast_slice(&mesh.vertices),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let indices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(&mesh.name),
            contents: bytemuck::cast_slice(&mesh.indices),
            usage: wgpu::BufferUsages::INDEX,
        });
        self.meshes.insert(
            handle,
            GpuMesh {
                vertices,
                indices,
                index_count: mesh.indices.len() as u32,
            },
        );
    }

    fn upload_texture(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, assets: &Assets, handle: TextureHandle) {
        if self.textures.contains_key(&handle) {
            return;
        }
        let tex = assets.texture(handle);
        self.textures.insert(handle, create_texture(device, queue, tex));
        self.texture_samplers.insert(handle, tex.sampler);
    }

    fn sampler_desc(&self, tex: Option<TextureHandle>) -> SamplerDesc {
        tex.and_then(|t| self.texture_samplers.get(&t).copied())
            .unwrap_or(SamplerDesc::GLTF_DEFAULT)
    }

    fn material_group(&mut self, device: &wgpu::Device, key: MaterialTextures) {
        if self.materials.contains_key(&key) {
            return;
        }
        // (texture, fallback when absent) in binding order; each followed by its sampler.
        let slots = [
            (key.base_color, &self.white),
            (key.normal, &self.flat_normal),
            (key.emissive, &self.white),
        ];
        let samplers: Vec<SamplerDesc> = slots.iter().map(|(t, _)| self.sampler_desc(*t)).collect();
        for desc in &samplers {
            self.samplers.entry(*desc).or_insert_with(|| wgpu_sampler(device, desc));
        }
        let mut entries = Vec::with_capacity(6);
        for (i, ((texture, fallback), sampler)) in slots.iter().zip(&samplers).enumerate() {
            let view = texture.map(|t| &self.textures[&t]).unwrap_or(fallback);
            entries.push(wgpu::BindGroupEntry {
                binding: 2 * i as u32,
                resource: wgpu::BindingResource::TextureView(view),
            });
            entries.push(wgpu::BindGroupEntry {
                binding: 2 * i as u32 + 1,
                resource: wgpu::BindingResource::Sampler(&self.samplers[sampler]),
            });
        }
        let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("material textures"),
            layout: &self.layouts.material,
            entries: &entries,
        });
        self.materials.insert(key, group);
    }

    /// Uploads the meshes, textures and material groups `draws` need (on first use) and
    /// writes their uniforms into the draw buffer, setting each draw's offset there.
    pub fn upload(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, assets: &Assets, draws: &mut [DrawItem]) {
        self.draw_staging.clear();
        let stride = self.draw_stride as usize;
        for draw in draws.iter_mut() {
            self.upload_mesh(device, assets, draw.mesh);
            let key = draw.textures;
            for t in [key.base_color, key.normal, key.emissive].into_iter().flatten() {
                self.upload_texture(device, queue, assets, t);
            }
            self.material_group(device, key);
            let offset = self.draw_staging.len();
            self.draw_staging.extend_from_slice(bytemuck::bytes_of(&draw.uniforms));
            self.draw_staging.resize(offset + stride, 0);
            draw.uniform_offset = offset as u32;
        }
        if draws.len() > self.draw_capacity {
            let capacity = draws.len().next_power_of_two();
            let (buffer, group) = Self::draw_storage(device, &self.layouts, self.draw_stride, capacity);
            self.draw_buffer = buffer;
            self.draw_bind_group = group;
            self.draw_capacity = capacity;
        }
        if !self.draw_staging.is_empty() {
            queue.write_buffer(&self.draw_buffer, 0, &self.draw_staging);
        }
    }

    pub fn mesh(&self, handle: MeshHandle) -> &GpuMesh {
        &self.meshes[&handle]
    }
    pub fn material_bind_group(&self, item: &DrawItem) -> &wgpu::BindGroup {
        &self.materials[&item.textures]
    }
    pub fn draw_bind_group(&self) -> &wgpu::BindGroup {
        &self.draw_bind_group
    }

    /// Records `draws`' geometry with only group 1 bound per item (depth-only passes,
    /// whose pipelines have no material group).
    pub fn record_draws_geometry<'a>(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        draws: impl Iterator<Item = &'a DrawItem>,
    ) {
        self.record(pass, draws, false);
    }

    /// Records `draws` with groups 1 and 2 bound per item; the caller has set the
    /// pipeline and group 0.
    pub fn record_draws<'a>(&self, pass: &mut wgpu::RenderPass<'_>, draws: impl Iterator<Item = &'a DrawItem>) {
        self.record(pass, draws, true);
    }

    fn record<'a>(&self, pass: &mut wgpu::RenderPass<'_>, draws: impl Iterator<Item = &'a DrawItem>, materials: bool) {
        for item in draws {
            let mesh = self.mesh(item.mesh);
            pass.set_bind_group(1, &self.draw_bind_group, &[item.uniform_offset]);
            if materials {
                pass.set_bind_group(2, self.material_bind_group(item), &[]);
            }
            pass.set_vertex_buffer(0, mesh.vertices.slice(..));
            pass.set_index_buffer(mesh.indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..mesh.index_count, 0, 0..1);
        }
    }
}
