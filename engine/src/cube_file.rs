//! The file format of a baked probe cube: KTX2 (six faces, every mip) in one of the
//! atlas's texel formats, each level Zstandard-compressed (the KTX2 standard's
//! supercompression scheme 2; uncompressed files, as written before, still read), with
//! the hash of what the bake saw in its key/value data. A
//! pure codec: bytes in, texels and hash out, and back. The writer is ours (the `ktx2`
//! crate writes no files), with the data format descriptor the crate generates; the
//! reader is the `ktx2` crate plus the checks a bake needs (format, size, faces, levels,
//! byte lengths, hash).

use crate::error::{EngineError, Result};
use std::path::Path;

/// KTX2 key under which the content hash is stored (hex).
pub const HASH_KEY: &str = "lcengine.bakeHash";

const KTX2_IDENTIFIER: [u8; 12] = [0xAB, 0x4B, 0x54, 0x58, 0x20, 0x32, 0x30, 0xBB, 0x0D, 0x0A, 0x1A, 0x0A];

/// The texel formats a probe cube is stored in, on the GPU and in its file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TexelFormat {
    /// Four 16-bit floats (radiance and transmittance before packing; the bake's seen
    /// distances).
    Rgba16Float,
    /// Four 8-bit unorms: transmittance (tint RGB, scalar A), values in [0, 1].
    Rgba8Unorm,
    /// Three unsigned small floats in 32 bits (11, 11, 10 bits: 5-bit exponents, 6/6/5-bit
    /// mantissas): radiance, which has no alpha and no negative values.
    Rg11b10Ufloat,
    /// BC6H, unsigned: 4x4 texels of RGB half floats in 16 bytes (1 byte a texel),
    /// radiance on adapters that sample BC formats (encoded on the CPU after a bake).
    Bc6hUfloat,
    /// Two 32-bit floats: the surface bake's distance from the bake point and
    /// transmission (`render/probes/surface.rs`).
    Rg32Float,
}

impl TexelFormat {
    /// Texels along an edge of the format's block (1 where a texel is its own block).
    pub const fn block_edge(self) -> u32 {
        match self {
            TexelFormat::Bc6hUfloat => 4,
            _ => 1,
        }
    }

    /// Bytes of one block (of one texel, for the uncompressed formats).
    pub const fn block_bytes(self) -> usize {
        match self {
            TexelFormat::Rgba16Float | TexelFormat::Rg32Float => 8,
            TexelFormat::Rgba8Unorm | TexelFormat::Rg11b10Ufloat => 4,
            TexelFormat::Bc6hUfloat => 16,
        }
    }

    /// Bytes of one row of blocks across `width` texels.
    pub const fn row_bytes(self, width: u32) -> usize {
        width.div_ceil(self.block_edge()) as usize * self.block_bytes()
    }

    /// Bytes of a `size`-square image.
    pub const fn image_bytes(self, size: u32) -> usize {
        self.row_bytes(size) * size.div_ceil(self.block_edge()) as usize
    }

    /// Bits a texel takes, on average (what a lookup's footprint costs).
    pub const fn bits_per_texel(self) -> usize {
        let edge = self.block_edge() as usize;
        8 * self.block_bytes() / (edge * edge)
    }

    pub const fn wgpu(self) -> wgpu::TextureFormat {
        match self {
            TexelFormat::Rgba16Float => wgpu::TextureFormat::Rgba16Float,
            TexelFormat::Rgba8Unorm => wgpu::TextureFormat::Rgba8Unorm,
            TexelFormat::Rg11b10Ufloat => wgpu::TextureFormat::Rg11b10Ufloat,
            TexelFormat::Bc6hUfloat => wgpu::TextureFormat::Bc6hRgbUfloat,
            TexelFormat::Rg32Float => wgpu::TextureFormat::Rg32Float,
        }
    }

    /// The format's `vkFormat`, as the ktx2 crate names it.
    fn ktx2(self) -> ktx2::Format {
        match self {
            TexelFormat::Rgba16Float => ktx2::Format::R16G16B16A16_SFLOAT,
            TexelFormat::Rgba8Unorm => ktx2::Format::R8G8B8A8_UNORM,
            TexelFormat::Rg11b10Ufloat => ktx2::Format::B10G11R11_UFLOAT_PACK32,
            TexelFormat::Bc6hUfloat => ktx2::Format::BC6H_UFLOAT_BLOCK,
            TexelFormat::Rg32Float => ktx2::Format::R32G32_SFLOAT,
        }
    }

    /// A `size`-square image's bytes as linear RGBA texels, row by row (alpha 1 where the
    /// format has none); BC6H blocks through bcdec.
    pub fn decode_image(self, bytes: &[u8], size: u32) -> Vec<[f32; 4]> {
        if self != TexelFormat::Bc6hUfloat {
            return bytes.chunks_exact(self.block_bytes()).map(|t| self.decode(t)).collect();
        }
        let blocks_across = size.div_ceil(4);
        let mut out = vec![[0.0, 0.0, 0.0, 1.0]; (size * size) as usize];
        for (b, block) in bytes.chunks_exact(16).enumerate() {
            let (bx, by) = (b as u32 % blocks_across, b as u32 / blocks_across);
            let mut rgb = [0f32; 48];
            bcdec_rs::bc6h_float(block, &mut rgb, 12, false);
            for i in 0..16u32 {
                let (x, y) = (bx * 4 + i % 4, by * 4 + i / 4);
                if x < size && y < size {
                    let t = &rgb[i as usize * 3..][..3];
                    out[(y * size + x) as usize] = [t[0], t[1], t[2], 1.0];
                }
            }
        }
        out
    }

    /// One texel's bytes as linear RGBA (alpha 1 where the format has none). A BC6H
    /// texel has no bytes of its own: there `texel` is a whole 16-byte block and the
    /// result its first texel (`decode_image` decodes whole images).
    pub fn decode(self, texel: &[u8]) -> [f32; 4] {
        match self {
            TexelFormat::Rgba16Float => {
                let c = |i: usize| half::f16::from_le_bytes([texel[2 * i], texel[2 * i + 1]]).to_f32();
                [c(0), c(1), c(2), c(3)]
            }
            TexelFormat::Rgba8Unorm => std::array::from_fn(|i| texel[i] as f32 / 255.0),
            TexelFormat::Rg11b10Ufloat => {
                let word = u32::from_le_bytes([texel[0], texel[1], texel[2], texel[3]]);
                // 5-bit exponent (bias 15, as a half float) over a 6- or 5-bit mantissa.
                let small = |bits: u32, mantissa_bits: u32| {
                    let half_bits = (bits << (10 - mantissa_bits)) as u16;
                    half::f16::from_bits(half_bits).to_f32()
                };
                [
                    small(word & 0x7FF, 6),
                    small((word >> 11) & 0x7FF, 6),
                    small(word >> 22, 5),
                    1.0,
                ]
            }
            TexelFormat::Bc6hUfloat => {
                let mut rgb = [0f32; 48];
                bcdec_rs::bc6h_float(&texel[..16], &mut rgb, 12, false);
                [rgb[0], rgb[1], rgb[2], 1.0]
            }
            TexelFormat::Rg32Float => {
                let c = |i: usize| f32::from_le_bytes(texel[4 * i..4 * i + 4].try_into().expect("4 bytes"));
                [c(0), c(1), 0.0, 1.0]
            }
        }
    }

    /// Every format, for lookups by another name of it.
    pub const ALL: [TexelFormat; 5] = [
        TexelFormat::Rgba16Float,
        TexelFormat::Rgba8Unorm,
        TexelFormat::Rg11b10Ufloat,
        TexelFormat::Bc6hUfloat,
        TexelFormat::Rg32Float,
    ];
}

/// A cube map's texels: `levels[m]` holds the six faces of mip m (+X, -X, +Y, -Y, +Z, -Z),
/// each `size >> m` squared texels of `format` (whole 4x4 blocks for BC6H), rows from
/// the top.
#[derive(Clone, Debug, PartialEq)]
pub struct CubeData {
    pub size: u32,
    pub format: TexelFormat,
    pub levels: Vec<Vec<u8>>,
}

impl CubeData {
    pub fn level_size(&self, mip: usize) -> u32 {
        (self.size >> mip).max(1)
    }
    pub fn level_bytes(size: u32, mip: usize, format: TexelFormat) -> usize {
        6 * format.image_bytes((size >> mip).max(1))
    }
    /// Bytes of a cube of edge `size` with `mips` levels in `format`.
    pub fn bytes(size: u32, mips: u32, format: TexelFormat) -> usize {
        (0..mips as usize).map(|m| Self::level_bytes(size, m, format)).sum()
    }
}

fn ktx_err(path: &Path, message: impl Into<String>) -> EngineError {
    EngineError::Bake {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

/// How a KTX2 file's levels are stored.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Supercompression {
    /// As the texels are (what this engine wrote before it compressed).
    None,
    /// Each level a Zstandard frame (the KTX2 standard's scheme 2): what bakes are
    /// written with.
    Zstd,
}

/// KTX2 bytes of `cube`, with `hash` in the key/value data, its levels stored as
/// `compression` says.
pub fn encode_ktx2(cube: &CubeData, hash: u64, compression: Supercompression) -> Vec<u8> {
    let levels = cube.levels.len() as u32;
    let stored: Vec<std::borrow::Cow<[u8]>> = cube
        .levels
        .iter()
        .map(|level| match compression {
            Supercompression::None => std::borrow::Cow::Borrowed(&level[..]),
            Supercompression::Zstd => std::borrow::Cow::Owned(ruzstd::encoding::compress_to_vec(
                &level[..],
                ruzstd::encoding::CompressionLevel::Fastest,
            )),
        })
        .collect();
    let header_len = 12 + 9 * 4 + 4 * 4 + 2 * 8;
    let level_index_len = 24 * levels as usize;

    // Data format descriptor: the basic block the ktx2 crate generates for the format
    // (linear, BT.709, straight alpha), with no bytes per plane for supercompressed data
    // (the KTX2 rule); the header's type size comes with it.
    let (mut basic, type_size) =
        ktx2::dfd::Basic::from_format(cube.format.ktx2()).expect("the ktx2 crate describes every TexelFormat");
    if compression == Supercompression::Zstd {
        basic.bytes_planes = [0; 8];
    }
    let block = ktx2::dfd::Block::Basic(basic).to_vec();
    let mut dfd = ((4 + block.len()) as u32).to_le_bytes().to_vec();
    dfd.extend_from_slice(&block);

    // Key/value data: the writer and the content hash.
    let mut kvd = Vec::new();
    for (key, value) in [
        ("KTXwriter", "lc-engine".to_string()),
        (HASH_KEY, format!("{hash:016x}")),
    ] {
        let entry_len = key.len() + 1 + value.len() + 1;
        kvd.extend_from_slice(&(entry_len as u32).to_le_bytes());
        kvd.extend_from_slice(key.as_bytes());
        kvd.push(0);
        kvd.extend_from_slice(value.as_bytes());
        kvd.push(0);
        while kvd.len() % 4 != 0 {
            kvd.push(0);
        }
    }

    let dfd_offset = header_len + level_index_len;
    let kvd_offset = dfd_offset + dfd.len();
    let mut data_offset = kvd_offset + kvd.len();
    // Level data is stored smallest mip first, each level aligned to a multiple of the
    // block size and of 4 (8 bytes, 16 for BC6H); supercompressed levels are not aligned.
    let alignment = match compression {
        Supercompression::None => cube.format.block_bytes().max(8),
        Supercompression::Zstd => 1,
    };
    let mut level_offsets = vec![0usize; levels as usize];
    for m in (0..levels as usize).rev() {
        data_offset = data_offset.div_ceil(alignment) * alignment;
        level_offsets[m] = data_offset;
        data_offset += stored[m].len();
    }

    let mut out = Vec::with_capacity(data_offset);
    out.extend_from_slice(&KTX2_IDENTIFIER);
    for v in [
        cube.format.ktx2().value(),
        type_size,
        cube.size,
        cube.size,
        0,
        0,
        6,
        levels,
        match compression {
            Supercompression::None => 0,
            Supercompression::Zstd => 2,
        },
    ] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    for v in [dfd_offset as u32, dfd.len() as u32, kvd_offset as u32, kvd.len() as u32] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out.extend_from_slice(&0u64.to_le_bytes()); // no supercompression global data
    out.extend_from_slice(&0u64.to_le_bytes());
    for ((level, data), offset) in cube.levels.iter().zip(&stored).zip(&level_offsets) {
        for v in [*offset as u64, data.len() as u64, level.len() as u64] {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }
    out.extend_from_slice(&dfd);
    out.extend_from_slice(&kvd);
    for m in (0..levels as usize).rev() {
        out.resize(level_offsets[m], 0);
        out.extend_from_slice(&stored[m]);
    }
    out
}

/// Writes `cube` to `path` atomically (temporary file in the same folder, then rename),
/// so an interrupted write never leaves a truncated bake behind. The temporary file is
/// this writer's own (process and call), so two processes baking the same scene at once
/// (parallel test runs, the editor beside `game bake`) each rename a whole file of
/// theirs: the last one wins, neither fails nor leaves a mix.
pub fn write_ktx2(path: &Path, cube: &CubeData, hash: u64) -> Result<()> {
    crate::files::write_replacing(path, &encode_ktx2(cube, hash, Supercompression::Zstd))
}

/// Reads a probe bake, checking it is a cube of `size` with `mips` levels of `format`.
/// Returns the texels and the stored hash.
pub fn read_ktx2(path: &Path, size: u32, mips: u32, format: TexelFormat) -> Result<(CubeData, u64)> {
    let bytes = crate::files::read_asset_file(path)?;
    decode_ktx2(path, &bytes, size, mips, format)
}

pub fn decode_ktx2(path: &Path, bytes: &[u8], size: u32, mips: u32, format: TexelFormat) -> Result<(CubeData, u64)> {
    let reader = ktx2::Reader::new(bytes).map_err(|e| ktx_err(path, format!("not a valid KTX2 file: {e:?}")))?;
    let h = reader.header();
    if h.format != Some(format.ktx2()) {
        return Err(
            match TexelFormat::ALL.into_iter().find(|f| Some(f.ktx2()) == h.format) {
                Some(stored) => EngineError::BakeFormat {
                    path: path.to_path_buf(),
                    stored: format!("{stored:?}"),
                    expected: format!("{format:?}"),
                },
                None => ktx_err(path, format!("format {:?}, expected {format:?}", h.format)),
            },
        );
    }
    let zstd = match h.supercompression_scheme {
        None => false,
        Some(ktx2::SupercompressionScheme::Zstandard) => true,
        Some(other) => {
            return Err(ktx_err(
                path,
                format!("supercompression {other:?} is not supported (Zstandard is)"),
            ))
        }
    };
    if (h.pixel_width, h.pixel_height, h.face_count, h.layer_count) != (size, size, 6, 0) {
        return Err(ktx_err(
            path,
            format!(
                "{}x{}, {} faces, {} layers; expected a {size}x{size} cube",
                h.pixel_width, h.pixel_height, h.face_count, h.layer_count
            ),
        ));
    }
    if h.level_count != mips {
        return Err(ktx_err(path, format!("{} mip levels, expected {mips}", h.level_count)));
    }
    let mut levels = Vec::with_capacity(mips as usize);
    for (m, level) in reader.levels().enumerate() {
        let expected = CubeData::level_bytes(size, m, format);
        let held = if zstd {
            level.uncompressed_byte_length as usize
        } else {
            level.data.len()
        };
        if held != expected {
            return Err(ktx_err(
                path,
                format!("level {m} holds {held} bytes, expected {expected}"),
            ));
        }
        if !zstd {
            levels.push(level.data.to_vec());
            continue;
        }
        // The output is sized by the cube, not by the file: a damaged frame cannot make
        // the decoder allocate more.
        let mut texels = vec![0u8; expected];
        let mut decoder = ruzstd::decoding::FrameDecoder::new();
        let written = decoder
            .decode_all(level.data, &mut texels)
            .map_err(|e| ktx_err(path, format!("level {m}: damaged Zstandard data: {e}")))?;
        if written != expected {
            return Err(ktx_err(
                path,
                format!("level {m}: Zstandard data gave {written} bytes, expected {expected}"),
            ));
        }
        // The frame's content checksum (the writer always stores one) catches a damaged
        // literal, which decodes without an error into wrong texels.
        let (stored, computed) = (decoder.get_checksum_from_data(), decoder.get_calculated_checksum());
        if stored.is_none() || stored != computed {
            return Err(ktx_err(
                path,
                format!("level {m}: the Zstandard checksum does not match (damaged data)"),
            ));
        }
        levels.push(texels);
    }
    let hash = reader
        .key_value_data()
        .find(|(k, _)| *k == HASH_KEY)
        .and_then(|(_, v)| {
            std::str::from_utf8(v)
                .ok()
                .map(|s| s.trim_end_matches('\0').to_string())
        })
        .and_then(|s| u64::from_str_radix(&s, 16).ok())
        .ok_or_else(|| ktx_err(path, format!("no {HASH_KEY} entry")))?;
    Ok((CubeData { size, format, levels }, hash))
}
