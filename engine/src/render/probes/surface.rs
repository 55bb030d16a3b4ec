//! A probe's surface bake: what the static scene's surfaces are, seen from the bake point
//! C, per texel of the base level of its six faces, so the probe can be relit when a
//! light changes without drawing the scene again (`relight.rs`). The bake's surface
//! faces are drawn by the forward pass's `fs_surface` entry (`shaders/forward.wgsl`)
//! into four targets, together what `shade_surface` (`shaders/common/shading.wgsl`)
//! reads of a surface point: albedo and alpha, shading normal and metallic, emitted
//! radiance and roughness, the distance from C and the transmission. A texel that sees
//! no surface (an opening) keeps the clear value, distance 0, and is relit as the sky.
//!
//! The formats keep the relight within the scratch cube's own rounding of the forward
//! shading: 16-bit floats for colours and the normal, a 32-bit float for the distance (a
//! 16-bit one would move a wall 8 mm at 10 m, which point lights and the LC lookups
//! see). 32 bytes a texel, the most WebGPU lets one fragment write (its
//! `maxColorAttachmentBytesPerSample`).
//!
//! Inputs: the atlas's slot count and face size. Output: [`SurfaceAtlas`], four 2D array
//! textures of six layers a slot (base level only), written by the bake and read by the
//! relight.

use crate::cube_file::{CubeData, TexelFormat};

/// One target of the surface bake.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SurfaceTarget {
    /// Its name, and its bake file's middle extension (`<probe>.<name>.ktx2`).
    pub name: &'static str,
    pub format: TexelFormat,
}

/// The surface bake's targets, in `fs_surface`'s location order.
pub const SURFACE_TARGETS: [SurfaceTarget; 4] = [
    SurfaceTarget {
        name: "albedo_alpha",
        format: TexelFormat::Rgba16Float,
    },
    SurfaceTarget {
        name: "normal_metallic",
        format: TexelFormat::Rgba16Float,
    },
    SurfaceTarget {
        name: "emitted_roughness",
        format: TexelFormat::Rgba16Float,
    },
    SurfaceTarget {
        name: "distance_transmission",
        format: TexelFormat::Rg32Float,
    },
];

/// Bytes one texel of the surface bake takes on the GPU.
pub fn surface_texel_bytes() -> u32 {
    SURFACE_TARGETS.iter().map(|t| t.format.block_bytes() as u32).sum()
}

/// GPU bytes of one probe's surface bake at `size` texels a face edge.
pub fn surface_gpu_bytes(size: u32) -> usize {
    6 * (size as usize * size as usize) * surface_texel_bytes() as usize
}

/// The clear value of every surface target: distance 0 marks a texel that sees no
/// surface (the face cameras' near plane is further away than that).
pub const SURFACE_CLEAR: [f32; 4] = [0.0; 4];

/// The surface bakes of every atlas slot: one texture per target, layers `6 * slot +
/// face`, base level only.
pub struct SurfaceAtlas {
    pub textures: [wgpu::Texture; 4],
}

impl SurfaceAtlas {
    /// Room for `slots` probes of `size` texels a face edge.
    pub fn new(device: &wgpu::Device, size: u32, slots: u32) -> Self {
        SurfaceAtlas {
            textures: SURFACE_TARGETS.map(|t| {
                device.create_texture(&wgpu::TextureDescriptor {
                    label: Some(t.name),
                    size: wgpu::Extent3d {
                        width: size,
                        height: size,
                        depth_or_array_layers: 6 * slots.max(1),
                    },
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    format: t.format.wgpu(),
                    // COPY_*: bake files write and read them.
                    usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                        | wgpu::TextureUsages::TEXTURE_BINDING
                        | wgpu::TextureUsages::COPY_SRC
                        | wgpu::TextureUsages::COPY_DST,
                    view_formats: &[],
                })
            }),
        }
    }

    /// Face `face` of slot `slot` of each target, for the surface pass to draw into.
    pub fn face_views(&self, slot: u32, face: u32) -> [wgpu::TextureView; 4] {
        std::array::from_fn(|i| super::cube_io::face_view(&self.textures[i], slot, face, 0))
    }

    /// Copies slot `slot`'s surface bake, target by target, to the CPU (bake files).
    pub fn download(&self, gpu: &crate::gpu::Gpu, slot: u32) -> crate::error::Result<Vec<CubeData>> {
        self.textures
            .iter()
            .zip(SURFACE_TARGETS)
            .map(|(texture, t)| super::cube_io::download_cube(gpu, texture, t.format, slot))
            .collect()
    }

    /// Uploads a surface bake (as read from its files, in target order) into slot `slot`.
    pub fn upload(&self, gpu: &crate::gpu::Gpu, slot: u32, cubes: &[CubeData]) {
        for (texture, cube) in self.textures.iter().zip(cubes) {
            super::cube_io::upload_cube(gpu, texture, slot, cube);
        }
    }

    /// The six faces of slot `slot` of each target, for the relight to read.
    pub fn slot_views(&self, slot: u32) -> [wgpu::TextureView; 4] {
        std::array::from_fn(|i| {
            self.textures[i].create_view(&wgpu::TextureViewDescriptor {
                label: Some("probe surface faces"),
                dimension: Some(wgpu::TextureViewDimension::D2Array),
                base_array_layer: slot * 6,
                array_layer_count: Some(6),
                ..Default::default()
            })
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_texel_fits_what_webgpu_lets_one_fragment_write() {
        assert_eq!(surface_texel_bytes(), 32);
        assert!(surface_texel_bytes() <= wgpu::Limits::downlevel_defaults().max_color_attachment_bytes_per_sample);
    }
}
