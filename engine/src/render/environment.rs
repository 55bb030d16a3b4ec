//! The environment bind group (group 3) of scene-drawing passes: the probe atlas (radiance
//! and transmittance cube arrays, probe list), the shadow maps (depth array, comparison
//! sampler, light matrices) and the planar reflection (target, uniforms). Rebuilt only
//! when one of them reallocates its textures. Bakes bind [`Environment::empty`] (no
//! probes, shadow maps or planar reflection) and the planar pass a group without its own
//! target, so no pass samples what it is writing.

use super::bindings::{fragment, texture, uniform, COMPARISON_SAMPLER, FILTERING_SAMPLER};
use super::planar_reflection::PlanarReflectionPass;
use super::probes::{cube_array, ProbeAtlas};
use super::shadow_map::{ShadowMapPass, SHADOW_FORMAT};
use super::uniforms::{PlanarUniforms, ProbeUniforms, ShadowUniforms, MAX_SHADOW_MAPS};

pub struct Environment {
    pub layout: wgpu::BindGroupLayout,
    empty: wgpu::BindGroup,
    /// Shadow-map stand-ins for bakes: depth array, comparison sampler, zeroed uniforms.
    stand_in: (wgpu::Texture, wgpu::Sampler, wgpu::Buffer),
    /// Planar stand-ins: a 1x1 texture and zeroed uniforms (no planar reflection).
    planar_stand_in: (wgpu::Texture, wgpu::Buffer),
    /// (atlas, shadow maps, planar target) generations → the full group, and the group
    /// for the planar pass itself.
    current: Option<((u64, u64, u64), wgpu::BindGroup, wgpu::BindGroup)>,
}

/// The resources one environment bind group points at.
struct Resources<'a> {
    probe_uniforms: &'a wgpu::Buffer,
    radiance: &'a wgpu::Texture,
    transmittance: &'a wgpu::Texture,
    probe_sampler: &'a wgpu::Sampler,
    shadow_maps: &'a wgpu::Texture,
    shadow_sampler: &'a wgpu::Sampler,
    shadow_uniforms: &'a wgpu::Buffer,
    planar: &'a wgpu::Texture,
    planar_uniforms: &'a wgpu::Buffer,
}

impl Environment {
    pub fn new(device: &wgpu::Device) -> Self {
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("environment layout"),
            entries: &[
                fragment(0, uniform::<ProbeUniforms>(false)),
                fragment(1, texture(wgpu::TextureViewDimension::CubeArray, true)),
                fragment(2, FILTERING_SAMPLER),
                fragment(3, texture(wgpu::TextureViewDimension::CubeArray, true)),
                fragment(
                    4,
                    wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Depth,
                        view_dimension: wgpu::TextureViewDimension::D2Array,
                        multisampled: false,
                    },
                ),
                fragment(5, COMPARISON_SAMPLER),
                fragment(6, uniform::<ShadowUniforms>(false)),
                fragment(7, texture(wgpu::TextureViewDimension::D2, true)),
                fragment(8, uniform::<PlanarUniforms>(false)),
            ],
        });
        // Stand-ins for bakes: zeroed uniforms (no probes), 1x1 textures.
        let zeroed = |label, size: usize| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: size as u64,
                usage: wgpu::BufferUsages::UNIFORM,
                mapped_at_creation: false,
            })
        };
        let no_probes = zeroed("no probes", std::mem::size_of::<ProbeUniforms>());
        let no_shadows = zeroed("no shadow maps", std::mem::size_of::<ShadowUniforms>());
        let no_planar = zeroed("no planar reflection", std::mem::size_of::<PlanarUniforms>());
        let planar_texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("no planar reflection"),
            size: wgpu::Extent3d {
                width: 1,
                height: 1,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba16Float,
            usage: wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        let cube = cube_array(device, "no probes", 1, 1, 1, crate::cube_file::TexelFormat::Rgba16Float);
        let depth = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("no shadow maps"),
            size: wgpu::Extent3d {
                width: 1,
                height: 1,
                depth_or_array_layers: MAX_SHADOW_MAPS as u32,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: SHADOW_FORMAT,
            usage: wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("stand-in sampler"),
            ..Default::default()
        });
        let compare = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("stand-in comparison sampler"),
            compare: Some(wgpu::CompareFunction::LessEqual),
            ..Default::default()
        });
        let empty = Self::make(
            device,
            &layout,
            Resources {
                probe_uniforms: &no_probes,
                radiance: &cube,
                transmittance: &cube,
                probe_sampler: &sampler,
                shadow_maps: &depth,
                shadow_sampler: &compare,
                shadow_uniforms: &no_shadows,
                planar: &planar_texture,
                planar_uniforms: &no_planar,
            },
            "no environment",
        );
        Environment {
            layout,
            empty,
            stand_in: (depth, compare, no_shadows),
            planar_stand_in: (planar_texture, no_planar),
            current: None,
        }
    }

    fn make(device: &wgpu::Device, layout: &wgpu::BindGroupLayout, r: Resources<'_>, label: &str) -> wgpu::BindGroup {
        let cube_view = |t: &wgpu::Texture| {
            t.create_view(&wgpu::TextureViewDescriptor {
                label: Some(label),
                dimension: Some(wgpu::TextureViewDimension::CubeArray),
                ..Default::default()
            })
        };
        let (radiance, transmittance) = (cube_view(r.radiance), cube_view(r.transmittance));
        let shadows = r.shadow_maps.create_view(&wgpu::TextureViewDescriptor {
            label: Some(label),
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            ..Default::default()
        });
        let planar = r.planar.create_view(&Default::default());
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(label),
            layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: r.probe_uniforms.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&radiance),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::Sampler(r.probe_sampler),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: wgpu::BindingResource::TextureView(&transmittance),
                },
                wgpu::BindGroupEntry {
                    binding: 4,
                    resource: wgpu::BindingResource::TextureView(&shadows),
                },
                wgpu::BindGroupEntry {
                    binding: 5,
                    resource: wgpu::BindingResource::Sampler(r.shadow_sampler),
                },
                wgpu::BindGroupEntry {
                    binding: 6,
                    resource: r.shadow_uniforms.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 7,
                    resource: wgpu::BindingResource::TextureView(&planar),
                },
                wgpu::BindGroupEntry {
                    binding: 8,
                    resource: r.planar_uniforms.as_entire_binding(),
                },
            ],
        })
    }

    /// The groups over the current probe atlas, shadow maps and planar reflection: the
    /// full one (forward pass) and one without the planar target (the planar pass).
    pub fn bind_groups(
        &mut self,
        device: &wgpu::Device,
        atlas: &ProbeAtlas,
        shadows: &ShadowMapPass,
        planar: &PlanarReflectionPass,
    ) -> (&wgpu::BindGroup, &wgpu::BindGroup) {
        let key = (atlas.generation, shadows.generation, planar.generation);
        if self.current.as_ref().is_none_or(|(k, _, _)| *k != key) {
            let resources = |planar_texture, planar_uniforms| Resources {
                probe_uniforms: &atlas.uniforms,
                radiance: &atlas.radiance,
                transmittance: &atlas.transmittance,
                probe_sampler: &atlas.sampler,
                shadow_maps: &shadows.texture,
                shadow_sampler: &shadows.sampler,
                shadow_uniforms: &shadows.uniforms,
                planar: planar_texture,
                planar_uniforms,
            };
            let full = Self::make(
                device,
                &self.layout,
                resources(planar.texture(), &planar.uniforms),
                "environment",
            );
            let without_planar = Self::make(
                device,
                &self.layout,
                resources(&self.planar_stand_in.0, &self.planar_stand_in.1),
                "environment without planar",
            );
            self.current = Some((key, full, without_planar));
        }
        let (_, full, without_planar) = self.current.as_ref().expect("just built");
        (full, without_planar)
    }

    /// The atlas's textures with `probe_uniforms` (the probe being baked) and no shadow
    /// maps: for the radiance pass of a bake, which reads the probe's transmittance
    /// while it writes a separate cube.
    pub fn bake_bind_group(
        &self,
        device: &wgpu::Device,
        atlas: &ProbeAtlas,
        probe_uniforms: &wgpu::Buffer,
    ) -> wgpu::BindGroup {
        Self::make(
            device,
            &self.layout,
            Resources {
                probe_uniforms,
                radiance: &atlas.radiance,
                transmittance: &atlas.transmittance,
                probe_sampler: &atlas.sampler,
                shadow_maps: &self.stand_in.0,
                shadow_sampler: &self.stand_in.1,
                shadow_uniforms: &self.stand_in.2,
                planar: &self.planar_stand_in.0,
                planar_uniforms: &self.planar_stand_in.1,
            },
            "bake environment",
        )
    }

    /// No probes, no shadow maps: for bakes.
    pub fn empty(&self) -> &wgpu::BindGroup {
        &self.empty
    }
}
