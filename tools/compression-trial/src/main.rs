//! BC6H and ASTC HDR for probe radiance, tried: each encoder compresses every face and mip of a bake's
//! radiance cubes (`Rgba16Float` KTX2, `game bake --set bake.format=float16`), the
//! blocks are decoded back with bcdec, and the result is compared with the float16
//! source: relative error per channel (floored at 0.02 so near-black texels do not
//! dominate), its mean, 99th percentile and maximum, over all mips and over mip 0 alone
//! (what a mirror shows), with the time each encoder took. Rg11b10Ufloat's rounding (the
//! engine's packed radiance) is measured the same way for comparison. Also prints whether
//! this machine's adapter can sample BC and ASTC HDR formats at all.
//!
//! Usage: `cargo run --release -- BAKE_DIR SIZE MIPS [OUT_DIR]` (SIZE and MIPS of the
//! scene's probes, e.g. `128 6` for Frost Hall). With OUT_DIR, it also writes the bake
//! again there with each radiance cube replaced by its BC6H (ISPC basic) encoding decoded
//! back to float16, under the same bake key, so the engine loads it as current
//! (`--set bake.format=float16`) and renders what BC6H would show.

use ctt_intel_texture_compressor::{bc6h, RgbaF16Surface};
use engine::cube_file::{decode_ktx2, TexelFormat};
use half::f16;
use std::path::Path;
use std::time::Instant;

/// One face of one mip: its size and linear RGB texels.
struct Face {
    size: u32,
    mip: usize,
    texels: Vec<[f32; 3]>,
}

/// Relative errors of one encoding, all mips and mip 0 apart.
#[derive(Default)]
struct Errors {
    all: Vec<f32>,
    mip0: Vec<f32>,
}

impl Errors {
    fn add(&mut self, mip: usize, source: &[f32; 3], decoded: &[f32; 3]) {
        for c in 0..3 {
            let e = (source[c] - decoded[c]).abs() / source[c].abs().max(0.02);
            self.all.push(e);
            if mip == 0 {
                self.mip0.push(e);
            }
        }
    }

    fn print(mut self, name: &str, encode_ms: f64, probes: usize) {
        let line = |v: &mut Vec<f32>| {
            v.sort_by(|a, b| a.total_cmp(b));
            let n = v.len();
            let mean = v.iter().sum::<f32>() / n as f32;
            format!("{mean:.4} / {:.4} / {:.4}", v[n * 99 / 100], v[n - 1])
        };
        println!(
            "| {name} | {} | {} | {:.1} |",
            line(&mut self.all),
            line(&mut self.mip0),
            encode_ms / probes as f64
        );
    }
}

/// Rounds to a small float of `mantissa_bits` (5-bit exponent, no sign), as the GPU
/// stores Rg11b10Ufloat (6, 6 and 5 mantissa bits).
fn small_float(v: f32, mantissa_bits: u32) -> f32 {
    if v <= 0.0 {
        return 0.0;
    }
    let drop = 23 - mantissa_bits;
    let bits = (v.to_bits() + (1 << (drop - 1))) & !((1 << drop) - 1);
    f32::from_bits(bits).min(65024.0)
}

/// `face` padded to whole 4x4 blocks (edge texels repeated).
fn padded(face: &Face) -> (u32, Vec<[f32; 3]>) {
    let s = face.size;
    let p = s.max(4).div_ceil(4) * 4;
    let texels = (0..p * p)
        .map(|i| face.texels[((i / p).min(s - 1) * s + (i % p).min(s - 1)) as usize])
        .collect();
    (p, texels)
}

/// BC6H blocks of a `p`-square image decoded to linear RGB (the engine's decoder, bcdec).
fn decode_bc6h(p: u32, blocks: &[u8]) -> Vec<[f32; 3]> {
    TexelFormat::Bc6hUfloat
        .decode_image(blocks, p)
        .into_iter()
        .map(|[r, g, b, _]| [r, g, b])
        .collect()
}

/// Encodes every face with `encode` (a padded square and its texels → blocks), decodes
/// the blocks with `decode`, and measures what comes back.
fn trial(
    faces: &[Face],
    probes: usize,
    name: &str,
    encode: impl Fn(u32, &[[f32; 3]]) -> Vec<u8>,
    decode: impl Fn(u32, &[u8]) -> Vec<[f32; 3]>,
) {
    let mut errors = Errors::default();
    let mut ms = 0.0;
    for face in faces {
        let (p, texels) = padded(face);
        let start = Instant::now();
        let blocks = encode(p, &texels);
        ms += start.elapsed().as_secs_f64() * 1e3;
        let decoded = decode(p, &blocks);
        for y in 0..face.size {
            for x in 0..face.size {
                let source = &face.texels[(y * face.size + x) as usize];
                errors.add(face.mip, source, &decoded[(y * p + x) as usize]);
            }
        }
    }
    errors.print(name, ms, probes);
}

/// ARM's astcenc (the reference ASTC encoder) in its HDR profile, one thread.
struct Astc {
    context: *mut astcenc_sys::astcenc_context,
    block: u32,
}

impl Astc {
    fn new(block: u32, effort: f32) -> Astc {
        // SAFETY: astcenc's C API: a zeroed config filled by config_init, a context
        // allocated from it and freed in Drop; every call's status is checked.
        unsafe {
            let mut config: astcenc_sys::astcenc_config = std::mem::zeroed();
            let status = astcenc_sys::astcenc_config_init(
                astcenc_sys::astcenc_profile_ASTCENC_PRF_HDR,
                block,
                block,
                1,
                effort,
                0,
                &mut config,
            );
            assert_eq!(status, 0, "astcenc_config_init");
            let mut context = std::ptr::null_mut();
            assert_eq!(astcenc_sys::astcenc_context_alloc(&config, 1, &mut context), 0, "astcenc_context_alloc");
            Astc { context, block }
        }
    }

    fn swizzle() -> astcenc_sys::astcenc_swizzle {
        astcenc_sys::astcenc_swizzle {
            r: astcenc_sys::astcenc_swz_ASTCENC_SWZ_R,
            g: astcenc_sys::astcenc_swz_ASTCENC_SWZ_G,
            b: astcenc_sys::astcenc_swz_ASTCENC_SWZ_B,
            a: astcenc_sys::astcenc_swz_ASTCENC_SWZ_1,
        }
    }

    /// A `p`-square RGBA f32 image over `pixels`, for astcenc.
    fn image(p: u32, pixels: &mut Vec<f32>) -> (astcenc_sys::astcenc_image, Box<*mut std::ffi::c_void>) {
        let mut slice = Box::new(pixels.as_mut_ptr() as *mut std::ffi::c_void);
        let image = astcenc_sys::astcenc_image {
            dim_x: p,
            dim_y: p,
            dim_z: 1,
            data_type: astcenc_sys::astcenc_type_ASTCENC_TYPE_F32,
            data: &mut *slice,
        };
        (image, slice)
    }

    fn encode(&self, p: u32, texels: &[[f32; 3]]) -> Vec<u8> {
        let mut pixels: Vec<f32> = texels.iter().flat_map(|t| [t[0], t[1], t[2], 1.0]).collect();
        let (mut image, _slice) = Self::image(p, &mut pixels);
        let blocks = p.div_ceil(self.block) as usize;
        let mut out = vec![0u8; blocks * blocks * 16];
        // SAFETY: `image` points at `pixels` (alive here), `out` is the blocks' size.
        unsafe {
            let status = astcenc_sys::astcenc_compress_image(
                self.context,
                &mut image,
                &Self::swizzle(),
                out.as_mut_ptr(),
                out.len(),
                0,
            );
            assert_eq!(status, 0, "astcenc_compress_image");
            astcenc_sys::astcenc_compress_reset(self.context);
        }
        out
    }

    fn decode(&self, p: u32, blocks: &[u8]) -> Vec<[f32; 3]> {
        let mut pixels = vec![0f32; (p * p * 4) as usize];
        let (mut image, _slice) = Self::image(p, &mut pixels);
        // SAFETY: as in `encode`.
        unsafe {
            let status = astcenc_sys::astcenc_decompress_image(
                self.context,
                blocks.as_ptr(),
                blocks.len(),
                &mut image,
                &Self::swizzle(),
                0,
            );
            assert_eq!(status, 0, "astcenc_decompress_image");
            astcenc_sys::astcenc_decompress_reset(self.context);
        }
        pixels.chunks(4).map(|c| [c[0], c[1], c[2]]).collect()
    }
}

impl Drop for Astc {
    fn drop(&mut self) {
        // SAFETY: allocated in `new`, freed once.
        unsafe { astcenc_sys::astcenc_context_free(self.context) }
    }
}

fn ispc(settings: bc6h::EncodeSettings) -> impl Fn(u32, &[[f32; 3]]) -> Vec<u8> {
    move |p, texels| {
        let bytes: Vec<u8> = texels
            .iter()
            .flat_map(|t| [t[0], t[1], t[2], 1.0])
            .flat_map(|v| f16::from_f32(v).to_bits().to_le_bytes())
            .collect();
        let surface = RgbaF16Surface {
            data: &bytes,
            width: p,
            height: p,
            stride: p * 8,
        };
        bc6h::compress_blocks(&settings, &surface)
    }
}

/// Writes `cube` (the radiance bake at `path`) into `out` as its BC6H encoding (ISPC
/// basic) decoded back to float16, with its bake key `hash`; copies the probe's other
/// files (transmittance, seen distances) unchanged.
fn write_through_bc6h(path: &Path, cube: &engine::cube_file::CubeData, hash: u64, out: &Path) {
    let encode = ispc(bc6h::basic_settings());
    let mut through = cube.clone();
    for (mip, level) in through.levels.iter_mut().enumerate() {
        let s = cube.level_size(mip);
        for face in level.chunks_mut((s * s * 8) as usize) {
            let texels: Vec<[f32; 3]> = face
                .chunks(8)
                .map(|t| {
                    let [r, g, b, _] = TexelFormat::Rgba16Float.decode(t);
                    [r, g, b]
                })
                .collect();
            let (p, padded_texels) = padded(&Face { size: s, mip, texels });
            let decoded = decode_bc6h(p, &encode(p, &padded_texels));
            for y in 0..s {
                for x in 0..s {
                    let rgb = decoded[(y * p + x) as usize];
                    let at = ((y * s + x) * 8) as usize;
                    // RGB from the blocks; the source's alpha kept (BC6H has none).
                    for (c, v) in rgb.iter().enumerate() {
                        face[at + 2 * c..at + 2 * c + 2].copy_from_slice(&f16::from_f32(*v).to_le_bytes());
                    }
                }
            }
        }
    }
    std::fs::create_dir_all(out).unwrap();
    let name = path.file_name().unwrap();
    engine::cube_file::write_ktx2(&out.join(name), &through, hash).unwrap();
    let stem = name.to_string_lossy().trim_end_matches(".ktx2").to_string();
    for other in ["transmittance", "seen"] {
        let file = format!("{stem}.{other}.ktx2");
        std::fs::copy(path.with_file_name(&file), out.join(&file)).unwrap();
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (dir, size, mips, out) = match &args[..] {
        [_, dir, size, mips] => (dir, size, mips, None),
        [_, dir, size, mips, out] => (dir, size, mips, Some(out)),
        _ => {
            eprintln!("usage: compression-trial BAKE_DIR SIZE MIPS [OUT_DIR]");
            std::process::exit(2);
        }
    };
    let (size, mips): (u32, u32) = (size.parse().expect("SIZE"), mips.parse().expect("MIPS"));
    let mut faces = Vec::new();
    let mut probes = 0;
    let mut names: Vec<_> = std::fs::read_dir(dir)
        .expect("BAKE_DIR")
        .map(|e| e.unwrap().path())
        .filter(|p| {
            let n = p.file_name().unwrap().to_string_lossy();
            n.ends_with(".ktx2") && !n.contains(".seen.") && !n.contains(".transmittance.")
        })
        .collect();
    names.sort();
    for path in names {
        let bytes = std::fs::read(&path).unwrap();
        let (cube, hash) = decode_ktx2(&path, &bytes, size, mips, TexelFormat::Rgba16Float).unwrap();
        if let Some(out) = out {
            write_through_bc6h(&path, &cube, hash, Path::new(out));
        }
        for (mip, level) in cube.levels.iter().enumerate() {
            let s = cube.level_size(mip);
            for face in level.chunks((s * s * 8) as usize) {
                let texels = face
                    .chunks(8)
                    .map(|t| {
                        let [r, g, b, _] = TexelFormat::Rgba16Float.decode(t);
                        [r, g, b]
                    })
                    .collect();
                faces.push(Face { size: s, mip, texels });
            }
        }
        probes += 1;
    }
    let texels: usize = faces.iter().map(|f| f.texels.len()).sum();
    println!("{probes} probes, {} faces, {texels} texels", faces.len());

    let gpu = engine::gpu::Gpu::headless().expect("a GPU adapter");
    let features = gpu.adapter.features();
    println!(
        "adapter {} ({:?}): TEXTURE_COMPRESSION_BC {}, TEXTURE_COMPRESSION_ASTC_HDR {}",
        gpu.info.name,
        gpu.info.backend,
        features.contains(wgpu::Features::TEXTURE_COMPRESSION_BC),
        features.contains(wgpu::Features::TEXTURE_COMPRESSION_ASTC_HDR)
    );

    println!("| encoding | all mips: mean / p99 / max relative error | mip 0: mean / p99 / max | encode ms a probe (1 thread) |");
    println!("| --- | --- | --- | --- |");
    let mut errors = Errors::default();
    for face in &faces {
        for t in &face.texels {
            let packed = [small_float(t[0], 6), small_float(t[1], 6), small_float(t[2], 5)];
            errors.add(face.mip, t, &packed);
        }
    }
    errors.print("Rg11b10Ufloat (the engine's packed radiance)", 0.0, probes);
    let bc6h_trial = |name: &str, encode: &dyn Fn(u32, &[[f32; 3]]) -> Vec<u8>| {
        trial(&faces, probes, name, encode, decode_bc6h)
    };
    bc6h_trial("BC6H, ISPC very fast", &ispc(bc6h::very_fast_settings()));
    bc6h_trial("BC6H, ISPC basic", &ispc(bc6h::basic_settings()));
    bc6h_trial("BC6H, ISPC slow", &ispc(bc6h::slow_settings()));
    bc6h_trial("BC6H, rusty_dds", &|p, texels| {
        let rgba: Vec<f32> = texels.iter().flat_map(|t| [t[0], t[1], t[2], 1.0]).collect();
        rusty_dds::Dds::encode_bc6h_uf16(&rgba, p, p).unwrap().data
    });
    for (block, effort, effort_name) in [
        (4, astcenc_sys::ASTCENC_PRE_FAST, "fast"),
        (4, astcenc_sys::ASTCENC_PRE_MEDIUM, "medium"),
        (6, astcenc_sys::ASTCENC_PRE_MEDIUM, "medium"),
    ] {
        let codec = Astc::new(block, effort);
        let name = format!("ASTC HDR {block}x{block}, astcenc {effort_name}");
        trial(&faces, probes, &name, |p, t| codec.encode(p, t), |p, b| codec.decode(p, b));
    }
}
