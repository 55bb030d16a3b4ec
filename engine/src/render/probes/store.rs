//! Stores a filtered probe cube into the atlas in the atlas's texel format: a compute
//! dispatch per mip level packs the six faces of a 16-bit float scratch cube into a
//! buffer (`store.wgsl`), and a buffer-to-texture copy puts them into the
//! probe's slot. A copy, because WebGPU can sample `Rg11b10Ufloat` everywhere but render
//! to it only with an optional feature and write it from a shader never. A 16-bit atlas,
//! the scratch's own format, takes a plain texture copy; a BC6H atlas (`bake.format=bc6h`)
//! a read-back, a CPU encode and an upload ([`store_bc6h`]).
//!
//! Inputs: the scratch cube (every level filled; as many levels as the atlas's), the
//! atlas texture and slot. Output: every level of the slot's six layers.

use crate::cube_file::TexelFormat;
use crate::error::Result;
use crate::render::bindings;
use crate::shaders;
use wgpu::util::DeviceExt;

/// Texels per workgroup edge (`@workgroup_size(8, 8, 1)` in the shader).
const WORKGROUP: u32 = 8;

/// One level's place in the packing buffer (`StoreUniforms` in the shader).
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
struct StoreUniforms {
    size: u32,
    row_words: u32,
    level_offset_words: u32,
    _pad: u32,
}

/// Where a store writes: slot `slot` of an atlas cube array of `format`.
pub struct AtlasSlot<'a> {
    pub texture: &'a wgpu::Texture,
    pub format: TexelFormat,
    pub slot: u32,
}

pub struct ProbeStorePass {
    layout: wgpu::BindGroupLayout,
    /// One pipeline per atlas format: (format, pipeline).
    pipelines: Vec<(TexelFormat, wgpu::ComputePipeline)>,
    uniform_stride: u64,
}

/// Bytes of one padded row of `size` texels of `format` (a copy's rows are 256-byte
/// multiples).
fn padded_row_bytes(size: u32, format: TexelFormat) -> u64 {
    let row = format.row_bytes(size) as u64;
    row.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT as u64) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT as u64
}

impl ProbeStorePass {
    pub fn new(device: &wgpu::Device) -> Result<Self> {
        let module = shaders::create_module(device, "probes/store.wgsl")?;
        let compute = wgpu::ShaderStages::COMPUTE;
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("probe store layout"),
            entries: &[
                bindings::entry(0, compute, bindings::uniform::<StoreUniforms>(true)),
                bindings::entry(
                    1,
                    compute,
                    bindings::texture(wgpu::TextureViewDimension::D2Array, false),
                ),
                bindings::entry(
                    2,
                    compute,
                    wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Storage { read_only: false },
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                ),
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("probe store pipeline layout"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipelines = shaders::validated(device, "probes/store.wgsl", "pipeline", || {
            [
                (TexelFormat::Rgba8Unorm, "cs_store_rgba8unorm"),
                (TexelFormat::Rg11b10Ufloat, "cs_store_rg11b10ufloat"),
            ]
            .map(|(format, entry)| {
                let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some(entry),
                    layout: Some(&pipeline_layout),
                    module: &module,
                    entry_point: Some(entry),
                    compilation_options: Default::default(),
                    cache: None,
                });
                (format, pipeline)
            })
            .to_vec()
        })?;
        let uniform_stride = bindings::dynamic_stride::<StoreUniforms>(device);
        Ok(ProbeStorePass {
            layout,
            pipelines,
            uniform_stride,
        })
    }

    /// Records the packing of every level of `scratch` (a six-layer 16-bit float cube)
    /// into `target`.
    pub fn record(
        &self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        scratch: &wgpu::Texture,
        target: AtlasSlot<'_>,
    ) {
        let AtlasSlot {
            texture: atlas,
            format,
            slot,
        } = target;
        let levels = scratch.mip_level_count();
        let size = scratch.width();
        let level_size = |level: u32| (size >> level).max(1);
        let atlas_level = |level: u32| wgpu::TexelCopyTextureInfo {
            texture: atlas,
            mip_level: level,
            origin: wgpu::Origin3d {
                x: 0,
                y: 0,
                z: slot * 6,
            },
            aspect: wgpu::TextureAspect::All,
        };
        let faces = |level: u32| wgpu::Extent3d {
            width: level_size(level),
            height: level_size(level),
            depth_or_array_layers: 6,
        };
        if format.wgpu() == scratch.format() {
            // The scratch's own format: a plain copy.
            for level in 0..levels {
                encoder.copy_texture_to_texture(
                    wgpu::TexelCopyTextureInfo {
                        texture: scratch,
                        mip_level: level,
                        origin: wgpu::Origin3d::ZERO,
                        aspect: wgpu::TextureAspect::All,
                    },
                    atlas_level(level),
                    faces(level),
                );
            }
            return;
        }
        let pipeline = &self
            .pipelines
            .iter()
            .find(|(f, _)| *f == format)
            .expect("a pipeline per packed format")
            .1;
        // Each level's padded rows, back to back (offsets stay 256-byte multiples).
        let mut offsets = Vec::with_capacity(levels as usize);
        let mut total = 0u64;
        for level in 0..levels {
            offsets.push(total);
            total += padded_row_bytes(level_size(level), format) * level_size(level) as u64 * 6;
        }
        let packed = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("probe store buffer"),
            size: total,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let mut uniform_bytes = vec![0u8; (self.uniform_stride * levels as u64) as usize];
        for level in 0..levels {
            let uniforms = StoreUniforms {
                size: level_size(level),
                row_words: (padded_row_bytes(level_size(level), format) / 4) as u32,
                level_offset_words: (offsets[level as usize] / 4) as u32,
                _pad: 0,
            };
            let at = (self.uniform_stride * level as u64) as usize;
            uniform_bytes[at..at + std::mem::size_of::<StoreUniforms>()].copy_from_slice(bytemuck::bytes_of(&uniforms));
        }
        let uniforms = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("probe store uniforms"),
            contents: &uniform_bytes,
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let groups: Vec<wgpu::BindGroup> = (0..levels)
            .map(|level| {
                let view = scratch.create_view(&wgpu::TextureViewDescriptor {
                    label: Some("probe store source"),
                    dimension: Some(wgpu::TextureViewDimension::D2Array),
                    base_mip_level: level,
                    mip_level_count: Some(1),
                    base_array_layer: 0,
                    array_layer_count: Some(6),
                    ..Default::default()
                });
                device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("probe store level"),
                    layout: &self.layout,
                    entries: &[
                        wgpu::BindGroupEntry {
                            binding: 0,
                            resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                                buffer: &uniforms,
                                offset: 0,
                                size: wgpu::BufferSize::new(std::mem::size_of::<StoreUniforms>() as u64),
                            }),
                        },
                        wgpu::BindGroupEntry {
                            binding: 1,
                            resource: wgpu::BindingResource::TextureView(&view),
                        },
                        wgpu::BindGroupEntry {
                            binding: 2,
                            resource: packed.as_entire_binding(),
                        },
                    ],
                })
            })
            .collect();
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("probe store"),
                timestamp_writes: None,
            });
            pass.set_pipeline(pipeline);
            for (level, group) in groups.iter().enumerate() {
                pass.set_bind_group(0, group, &[(self.uniform_stride * level as u64) as u32]);
                let n = level_size(level as u32).div_ceil(WORKGROUP);
                pass.dispatch_workgroups(n, n, 6);
            }
        }
        for level in 0..levels {
            let s = level_size(level);
            encoder.copy_buffer_to_texture(
                wgpu::TexelCopyBufferInfo {
                    buffer: &packed,
                    layout: wgpu::TexelCopyBufferLayout {
                        offset: offsets[level as usize],
                        bytes_per_row: Some(padded_row_bytes(s, format) as u32),
                        rows_per_image: Some(s),
                    },
                },
                atlas_level(level),
                faces(level),
            );
        }
    }
}

/// Stores `scratch` (a six-layer 16-bit float cube, every level filled and finished on
/// the GPU) into a BC6H atlas slot: each level read back, each face encoded on the CPU
/// (Intel's ISPC encoder, its basic profile: the packed format's mean error, see the
/// `docs/probes.md`, "Probe formats"), then written into the slot. Blocks until the GPU is done;
/// native builds only (the encoder has no wasm32 kernels).
#[cfg(not(target_arch = "wasm32"))]
pub fn store_bc6h(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    scratch: &wgpu::Texture,
    target: AtlasSlot<'_>,
) -> Result<()> {
    let format = TexelFormat::Bc6hUfloat;
    for level in 0..scratch.mip_level_count() {
        let size = (scratch.width() >> level).max(1);
        let mut blocks = Vec::with_capacity(6 * format.image_bytes(size));
        for face in 0..6 {
            let texels = crate::render::target::read_subresource(device, queue, scratch, face, level, 8)?;
            blocks.extend(encode_bc6h(&texels, size));
        }
        let physical = size.div_ceil(4) * 4;
        queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: target.texture,
                mip_level: level,
                origin: wgpu::Origin3d {
                    x: 0,
                    y: 0,
                    z: target.slot * 6,
                },
                aspect: wgpu::TextureAspect::All,
            },
            &blocks,
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(format.row_bytes(size) as u32),
                rows_per_image: Some(size.div_ceil(4)),
            },
            wgpu::Extent3d {
                width: physical,
                height: physical,
                depth_or_array_layers: 6,
            },
        );
    }
    Ok(())
}

/// The browser build has no BC6H encoder: `ProbeFormats::supported` refuses BC6H there,
/// so no bake reaches this.
#[cfg(target_arch = "wasm32")]
pub fn store_bc6h(_: &wgpu::Device, _: &wgpu::Queue, _: &wgpu::Texture, _: AtlasSlot<'_>) -> Result<()> {
    Err(crate::error::EngineError::Device(
        "BC6H probes need a native build".into(),
    ))
}

/// BC6H blocks of a `size`-square image of `Rgba16Float` texels (`texels`, row by row):
/// a level under 4 texels wide is padded to a whole block by repeating its edge.
#[cfg(not(target_arch = "wasm32"))]
pub fn encode_bc6h(texels: &[u8], size: u32) -> Vec<u8> {
    use ctt_intel_texture_compressor::{bc6h, RgbaF16Surface};
    let padded = size.div_ceil(4) * 4;
    let data: Vec<u8> = if padded == size {
        texels.to_vec()
    } else {
        (0..padded * padded)
            .flat_map(|i| {
                let (x, y) = ((i % padded).min(size - 1), (i / padded).min(size - 1));
                let at = ((y * size + x) * 8) as usize;
                texels[at..at + 8].to_vec()
            })
            .collect()
    };
    let surface = RgbaF16Surface {
        data: &data,
        width: padded,
        height: padded,
        stride: padded * 8,
    };
    bc6h::compress_blocks(&bc6h::basic_settings(), &surface)
}
