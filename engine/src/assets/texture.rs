//! Decoded textures (RGBA8) with their sampler state, and the fallback texture that stands
//! in for a missing or corrupt image so a bad file is visible instead of fatal.

use crate::error::{EngineError, Result};
use std::path::Path;

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Wrap {
    #[default]
    Repeat,
    MirroredRepeat,
    ClampToEdge,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Filter {
    Nearest,
    #[default]
    Linear,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct SamplerDesc {
    pub wrap_u: Wrap,
    pub wrap_v: Wrap,
    pub mag: Filter,
    pub min: Filter,
    /// `None`: sample the base level only (glTF minFilter NEAREST/LINEAR).
    pub mipmap: Option<Filter>,
}

impl SamplerDesc {
    /// glTF's "undefined" sampler: repeat, implementation-chosen filtering (trilinear).
    pub const GLTF_DEFAULT: SamplerDesc = SamplerDesc {
        wrap_u: Wrap::Repeat,
        wrap_v: Wrap::Repeat,
        mag: Filter::Linear,
        min: Filter::Linear,
        mipmap: Some(Filter::Linear),
    };
}

#[derive(Clone, Debug)]
pub struct TextureData {
    pub name: String,
    pub width: u32,
    pub height: u32,
    /// Tightly packed RGBA8 rows, top row first.
    pub rgba8: Vec<u8>,
    /// Colour textures are sRGB-encoded; data textures (normal maps) are linear.
    pub srgb: bool,
    pub sampler: SamplerDesc,
}

/// Largest texture edge the engine accepts (the WebGPU default limit for 2D textures).
pub const MAX_TEXTURE_SIZE: u32 = 8192;

impl TextureData {
    pub fn from_image(name: String, image: image::DynamicImage, srgb: bool, sampler: SamplerDesc) -> Result<Self> {
        if image.width() == 0 || image.height() == 0 || image.width().max(image.height()) > MAX_TEXTURE_SIZE {
            return Err(EngineError::Texture {
                path: name.into(),
                message: format!(
                    "size {}x{} is outside 1..={MAX_TEXTURE_SIZE}",
                    image.width(),
                    image.height()
                ),
            });
        }
        let rgba = image.to_rgba8();
        Ok(TextureData {
            name,
            width: rgba.width(),
            height: rgba.height(),
            rgba8: rgba.into_raw(),
            srgb,
            sampler,
        })
    }

    /// Decodes an encoded image (PNG, JPEG); `what` names it in errors.
    pub fn decode(what: &str, bytes: &[u8], srgb: bool, sampler: SamplerDesc) -> Result<Self> {
        let image = image::load_from_memory(bytes).map_err(|e| EngineError::Texture {
            path: what.into(),
            message: e.to_string(),
        })?;
        Self::from_image(what.to_string(), image, srgb, sampler)
    }

    pub fn load(path: &Path, srgb: bool, sampler: SamplerDesc) -> Result<Self> {
        let bytes = crate::files::read_asset_file(path)?;
        Self::decode(&path.display().to_string(), &bytes, srgb, sampler)
    }

    /// Magenta/black checker: unmistakable on screen, never mistaken for real content.
    pub fn fallback(name: String) -> Self {
        let size = 8u32;
        let mut rgba8 = Vec::with_capacity((size * size * 4) as usize);
        for y in 0..size {
            for x in 0..size {
                let on = (x / 2 + y / 2) % 2 == 0;
                rgba8.extend_from_slice(if on { &[255, 0, 255, 255] } else { &[0, 0, 0, 255] });
            }
        }
        TextureData {
            name,
            width: size,
            height: size,
            rgba8,
            srgb: true,
            sampler: SamplerDesc {
                mag: Filter::Nearest,
                min: Filter::Nearest,
                mipmap: None,
                ..SamplerDesc::GLTF_DEFAULT
            },
        }
    }

    /// Loads `path`, or logs a warning naming the file and the problem and returns the
    /// fallback checker.
    pub fn load_or_fallback(path: &Path, srgb: bool, sampler: SamplerDesc) -> Self {
        match Self::load(path, srgb, sampler) {
            Ok(t) => t,
            Err(e) => {
                log::warn!("{e}; using the fallback texture");
                Self::fallback(path.display().to_string())
            }
        }
    }
}
