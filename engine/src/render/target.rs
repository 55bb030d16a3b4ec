//! Offscreen colour targets, where a frame ends up ([`FrameOutput`]), and GPU → CPU readback
//! (headless rendering, screenshots).

use crate::error::{EngineError, Result};

pub struct OffscreenTarget {
    pub texture: wgpu::Texture,
    pub view: wgpu::TextureView,
    pub format: wgpu::TextureFormat,
    pub size: (u32, u32),
}

/// Where a frame ends up: a texture view of `format`, `size` pixels.
#[derive(Clone, Copy, Debug)]
pub struct FrameOutput<'a> {
    pub view: &'a wgpu::TextureView,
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
    texture_2d_viewed_as(device, label, size, format, usage, &[])
}

/// [`texture_2d`] that may also be viewed in `view_formats` (its format without sRGB).
pub fn texture_2d_viewed_as(
    device: &wgpu::Device,
    label: &str,
    size: (u32, u32),
    format: wgpu::TextureFormat,
    usage: wgpu::TextureUsages,
    view_formats: &[wgpu::TextureFormat],
) -> wgpu::Texture {
    texture_2d_with(device, label, size, format, usage, view_formats, 1)
}

/// A single-level 2D render target of `size` with `samples` samples per texel (only
/// drawn into and resolved).
pub fn multisampled_2d(
    device: &wgpu::Device,
    label: &str,
    size: (u32, u32),
    format: wgpu::TextureFormat,
    samples: u32,
) -> wgpu::Texture {
    texture_2d_with(
        device,
        label,
        size,
        format,
        wgpu::TextureUsages::RENDER_ATTACHMENT,
        &[],
        samples,
    )
}

fn texture_2d_with(
    device: &wgpu::Device,
    label: &str,
    size: (u32, u32),
    format: wgpu::TextureFormat,
    usage: wgpu::TextureUsages,
    view_formats: &[wgpu::TextureFormat],
    samples: u32,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width: size.0,
            height: size.1,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: samples,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats,
    })
}

impl OffscreenTarget {
    pub const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

    /// The same texels without sRGB encoding, for a UI drawn over the frame (egui blends
    /// in gamma space): [`OffscreenTarget::ui_view`].
    pub const UI_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

    pub fn new(device: &wgpu::Device, size: (u32, u32)) -> Self {
        let texture = texture_2d_viewed_as(
            device,
            "offscreen colour",
            size,
            Self::FORMAT,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            &[Self::UI_FORMAT],
        );
        let view = texture.create_view(&Default::default());
        OffscreenTarget {
            texture,
            view,
            format: Self::FORMAT,
            size,
        }
    }

    /// A view of the target in [`OffscreenTarget::UI_FORMAT`].
    pub fn ui_view(&self) -> wgpu::TextureView {
        self.texture.create_view(&wgpu::TextureViewDescriptor {
            format: Some(Self::UI_FORMAT),
            ..Default::default()
        })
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
    let format = texture.format();
    if !matches!(
        format,
        wgpu::TextureFormat::Rgba8Unorm
            | wgpu::TextureFormat::Rgba8UnormSrgb
            | wgpu::TextureFormat::Bgra8Unorm
            | wgpu::TextureFormat::Bgra8UnormSrgb
    ) {
        return Err(EngineError::Readback(format!("unsupported format {format:?}")));
    }
    let read = PendingRead::start(device, queue, texture, 0, 0, 4);
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| EngineError::Readback(e.to_string()))?;
    read.try_finish_rgba8()
        .unwrap_or_else(|| Err(EngineError::Readback("the map did not finish".into())))
}

/// Reads one layer and mip of a probe-format texture (`Rgba16Float`, `Rgba8Unorm`,
/// `Rg11b10Ufloat` or BC6H, e.g. a probe face) as linear RGBA, row by row from the top.
pub fn read_layer_linear(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
    layer: u32,
    mip: u32,
) -> Result<(u32, u32, Vec<[f32; 4]>)> {
    use crate::cube_file::TexelFormat;
    let format = TexelFormat::ALL
        .into_iter()
        .find(|f| f.wgpu() == texture.format())
        .ok_or_else(|| EngineError::Readback(format!("not a probe format: {:?}", texture.format())))?;
    let w = (texture.width() >> mip).max(1);
    let h = (texture.height() >> mip).max(1);
    let bytes = read_subresource(device, queue, texture, layer, mip, format.block_bytes() as u32)?;
    Ok((w, h, format.decode_image(&bytes, w)))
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

/// A multisampled colour attachment resolved into `resolve` at the pass's end; the
/// samples themselves are not kept (a tiled GPU resolves in tile memory and writes only
/// the resolved texels).
pub fn resolved_color_attachment<'a>(
    samples: &'a wgpu::TextureView,
    resolve: &'a wgpu::TextureView,
    load: wgpu::LoadOp<wgpu::Color>,
) -> wgpu::RenderPassColorAttachment<'a> {
    wgpu::RenderPassColorAttachment {
        view: samples,
        depth_slice: None,
        resolve_target: Some(resolve),
        ops: wgpu::Operations {
            load,
            store: wgpu::StoreOp::Discard,
        },
    }
}

/// A 2D view of layer `layer` of an array texture (a pass draws into one layer).
pub fn layer_view(texture: &wgpu::Texture, layer: u32, label: &str) -> wgpu::TextureView {
    texture.create_view(&wgpu::TextureViewDescriptor {
        label: Some(label),
        dimension: Some(wgpu::TextureViewDimension::D2),
        base_array_layer: layer,
        array_layer_count: Some(1),
        ..Default::default()
    })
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

/// Copies one layer and mip of `texture` (`block_bytes` a texel, or a block of a
/// compressed format) to the CPU and waits: rows (of blocks) padded to wgpu's copy
/// alignment on the GPU, tightly packed in the result.
pub fn read_subresource(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
    layer: u32,
    mip: u32,
    block_bytes: u32,
) -> Result<Vec<u8>> {
    let read = PendingRead::start(device, queue, texture, layer, mip, block_bytes);
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| EngineError::Readback(e.to_string()))?;
    read.try_finish()
        .unwrap_or_else(|| Err(EngineError::Readback("the map did not finish".into())))
}

/// A copy of a texture's subresource on its way to the CPU. Natively the caller waits
/// for it (`read_subresource`); in the browser the map finishes on the browser's event
/// loop, so the caller asks again on a later frame ([`PendingRead::try_finish`]).
pub struct PendingRead {
    buffer: wgpu::Buffer,
    /// The map's outcome, once the callback ran.
    mapped: std::sync::Arc<std::sync::Mutex<Option<std::result::Result<(), wgpu::BufferAsyncError>>>>,
    unpadded: u32,
    padded: u32,
    /// Rows of texels (of blocks, for a compressed format).
    rows: u32,
    size: (u32, u32),
    format: wgpu::TextureFormat,
}

impl PendingRead {
    /// Copies layer `layer`, mip `mip` of `texture` into a buffer and starts mapping it.
    pub fn start(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        texture: &wgpu::Texture,
        layer: u32,
        mip: u32,
        block_bytes: u32,
    ) -> PendingRead {
        let w = (texture.width() >> mip).max(1);
        let h = (texture.height() >> mip).max(1);
        // A compressed format copies whole blocks: the level's size rounded up to them.
        let (block_w, block_h) = texture.format().block_dimensions();
        let (blocks_across, rows) = (w.div_ceil(block_w), h.div_ceil(block_h));
        let unpadded = blocks_across * block_bytes;
        let padded = unpadded.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: padded as u64 * rows as u64,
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
                    rows_per_image: Some(rows),
                },
            },
            wgpu::Extent3d {
                width: blocks_across * block_w,
                height: rows * block_h,
                depth_or_array_layers: 1,
            },
        );
        queue.submit([encoder.finish()]);
        let mapped = std::sync::Arc::new(std::sync::Mutex::new(None));
        let done = mapped.clone();
        buffer.slice(..).map_async(wgpu::MapMode::Read, move |r| {
            if let Ok(mut slot) = done.lock() {
                *slot = Some(r);
            }
        });
        PendingRead {
            buffer,
            mapped,
            unpadded,
            padded,
            rows,
            size: (w, h),
            format: texture.format(),
        }
    }

    /// The texels, top row first, once the map has finished; None before.
    pub fn try_finish(&self) -> Option<Result<Vec<u8>>> {
        let outcome = self.mapped.lock().ok()?.take()?;
        Some(
            outcome
                .map_err(|e| EngineError::Readback(e.to_string()))
                .and_then(|()| {
                    let mut bytes = Vec::with_capacity((self.unpadded * self.rows) as usize);
                    {
                        let data = self
                            .buffer
                            .slice(..)
                            .get_mapped_range()
                            .map_err(|e| EngineError::Readback(e.to_string()))?;
                        for row in data.chunks(self.padded as usize).take(self.rows as usize) {
                            bytes.extend_from_slice(&row[..self.unpadded as usize]);
                        }
                    }
                    self.buffer.unmap();
                    Ok(bytes)
                }),
        )
    }

    /// [`PendingRead::try_finish`] for an RGBA8/BGRA8 colour texture, as an RGBA image.
    pub fn try_finish_rgba8(&self) -> Option<Result<image::RgbaImage>> {
        let bgra = matches!(
            self.format,
            wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb
        );
        let (w, h) = self.size;
        Some(self.try_finish()?.and_then(|mut pixels| {
            if bgra {
                for px in pixels.chunks_exact_mut(4) {
                    px.swap(0, 2);
                }
            }
            image::RgbaImage::from_raw(w, h, pixels).ok_or_else(|| EngineError::Readback("size mismatch".into()))
        }))
    }
}
