//! Headless commands: `render` (one frame to PNG), `bake` (the probes to KTX2, or one
//! probe's cross with `--debug-probe`), `compare` (FLIP between two images) and `bench`
//! (timed frames to JSON: `bench.rs`; its comparisons `bench_compare.rs`, the culling
//! benchmark over generated levels `bench_world.rs`; the bake's benchmarks, re-bake and
//! judgement, `bench_bake.rs`).

mod bench;
mod bench_bake;
mod bench_compare;
mod bench_rounds;
mod bench_world;

pub use bench::bench;
use bench_rounds::median;

use crate::app::session::{camera_view, load_scene, scene_renderer, sync_bakes};
use crate::{scene_path, BakeArgs, CompareArgs, RenderArgs};
use anyhow::{Context, Result};
use engine::gpu::Gpu;
use engine::render::probes::cache;
use engine::render::target::OffscreenTarget;
use engine::render::{CameraView, Renderer};
use engine::scene::Scene;
use std::path::Path;
use std::time::Instant;

/// Renders one frame of `scene` to an image.
pub fn render_image(gpu: &Gpu, scene: &Scene, view: &CameraView, size: (u32, u32)) -> Result<image::RgbaImage> {
    let mut renderer = scene_renderer(gpu, scene, OffscreenTarget::FORMAT)?;
    Ok(renderer.render_image(gpu, scene.by_ref(), view, size)?)
}

pub fn render(args: RenderArgs) -> Result<()> {
    let input = match &args.gltf {
        Some(gltf) => gltf.clone(),
        None => scene_path(&args.scene)?,
    };
    crate::app::outputs::refuse_input("--out", &args.out, &[&input])?;
    let mut scene = match &args.gltf {
        Some(gltf) => Scene::from_gltf(gltf)?,
        None => Scene::load(&input)?,
    };
    scene.settings.apply_overrides(&args.settings.overrides)?;
    let switches = crate::app::session::switches_named(&scene, &args.switches)?;
    if let Some(probe) = &args.debug_probe {
        return debug_probe(&mut scene, probe, &args.out, &switches);
    }
    let size = (args.width, args.height);
    let view = camera_view(&scene, args.camera.as_deref(), size.0 as f32 / size.1 as f32)?;
    let gpu = Gpu::headless()?;
    let image = if !switches.is_empty() {
        let mut renderer =
            crate::app::session::switched_renderer(&gpu, &mut scene, &switches, OffscreenTarget::FORMAT)?;
        renderer.render_image(&gpu, scene.by_ref(), &view, size)?
    } else {
        render_image(&gpu, &scene, &view, size)?
    };
    image
        .save(&args.out)
        .with_context(|| format!("writing {}", args.out.display()))?;
    println!(
        "wrote {} ({}x{}) on {}",
        args.out.display(),
        size.0,
        size.1,
        gpu.info.name
    );
    Ok(())
}

pub fn bake(args: BakeArgs) -> Result<()> {
    let path = scene_path(&args.scene)?;
    let scene = load_scene(&path, &args.settings.overrides)?;
    let dir = args.out.clone().unwrap_or_else(|| cache::bake_dir(&path));
    let gpu = Gpu::headless()?;
    let mut renderer = Renderer::new(&gpu, OffscreenTarget::FORMAT, &scene.settings)?;
    let report = sync_bakes(&mut renderer, &gpu, &scene, &dir, true)?;
    // Writing the bake is this command's work: a bake that could not be written fails it.
    crate::app::session::require_written(&report, &dir)?;
    if args.rounds > 0 {
        let mut rounds_ms = Vec::new();
        for _ in 0..args.rounds {
            let start = Instant::now();
            renderer.bake_probes(&gpu, scene.by_ref(), |_, _, _| {})?;
            rounds_ms.push(start.elapsed().as_secs_f64() * 1e3);
        }
        println!(
            "warm bakes of {} probe(s): median {:.1} ms over {} rounds",
            report.len(),
            median(&mut rounds_ms).unwrap_or(f64::NAN),
            args.rounds
        );
    }
    if report.is_empty() {
        println!("{}: no probes to bake", path.display());
    }
    for (name, _) in report {
        for file in cache::all_files(&dir, &name) {
            println!("wrote {}", file.display());
        }
    }
    Ok(())
}

/// Tone-maps a linear RGBA16F texel for display (ACES fit, sRGB).
fn display_rgb(texel: [f32; 4], exposure: f32) -> [u8; 3] {
    let aces = |x: f32| {
        let x = (x * exposure).max(0.0);
        ((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14)).clamp(0.0, 1.0)
    };
    let srgb = |c: f32| {
        if c <= 0.0031308 {
            c * 12.92
        } else {
            1.055 * c.powf(1.0 / 2.4) - 0.055
        }
    };
    [0, 1, 2].map(|i| (srgb(aces(texel[i])) * 255.0 + 0.5) as u8)
}

/// Writes a probe's six faces (mip 0) as a horizontal cross: +Y on top, then -X, +Z, +X,
/// -Z, and -Y below +Z, each face as seen from inside the probe.
fn debug_probe(scene: &mut Scene, name: &str, out: &Path, switches: &[(engine::hecs::Entity, usize)]) -> Result<()> {
    let gpu = Gpu::headless()?;
    let mut renderer = if !switches.is_empty() {
        crate::app::session::switched_renderer(&gpu, scene, switches, OffscreenTarget::FORMAT)?
    } else {
        scene_renderer(&gpu, scene, OffscreenTarget::FORMAT)?
    };
    let probes = renderer.configure_probes(&gpu, &scene.world, &scene.settings);
    let slot = probes.iter().position(|(_, p)| p.name == name).ok_or_else(|| {
        let names: Vec<&str> = probes.iter().map(|(_, p)| p.name.as_str()).collect();
        anyhow::Error::new(crate::app::bad_input::BadInput(format!(
            "{}: no probe named `{name}` (probes: {})",
            scene.path.display(),
            names.join(", ")
        )))
    })?;
    let image = probe_cross(&renderer, &gpu, slot as u32, scene.settings.exposure)?;
    let size = image.height() / 3;
    image.save(out).with_context(|| format!("writing {}", out.display()))?;
    println!("wrote {} (probe `{name}`, {size}x{size} faces)", out.display());
    Ok(())
}

/// The six faces (mip 0) of the radiance bake in atlas slot `slot` as a 4x3 cross
/// (+Y on top; -X, +Z, +X, -Z; -Y below), tone mapped for display.
pub fn probe_cross(renderer: &Renderer, gpu: &Gpu, slot: u32, exposure: f32) -> Result<image::RgbaImage> {
    // (face, column, row) in the cross.
    let layout = [
        (2u32, 1u32, 0u32),
        (1, 0, 1),
        (4, 1, 1),
        (0, 2, 1),
        (5, 3, 1),
        (3, 1, 2),
    ];
    let mut image: Option<image::RgbaImage> = None;
    for (face, col, row) in layout {
        let (size, texels) = renderer.read_probe_face(gpu, slot, face)?;
        let image = image
            .get_or_insert_with(|| image::RgbaImage::from_pixel(4 * size, 3 * size, image::Rgba([24, 24, 24, 255])));
        for (i, t) in texels.iter().enumerate() {
            let (x, y) = (i as u32 % size, i as u32 / size);
            let [r, g, b] = display_rgb(*t, exposure);
            image.put_pixel(col * size + x, row * size + y, image::Rgba([r, g, b, 255]));
        }
    }
    Ok(image.expect("six faces read"))
}

/// `game compare`: FLIP between two images (e.g. the web build's frame and the native
/// one, in `tests/web/run`).
pub fn compare(args: CompareArgs) -> Result<()> {
    if let Some(out) = &args.out {
        crate::app::outputs::refuse_input("--out", out, &[&args.reference, &args.test])?;
    }
    let read = |path: &Path| -> Result<image::RgbaImage> {
        // The image error's text already holds its cause: chained, it would say it twice.
        Ok(image::open(path)
            .map_err(|e| crate::app::bad_input::BadInput(format!("reading {}: {e}", path.display())))?
            .to_rgba8())
    };
    let (reference, test) = (read(&args.reference)?, read(&args.test)?);
    if reference.dimensions() != test.dimensions() {
        return Err(crate::app::bad_input::BadInput(format!(
            "{} is {}x{} but {} is {}x{}",
            args.reference.display(),
            reference.width(),
            reference.height(),
            args.test.display(),
            test.width(),
            test.height()
        ))
        .into());
    }
    let (stats, map) = engine::flip::flip(&reference, &test, 0.99);
    println!("FLIP mean {:.4}, p99 {:.4}", stats.mean, stats.percentile_value);
    if let Some(out) = &args.out {
        map.save(out).with_context(|| format!("writing {}", out.display()))?;
        println!("wrote {}", out.display());
    }
    if let Some(max) = args.max_mean {
        anyhow::ensure!(stats.mean <= max, "FLIP mean {:.4} is above {max}", stats.mean);
    }
    Ok(())
}
