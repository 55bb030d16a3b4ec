//! Material textures on the GPU: a texture of the scene's assets uploaded with its full
//! mip chain (each level a 2x2 box filter, sRGB colour averaged in linear space), the
//! solid 1x1 stand-ins a material without a texture binds, and samplers made from the
//! asset's sampler description. Input: `TextureData` and `SamplerDesc`; output: wgpu
//! texture views and samplers, which `gpu_scene.rs` keeps per handle.

use crate::assets::{Filter, SamplerDesc, TextureData, Wrap};
use wgpu::util::DeviceExt;

fn srgb_to_linear(c: u8) -> f32 {
    let c = c as f32 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

fn linear_to_srgb(c: f32) -> u8 {
    let c = c.clamp(0.0, 1.0);
    let s = if c <= 0.0031308 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    };
    (s * 255.0 + 0.5) as u8
}

/// The full mip chain, level 0 first, each level a 2x2 box filter of the one above;
/// colour is averaged in linear space (averaging sRGB values darkens edges).
fn mip_chain(tex: &TextureData) -> Vec<u8> {
    let mut out = tex.rgba8.clone();
    let (mut w, mut h) = (tex.width as usize, tex.height as usize);
    let mut level = tex.rgba8.clone();
    let decode = |c: u8, ch: usize| {
        if tex.srgb && ch < 3 {
            srgb_to_linear(c)
        } else {
            c as f32 / 255.0
        }
    };
    let encode = |v: f32, ch: usize| {
        if tex.srgb && ch < 3 {
            linear_to_srgb(v)
        } else {
            (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
        }
    };
    while w > 1 || h > 1 {
        let (nw, nh) = ((w / 2).max(1), (h / 2).max(1));
        let mut next = vec![0u8; nw * nh * 4];
        for y in 0..nh {
            for x in 0..nw {
                for ch in 0..4 {
                    let mut sum = 0.0;
                    for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                        let sx = (x * 2 + dx).min(w - 1);
                        let sy = (y * 2 + dy).min(h - 1);
                        sum += decode(level[(sy * w + sx) * 4 + ch], ch);
                    }
                    next[(y * nw + x) * 4 + ch] = encode(sum * 0.25, ch);
                }
            }
        }
        out.extend_from_slice(&next);
        level = next;
        w = nw;
        h = nh;
    }
    out
}

pub(super) fn create_texture(device: &wgpu::Device, queue: &wgpu::Queue, tex: &TextureData) -> wgpu::TextureView {
    let mips = if tex.sampler.mipmap.is_some() {
        super::probes::atlas::full_chain(tex.width.max(tex.height))
    } else {
        1
    };
    let data = if mips > 1 { mip_chain(tex) } else { tex.rgba8.clone() };
    let texture = device.create_texture_with_data(
        queue,
        &wgpu::TextureDescriptor {
            label: Some(&tex.name),
            size: wgpu::Extent3d {
                width: tex.width,
                height: tex.height,
                depth_or_array_layers: 1,
            },
            mip_level_count: mips,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: if tex.srgb {
                wgpu::TextureFormat::Rgba8UnormSrgb
            } else {
                wgpu::TextureFormat::Rgba8Unorm
            },
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        },
        wgpu::util::TextureDataOrder::LayerMajor,
        &data,
    );
    texture.create_view(&wgpu::TextureViewDescriptor::default())
}

pub(super) fn solid_texture(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    name: &str,
    rgba: [u8; 4],
    srgb: bool,
) -> wgpu::TextureView {
    let tex = TextureData {
        name: name.into(),
        width: 1,
        height: 1,
        rgba8: rgba.to_vec(),
        srgb,
        sampler: SamplerDesc::GLTF_DEFAULT,
    };
    create_texture(device, queue, &tex)
}

pub(super) fn wgpu_sampler(device: &wgpu::Device, s: &SamplerDesc) -> wgpu::Sampler {
    let wrap = |w: Wrap| match w {
        Wrap::Repeat => wgpu::AddressMode::Repeat,
        Wrap::MirroredRepeat => wgpu::AddressMode::MirrorRepeat,
        Wrap::ClampToEdge => wgpu::AddressMode::ClampToEdge,
    };
    let filter = |f: Filter| match f {
        Filter::Nearest => wgpu::FilterMode::Nearest,
        Filter::Linear => wgpu::FilterMode::Linear,
    };
    device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("material sampler"),
        address_mode_u: wrap(s.wrap_u),
        address_mode_v: wrap(s.wrap_v),
        address_mode_w: wgpu::AddressMode::Repeat,
        mag_filter: filter(s.mag),
        min_filter: filter(s.min),
        mipmap_filter: match s.mipmap {
            Some(Filter::Linear) => wgpu::MipmapFilterMode::Linear,
            _ => wgpu::MipmapFilterMode::Nearest,
        },
        // Without mipmaps, glTF asks for the base level only.
        lod_max_clamp: if s.mipmap.is_some() { 32.0 } else { 0.0 },
        ..Default::default()
    })
}
