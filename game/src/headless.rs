//! Headless commands: `render` (one frame to PNG) and `bench` (timed frames to JSON).

use crate::{scene_path, BenchArgs, RenderArgs};
use anyhow::{anyhow, Context, Result};
use engine::gpu::Gpu;
use engine::render::target::OffscreenTarget;
use engine::render::{CameraView, Renderer};
use engine::scene::Scene;
use engine::settings::RenderSettings;
use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;

/// Loads the scene named on the command line, with `--set` overrides applied.
pub fn load_scene(scene: &Path, overrides: &[String]) -> Result<Scene> {
    let mut scene = Scene::load(scene)?;
    scene.settings.apply_overrides(overrides)?;
    Ok(scene)
}

/// The view from `camera` (or the first camera) at `aspect`.
pub fn camera_view(scene: &Scene, camera: Option<&str>, aspect: f32) -> Result<CameraView> {
    let entity = scene.camera(camera).ok_or_else(|| match camera {
        Some(name) => anyhow!(
            "{}: no camera named `{name}` (cameras: {})",
            scene.path.display(),
            scene.camera_names().join(", ")
        ),
        None => anyhow!("{}: the scene has no camera", scene.path.display()),
    })?;
    CameraView::of_entity(&scene.world, entity, aspect).ok_or_else(|| anyhow!("camera entity has no transform"))
}

/// A renderer for `scene` writing `format`, with the scene's probes baked (with a
/// progress bar on a terminal).
pub fn scene_renderer(gpu: &Gpu, scene: &Scene, format: wgpu::TextureFormat) -> Result<Renderer> {
    let mut renderer = Renderer::new(gpu, format, &scene.settings)?;
    let probes = scene
        .summary()
        .into_iter()
        .find(|(k, _)| *k == "probes")
        .map(|(_, n)| n)
        .unwrap_or(0);
    if probes > 0 {
        let bar = indicatif::ProgressBar::new(probes as u64).with_style(
            indicatif::ProgressStyle::with_template("baking probes {bar:30} {pos}/{len} {msg}")
                .expect("static template"),
        );
        let start = Instant::now();
        renderer.bake_probes(gpu, &scene.world, &scene.assets, &scene.settings, |done, _, name| {
            bar.set_position(done as u64);
            bar.set_message(name.to_string());
        })?;
        bar.finish_and_clear();
        log::info!("baked {probes} probe(s) in {:.2} s", start.elapsed().as_secs_f64());
    }
    Ok(renderer)
}

/// Renders one frame of `scene` to an image.
pub fn render_image(
    gpu: &Gpu,
    scene: &Scene,
    settings: &RenderSettings,
    view: &CameraView,
    size: (u32, u32),
) -> Result<image::RgbaImage> {
    let target = OffscreenTarget::new(&gpu.device, size);
    let mut renderer = scene_renderer(gpu, scene, target.format)?;
    renderer.render(
        gpu,
        &scene.world,
        &scene.assets,
        settings,
        view,
        &target.view,
        target.format,
        size,
    )?;
    Ok(target.read_rgba8(&gpu.device, &gpu.queue)?)
}

pub fn render(args: RenderArgs) -> Result<()> {
    let mut scene = match &args.gltf {
        Some(gltf) => Scene::from_gltf(gltf)?,
        None => Scene::load(&scene_path(&args.scene))?,
    };
    scene.settings.apply_overrides(&args.settings.overrides)?;
    let size = (args.width, args.height);
    let view = camera_view(&scene, args.camera.as_deref(), size.0 as f32 / size.1 as f32)?;
    let gpu = Gpu::headless()?;
    let image = render_image(&gpu, &scene, &scene.settings, &view, size)?;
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

fn median(values: &mut [f64]) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    values.sort_by(f64::total_cmp);
    let n = values.len();
    Some(if n % 2 == 1 {
        values[n / 2]
    } else {
        (values[n / 2 - 1] + values[n / 2]) * 0.5
    })
}

pub fn bench(args: BenchArgs) -> Result<()> {
    let path = scene_path(&args.scene);
    let mut scene = Scene::load(&path)?;
    // The bench asks for GPU timing; `--set profiling=false` still turns it off.
    scene.settings.profiling = true;
    scene.settings.apply_overrides(&args.settings.overrides)?;
    let size = (args.width, args.height);
    let view = camera_view(&scene, args.camera.as_deref(), size.0 as f32 / size.1 as f32)?;
    let gpu = Gpu::headless()?;
    let target = OffscreenTarget::new(&gpu.device, size);
    let mut renderer = scene_renderer(&gpu, &scene, target.format)?;

    let mut frame_ms = Vec::with_capacity(args.frames as usize);
    let mut cpu: BTreeMap<&'static str, Vec<f64>> = BTreeMap::new();
    let mut gpu_times: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    for frame in 0..args.warmup + args.frames {
        let start = Instant::now();
        let times = renderer.render(
            &gpu,
            &scene.world,
            &scene.assets,
            &scene.settings,
            &view,
            &target.view,
            target.format,
            size,
        )?;
        // A frame ends when the GPU is done with it.
        gpu.wait_idle();
        let elapsed = start.elapsed().as_secs_f64() * 1e3;
        let timed = frame >= args.warmup;
        if timed {
            frame_ms.push(elapsed);
            for (pass, ms) in times.passes {
                cpu.entry(pass).or_default().push(ms);
            }
        }
        while let Some(passes) = renderer.take_gpu_times(&gpu) {
            if timed {
                for (pass, ms) in passes {
                    gpu_times.entry(pass).or_default().push(ms);
                }
            }
        }
    }

    let mut passes = serde_json::Map::new();
    for (name, mut values) in cpu {
        let gpu_median = gpu_times.get_mut(name).and_then(|v| median(v));
        passes.insert(
            name.to_string(),
            serde_json::json!({ "gpu_ms_median": gpu_median, "cpu_ms_median": median(&mut values) }),
        );
    }
    let (min, max) = frame_ms
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    let report = serde_json::json!({
        "scene": path.display().to_string(),
        "adapter": gpu.info.name,
        "backend": format!("{:?}", gpu.info.backend),
        "width": size.0,
        "height": size.1,
        "frames": args.frames,
        "frame_ms": { "median": median(&mut frame_ms), "min": min, "max": max },
        "passes": passes,
        "settings": serde_json::to_value(scene.settings)?,
    });
    let text = serde_json::to_string_pretty(&report)?;
    match &args.json {
        Some(out) => {
            std::fs::write(out, text + "\n").with_context(|| format!("writing {}", out.display()))?;
            println!("wrote {}", out.display());
        }
        None => println!("{text}"),
    }
    Ok(())
}
