//! Offscreen colour targets and GPU → CPU readback (headless rendering, screenshots).

use crate::error::{EngineError, Result};

pub struct OffscreenTarget {
    pub texture: wgpu::Texture,
    pub view: wgpu::TextureView,
    pub format: wgpu::TextureFormat,
    pub size: (u32, u32),
}

/// A single-level 2D texture of `size` (render targets, depth buffers).
pub fn texture_2d(
    device: &wgpu::Device,
    label: &str,
    size: (u32, u32),
    format: wgpu::TextureFormat,
    usage: wgpu::TextureUsages,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width: size.0,
            height: size.1,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats: &[],
    })
}

impl OffscreenTarget {
    pub const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

    pub fn new(device: &wgpu::Device, size: (u32, u32)) -> Self {
        let texture = texture_2d(
            device,
            "offscreen colour",
            size,
            Self::FORMAT,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        );
        let view = texture.create_view(&Default::default());
        OffscreenTarget {
            texture,
            view,
            format: Self::FORMAT,
            size,
        }
    }

    pub fn read_rgba8(&self, device: &wgpu::Device, queue: &wgpu::Queue) -> Result<image::RgbaImage> {
        read_texture_rgba8(device, queue, &self.texture)
    }
}

/// Copies a 2D RGBA8/BGRA8 texture (with COPY_SRC) to the CPU, top row first, as RGBA.
pub fn read_texture_rgba8(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
) -> Result<image::RgbaImage> {
    let (w, h) = (texture.width(), texture.height());
    let format = texture.format();
    let bgra = matches!(
        format,
        wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb
    );
    if !bgra
        && !matches!(
            format,
            wgpu::TextureFormat::Rgba8Unorm | wgpu::TextureFormat::Rgba8UnormSrgb
        )
    {
        return Err(EngineError::Readback(format!("unsupported format {format:?}")));
    }
    let mut pixels = read_subresource(device, queue, texture, 0, 0, 4)?;
    if bgra {
        for px in pixels.chunks_exact_mut(4) {
            px.swap(0, 2);
        }
    }
    image::RgbaImage::from_raw(w, h, pixels).ok_or_else(|| EngineError::Readback("size mismatch".into()))
}

/// Reads one layer and mip of an `Rgba16Float` texture (e.g. a probe face) as linear RGBA,
/// row by row from the top.
pub fn read_layer_rgba16f(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
    layer: u32,
    mip: u32,
) -> Result<(u32, u32, Vec<[f32; 4]>)> {
    let (w, h, bytes) = read_layer_bytes(device, queue, texture, layer, mip)?;
    let texels = bytes
        .chunks_exact(8)
        .map(|px| {
            let c = |i: usize| half::f16::from_bits(u16::from_le_bytes([px[i], px[i + 1]])).to_f32();
            [c(0), c(2), c(4), c(6)]
        })
        .collect();
    Ok((w, h, texels))
}

/// A colour attachment that stores what the pass draws, starting from `load`.
pub fn color_attachment(
    view: &wgpu::TextureView,
    load: wgpu::LoadOp<wgpu::Color>,
) -> wgpu::RenderPassColorAttachment<'_> {
    wgpu::RenderPassColorAttachment {
        view,
        depth_slice: None,
        resolve_target: None,
        ops: wgpu::Operations {
            load,
            store: wgpu::StoreOp::Store,
        },
    }
}

/// Reads one layer of a `Depth32Float` texture (a shadow map) as depths.
pub fn read_depth_layer(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
    layer: u32,
) -> Result<(u32, u32, Vec<f32>)> {
    if texture.format() != wgpu::TextureFormat::Depth32Float {
        return Err(EngineError::Readback(format!(
            "expected Depth32Float, got {:?}",
            texture.format()
        )));
    }
    let bytes = read_subresource(device, queue, texture, layer, 0, 4)?;
    let depths = bytes
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect();
    Ok((texture.width(), texture.height(), depths))
}

/// Reads one layer and mip of an `Rgba16Float` texture as its raw bytes, tightly packed.
pub fn read_layer_bytes(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
    layer: u32,
    mip: u32,
) -> Result<(u32, u32, Vec<u8>)> {
    if texture.format() != wgpu::TextureFormat::Rgba16Float {
        return Err(EngineError::Readback(format!(
            "expected Rgba16Float, got {:?}",
            texture.format()
        )));
    }
    let w = (texture.width() >> mip).max(1);
    let h = (texture.height() >> mip).max(1);
    Ok((w, h, read_subresource(device, queue, texture, layer, mip, 8)?))
}

/// Copies one layer and mip of `texture` (`bytes_per_texel` wide) to the CPU and waits:
/// rows padded to wgpu's copy alignment on the GPU, tightly packed in the result.
fn read_subresource(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
    layer: u32,
    mip: u32,
    bytes_per_texel: u32,
) -> Result<Vec<u8>> {
    let w = (texture.width() >> mip).max(1);
    let h = (texture.height() >> mip).max(1);
    let unpadded = w * bytes_per_texel;
    let padded = unpadded.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let buffer = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback"),
        size: padded as u64 * h as u64,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("readback"),
    });
    encoder.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: mip,
            origin: wgpu::Origin3d { x: 0, y: 0, z: layer },
            aspect: wgpu::TextureAspect::All,
        },
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded),
                rows_per_image: Some(h),
            },
        },
        wgpu::Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: 1,
        },
    );
    queue.submit([encoder.finish()]);
    let slice = buffer.slice(..);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| EngineError::Readback(e.to_string()))?;
    rx.recv()
        .map_err(|e| EngineError::Readback(e.to_string()))?
        .map_err(|e| EngineError::Readback(e.to_string()))?;
    let mut bytes = Vec::with_capacity((unpadded * h) as usize);
    {
        let data = slice
            .get_mapped_range()
            .map_err(|e| EngineError::Readback(e.to_string()))?;
        for row in data.chunks(padded as usize).take(h as usize) {
            bytes.extend_from_slice(&row[..unpadded as usize]);
        }
    }
    buffer.unmap();
    Ok(bytes)
}
