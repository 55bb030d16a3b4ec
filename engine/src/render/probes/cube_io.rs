//! Copies between the probes' cube arrays on the GPU and cubes on the CPU (`CubeData`,
//! what bake files hold), and the one-face views the bakes draw into. Cube `slot` of an
//! array is its layers `6 * slot..6 * slot + 6`. Used by the atlas (radiance,
//! transmittance) and the surface bake alike. Inputs: a texture and a slot; outputs:
//! texels read back, or written.

use crate::cube_file::{CubeData, TexelFormat};
use crate::error::Result;
use crate::gpu::Gpu;

/// A 2D view of one face and mip of slot `slot` of an atlas texture, for writing.
pub fn face_view(texture: &wgpu::Texture, slot: u32, face: u32, mip: u32) -> wgpu::TextureView {
    texture.create_view(&wgpu::TextureViewDescriptor {
        label: Some("probe face"),
        dimension: Some(wgpu::TextureViewDimension::D2),
        base_array_layer: slot * 6 + face,
        array_layer_count: Some(1),
        base_mip_level: mip,
        mip_level_count: Some(1),
        ..Default::default()
    })
}

/// Copies cube `slot` (layers `6 * slot..`, all mips) of `texture`, texels of `format`,
/// to the CPU.
pub fn download_cube(gpu: &Gpu, texture: &wgpu::Texture, format: TexelFormat, slot: u32) -> Result<CubeData> {
    let mut levels = Vec::with_capacity(texture.mip_level_count() as usize);
    for mip in 0..texture.mip_level_count() {
        let mut level = Vec::new();
        for face in 0..6 {
            let bytes = crate::render::target::read_subresource(
                &gpu.device,
                &gpu.queue,
                texture,
                slot * 6 + face,
                mip,
                format.block_bytes() as u32,
            )?;
            level.extend_from_slice(&bytes);
        }
        levels.push(level);
    }
    Ok(CubeData {
        size: texture.width(),
        format,
        levels,
    })
}

/// Uploads `cube` (in `texture`'s format) into cube `slot` of `texture`.
pub fn upload_cube(gpu: &Gpu, texture: &wgpu::Texture, slot: u32, cube: &CubeData) {
    let format = cube.format;
    for (mip, level) in cube.levels.iter().enumerate() {
        let s = cube.level_size(mip);
        // Whole blocks for a compressed format: the level rounded up to them.
        let physical = s.div_ceil(format.block_edge()) * format.block_edge();
        gpu.queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture,
                mip_level: mip as u32,
                origin: wgpu::Origin3d {
                    x: 0,
                    y: 0,
                    z: slot * 6,
                },
                aspect: wgpu::TextureAspect::All,
            },
            level,
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(format.row_bytes(s) as u32),
                rows_per_image: Some(s.div_ceil(format.block_edge())),
            },
            wgpu::Extent3d {
                width: physical,
                height: physical,
                depth_or_array_layers: 6,
            },
        );
    }
}
