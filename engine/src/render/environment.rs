//! The environment bind group (group 3) of scene-drawing passes, built from what the
//! passes before them hand over: the probe atlas ([`ProbeBindings`]: radiance and
//! transmittance cube arrays, probe list), the shadow pass's [`ShadowMaps`] (depth arrays of
//! the directional and spot maps and of the point lights' cube faces, comparison sampler,
//! light matrices) and the planar pass's [`PlanarView`] (target,
//! uniforms). What a frame does not draw is bound as a stand-in (1x1 textures, zeroed
//! uniforms), so a feature that is off binds nothing of its pass. A group is rebuilt only
//! when what it is built from changes: the handed-over resources themselves are the key
//! (wgpu compares resources by identity), so no pass keeps a counter for another.
//! Bakes bind [`Environment::empty`] (no probes, shadow maps or planar reflection) and the
//! planar pass a group without its own target, so no pass samples what it is writing.

use super::bindings::{entry, texture, uniform, COMPARISON_SAMPLER, FILTERING_SAMPLER};
use super::probes::atlas::{cube_array, ProbeBindings};
use super::shadow_map::{ShadowMaps, SHADOW_FORMAT};
use super::uniforms::{PlanarUniforms, ProbeUniforms, ShadowUniforms, MAX_SHADOW_MAPS, POINT_SHADOW_LAYERS};

/// What the planar pass hands over to the forward pass: handles to the planar target
/// and its uniforms (how a fragment finds its texel in its reflector's layer).
#[derive(Clone, PartialEq)]
pub struct PlanarView {
    pub color: wgpu::Texture,
    pub uniforms: wgpu::Buffer,
}

/// What one environment bind group is built from: each part as its producer handed it
/// over, `None` where the frame does not draw it.
#[derive(Clone, PartialEq)]
pub struct EnvironmentInputs {
    pub probes: ProbeBindings,
    pub shadow_maps: Option<ShadowMaps>,
    pub planar: Option<PlanarView>,
}

/// What is bound in place of the parts a frame does not draw.
struct StandIns {
    /// A 1x1 depth array, a comparison sampler, zeroed uniforms.
    no_shadow_maps: ShadowMaps,
    /// A 1x1 texture, zeroed uniforms.
    no_planar: PlanarView,
}

pub struct Environment {
    pub layout: wgpu::BindGroupLayout,
    empty: wgpu::BindGroup,
    stand_ins: StandIns,
    /// The last group built without and with a planar view (the planar pass's and the
    /// forward pass's), with what each was built from.
    cached: [Option<(EnvironmentInputs, wgpu::BindGroup)>; 2],
}

impl Environment {
    pub fn new(device: &wgpu::Device) -> Self {
        // Compute too: the probe relight shades with the environment.
        let fragment = |binding, ty| entry(binding, wgpu::ShaderStages::FRAGMENT | wgpu::ShaderStages::COMPUTE, ty);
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
                fragment(7, texture(wgpu::TextureViewDimension::D2Array, true)),
                fragment(8, uniform::<PlanarUniforms>(false)),
                fragment(
                    9,
                    wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Depth,
                        view_dimension: wgpu::TextureViewDimension::D2Array,
                        multisampled: false,
                    },
                ),
            ],
        });
        // Stand-ins: zeroed uniforms (no probes, no maps, no reflection), 1x1 textures.
        let zeroed = |label, size: usize| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: size as u64,
                usage: wgpu::BufferUsages::UNIFORM,
                mapped_at_creation: false,
            })
        };
        let texture_1x1 = |label, layers, format| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d {
                    width: 1,
                    height: 1,
                    depth_or_array_layers: layers,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage: wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            })
        };
        let cube = cube_array(device, "no probes", 1, 1, 1, crate::cube_file::TexelFormat::Rgba16Float);
        let no_probes = ProbeBindings {
            uniforms: zeroed("no probes", std::mem::size_of::<ProbeUniforms>()),
            radiance: cube.clone(),
            transmittance: cube,
            sampler: device.create_sampler(&wgpu::SamplerDescriptor {
                label: Some("stand-in sampler"),
                ..Default::default()
            }),
        };
        let no_shadow_maps = ShadowMaps {
            depth: texture_1x1("no shadow maps", MAX_SHADOW_MAPS as u32, SHADOW_FORMAT),
            point_depth: texture_1x1("no point shadow maps", POINT_SHADOW_LAYERS as u32, SHADOW_FORMAT),
            sampler: device.create_sampler(&wgpu::SamplerDescriptor {
                label: Some("stand-in comparison sampler"),
                compare: Some(wgpu::CompareFunction::LessEqual),
                ..Default::default()
            }),
            uniforms: zeroed("no shadow maps", std::mem::size_of::<ShadowUniforms>()),
        };
        let no_planar = PlanarView {
            color: texture_1x1("no planar reflection", 1, wgpu::TextureFormat::Rgba16Float),
            uniforms: zeroed("no planar reflection", std::mem::size_of::<PlanarUniforms>()),
        };
        let stand_ins = StandIns {
            no_shadow_maps,
            no_planar,
        };
        let no_environment = EnvironmentInputs {
            probes: no_probes,
            shadow_maps: None,
            planar: None,
        };
        Environment {
            empty: build(device, &layout, &stand_ins, &no_environment, "no environment"),
            layout,
            stand_ins,
            cached: [None, None],
        }
    }

    /// A group over `inputs`, stand-ins where they have none, built anew: for bakes,
    /// which bind the atlas with the probe being baked (once a bake step, not a frame).
    pub fn make(&self, device: &wgpu::Device, inputs: &EnvironmentInputs, label: &str) -> wgpu::BindGroup {
        build(device, &self.layout, &self.stand_ins, inputs, label)
    }

    /// The group over `inputs`: the one built last for the same kind of pass (with or
    /// without a planar view) when it was built from the same resources, else a new one.
    pub fn bind_group(&mut self, device: &wgpu::Device, inputs: EnvironmentInputs) -> &wgpu::BindGroup {
        let slot = usize::from(inputs.planar.is_some());
        if self.cached[slot]
            .as_ref()
            .is_none_or(|(built_from, _)| *built_from != inputs)
        {
            let label = ["environment without planar", "environment"][slot];
            let group = self.make(device, &inputs, label);
            self.cached[slot] = Some((inputs, group));
        }
        &self.cached[slot].as_ref().expect("just built").1
    }

    /// No probes, no shadow maps: for bakes.
    pub fn empty(&self) -> &wgpu::BindGroup {
        &self.empty
    }
}

/// The group over `inputs` in `layout`, with `stand_ins` for what they leave out.
fn build(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    stand_ins: &StandIns,
    inputs: &EnvironmentInputs,
    label: &str,
) -> wgpu::BindGroup {
    let probes = &inputs.probes;
    let shadow_maps = inputs.shadow_maps.as_ref().unwrap_or(&stand_ins.no_shadow_maps);
    let planar = inputs.planar.as_ref().unwrap_or(&stand_ins.no_planar);
    let cube_view = |t: &wgpu::Texture| {
        t.create_view(&wgpu::TextureViewDescriptor {
            label: Some(label),
            dimension: Some(wgpu::TextureViewDimension::CubeArray),
            ..Default::default()
        })
    };
    let (radiance, transmittance) = (cube_view(&probes.radiance), cube_view(&probes.transmittance));
    let array_view = |t: &wgpu::Texture| {
        t.create_view(&wgpu::TextureViewDescriptor {
            label: Some(label),
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            ..Default::default()
        })
    };
    let (depth, point_depth) = (array_view(&shadow_maps.depth), array_view(&shadow_maps.point_depth));
    let planar_color = array_view(&planar.color);
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(label),
        layout,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: probes.uniforms.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: wgpu::BindingResource::TextureView(&radiance),
            },
            wgpu::BindGroupEntry {
                binding: 2,
                resource: wgpu::BindingResource::Sampler(&probes.sampler),
            },
            wgpu::BindGroupEntry {
                binding: 3,
                resource: wgpu::BindingResource::TextureView(&transmittance),
            },
            wgpu::BindGroupEntry {
                binding: 4,
                resource: wgpu::BindingResource::TextureView(&depth),
            },
            wgpu::BindGroupEntry {
                binding: 5,
                resource: wgpu::BindingResource::Sampler(&shadow_maps.sampler),
            },
            wgpu::BindGroupEntry {
                binding: 6,
                resource: shadow_maps.uniforms.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 7,
                resource: wgpu::BindingResource::TextureView(&planar_color),
            },
            wgpu::BindGroupEntry {
                binding: 8,
                resource: planar.uniforms.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 9,
                resource: wgpu::BindingResource::TextureView(&point_depth),
            },
        ],
    })
}
