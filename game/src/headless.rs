//! Headless commands: `render` (one frame to PNG) and `bench` (timed frames to JSON).

use crate::session::{camera_view, load_scene, scene_renderer, sync_bakes};
use crate::{scene_path, BakeArgs, BenchArgs, CompareArgs, RenderArgs};
use anyhow::{anyhow, Context, Result};
use engine::gpu::Gpu;
use engine::probe_cache;
use engine::render::target::OffscreenTarget;
use engine::render::{CameraView, FrameOutput, Renderer};
use engine::scene::Scene;
use engine::settings::{Named, ReflectionPreset, RenderSettings, ShadowMode};
use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;

/// Renders one frame of `scene` to an image.
pub fn render_image(
    gpu: &Gpu,
    scene: &Scene,
    settings: &RenderSettings,
    view: &CameraView,
    size: (u32, u32),
) -> Result<image::RgbaImage> {
    let mut renderer = scene_renderer(gpu, scene, OffscreenTarget::FORMAT)?;
    Ok(renderer.render_image(gpu, &scene.world, &scene.assets, settings, view, size)?)
}

pub fn render(args: RenderArgs) -> Result<()> {
    let mut scene = match &args.gltf {
        Some(gltf) => Scene::from_gltf(gltf)?,
        None => Scene::load(&scene_path(&args.scene)?)?,
    };
    scene.settings.apply_overrides(&args.settings.overrides)?;
    let switches = crate::session::switches_named(&scene, &args.switches)?;
    if let Some(probe) = &args.debug_probe {
        return debug_probe(&mut scene, probe, &args.out, &switches);
    }
    let size = (args.width, args.height);
    let view = camera_view(&scene, args.camera.as_deref(), size.0 as f32 / size.1 as f32)?;
    let gpu = Gpu::headless()?;
    let image = if !switches.is_empty() {
        let mut renderer = crate::session::switched_renderer(&gpu, &mut scene, &switches, OffscreenTarget::FORMAT)?;
        renderer.render_image(&gpu, &scene.world, &scene.assets, &scene.settings, &view, size)?
    } else {
        render_image(&gpu, &scene, &scene.settings, &view, size)?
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
    anyhow::ensure!(
        args.switch.is_none() || args.rebake || args.judge,
        "--switch goes with --rebake or --judge"
    );
    if args.judge {
        return bench_judge(&args);
    }
    if args.rebake {
        return bench_rebake(&args);
    }
    if let Some(kind) = args.compare {
        return bench_compare(&args, kind);
    }
    let path = scene_path(&args.scene)?;
    let mut scene = Scene::load(&path)?;
    // The bench asks for GPU timing; `--set profiling=false` still turns it off.
    scene.settings.profiling = true;
    scene.settings.apply_overrides(&args.settings.overrides)?;
    let size = (args.width, args.height);
    // Fail on a bad camera name before any GPU work.
    camera_view(&scene, args.camera.as_deref(), size.0 as f32 / size.1 as f32)?;
    let gpu = Gpu::headless()?;
    let target = OffscreenTarget::new(&gpu.device, size);
    let mut renderer = scene_renderer(&gpu, &scene, target.format)?;

    let mut frame_ms = Vec::with_capacity(args.frames as usize);
    let mut variants_in_use = 0;
    let mut cpu: BTreeMap<&'static str, Vec<f64>> = BTreeMap::new();
    let mut gpu_times: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    for frame in 0..args.warmup + args.frames {
        let (elapsed, times) = bench_frame(&gpu, &mut renderer, &mut scene, args.camera.as_deref(), &target)?;
        let timed = frame >= args.warmup;
        variants_in_use = times.variants_in_use;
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
    let variants = renderer.shader_variant_stats();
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
        "shader_variants": {
            "in_use": variants_in_use,
            "pipelines_built": variants.pipelines,
            "build_ms": variants.build_ms,
        },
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

pub fn bake(args: BakeArgs) -> Result<()> {
    let path = scene_path(&args.scene)?;
    let scene = load_scene(&path, &args.settings.overrides)?;
    let dir = args.out.clone().unwrap_or_else(|| probe_cache::bake_dir(&path));
    let gpu = Gpu::headless()?;
    let mut renderer = Renderer::new(&gpu, OffscreenTarget::FORMAT, &scene.settings)?;
    let report = sync_bakes(&mut renderer, &gpu, &scene, &dir, true)?;
    if args.rounds > 0 {
        let mut rounds_ms = Vec::new();
        for _ in 0..args.rounds {
            let start = Instant::now();
            renderer.bake_probes(&gpu, &scene.world, &scene.assets, &scene.settings, |_, _, _| {})?;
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
        for (_, file) in probe_cache::probe_files(&dir, &name) {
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
        crate::session::switched_renderer(&gpu, scene, switches, OffscreenTarget::FORMAT)?
    } else {
        scene_renderer(&gpu, scene, OffscreenTarget::FORMAT)?
    };
    let probes = renderer.configure_probes(&gpu, &scene.world);
    let slot = probes.iter().position(|(_, p)| p.name == name).ok_or_else(|| {
        let names: Vec<&str> = probes.iter().map(|(_, p)| p.name.as_str()).collect();
        anyhow!(
            "{}: no probe named `{name}` (probes: {})",
            scene.path.display(),
            names.join(", ")
        )
    })?;
    let image = probe_cross(&renderer, &gpu, slot as u32, scene.settings.exposure)?;
    let size = renderer.probes.face_size;
    image.save(out).with_context(|| format!("writing {}", out.display()))?;
    println!("wrote {} (probe `{name}`, {size}x{size} faces)", out.display());
    Ok(())
}

/// The six faces (mip 0) of the radiance bake in atlas slot `slot` as a 4x3 cross
/// (+Y on top; -X, +Z, +X, -Z; -Y below), tone mapped for display.
pub fn probe_cross(renderer: &Renderer, gpu: &Gpu, slot: u32, exposure: f32) -> Result<image::RgbaImage> {
    let size = renderer.probes.face_size;
    // (face, column, row) in the cross.
    let layout = [
        (2u32, 1u32, 0u32),
        (1, 0, 1),
        (4, 1, 1),
        (0, 2, 1),
        (5, 3, 1),
        (3, 1, 2),
    ];
    let mut image = image::RgbaImage::from_pixel(4 * size, 3 * size, image::Rgba([24, 24, 24, 255]));
    for (face, col, row) in layout {
        let (_, _, texels) = engine::render::target::read_layer_rgba16f(
            &gpu.device,
            &gpu.queue,
            &renderer.probes.radiance,
            slot * 6 + face,
            0,
        )?;
        for (i, t) in texels.iter().enumerate() {
            let (x, y) = (i as u32 % size, i as u32 / size);
            let [r, g, b] = display_rgb(*t, exposure);
            image.put_pixel(col * size + x, row * size + y, image::Rgba([r, g, b, 255]));
        }
    }
    Ok(image)
}

/// One configuration of a comparison: its own scene copy, renderer and samples.
struct BenchConfig {
    label: String,
    mode: &'static str,
    subdivision: u32,
    triangles: usize,
    scene: Scene,
    renderer: Renderer,
    frame_ms: Vec<f64>,
    gpu_ms: BTreeMap<String, Vec<f64>>,
    /// Per pass, the median of `gpu_ms` (filled after the runs).
    gpu_median: BTreeMap<String, f64>,
    shadow_bytes: Vec<u64>,
    variants_in_use: usize,
}

/// One configuration of a `--compare` run; it applies itself to the scene.
#[derive(Clone, Copy, Debug, PartialEq)]
enum BenchMode {
    Shadows(ShadowMode),
    /// Probes with local correction on or off.
    Corrected(bool),
    /// No probe lookup at all: no LC reflections, refraction or LC shadows.
    NoProbes,
    Reflections(ReflectionPreset),
    /// The scene's probes as authored.
    AuthoredProbes,
    /// The scene's probes merged into two covering the same space.
    TwoProbes,
}

impl BenchMode {
    /// The name in the printed table and the JSON report.
    fn name(self) -> &'static str {
        match self {
            BenchMode::Shadows(mode) => mode.name(),
            BenchMode::Corrected(true) => "corrected",
            BenchMode::Corrected(false) => "uncorrected",
            BenchMode::NoProbes => "no-probes",
            BenchMode::Reflections(preset) => preset.name(),
            BenchMode::AuthoredProbes => "all probes",
            BenchMode::TwoProbes => "2 probes",
        }
    }

    fn apply(self, scene: &mut Scene) {
        let s = &mut scene.settings;
        match self {
            BenchMode::Shadows(mode) => s.shadows.mode = mode,
            BenchMode::Corrected(on) => s.lc.correction = on,
            BenchMode::NoProbes => {
                s.reflections.lc = false;
                s.lc.refraction = false;
                s.shadows.mode = ShadowMode::with_parts(false, s.shadows.maps_on());
            }
            BenchMode::Reflections(preset) => preset.apply(&mut s.reflections),
            BenchMode::AuthoredProbes => {}
            BenchMode::TwoProbes => merge_probes(scene, 2),
        }
    }
}

/// `game bench --compare KIND`, configurations interleaved round by round so machine
/// noise hits them alike; animations (the sun's `spin`) advance every frame.
/// - `shadows`: LC shadows against a shadow map of the whole static shell re-rendered
///   every frame, and against no shadows, with the shell at 1x, 4x and 16x its triangles.
/// - `lc`: probes with local correction, without it (infinite lookups), and no probes.
pub fn bench_compare(args: &BenchArgs, kind: crate::Compare) -> Result<()> {
    let (default_scene, modes): (&str, &[BenchMode]) = match kind {
        crate::Compare::Shadows => (
            "bench_shadows.ron",
            &[
                BenchMode::Shadows(ShadowMode::Lc),
                BenchMode::Shadows(ShadowMode::Shadowmap),
                BenchMode::Shadows(ShadowMode::None),
            ],
        ),
        crate::Compare::Lc => (
            "gallery.ron",
            &[
                BenchMode::Corrected(true),
                BenchMode::Corrected(false),
                BenchMode::NoProbes,
            ],
        ),
        crate::Compare::Reflections => (
            "bench_reflections.ron",
            &[
                BenchMode::Reflections(ReflectionPreset::Lc),
                BenchMode::Reflections(ReflectionPreset::LcPlanar),
                BenchMode::Reflections(ReflectionPreset::PlanarAll),
            ],
        ),
        crate::Compare::Probes => ("bench_probes.ron", &[BenchMode::AuthoredProbes, BenchMode::TwoProbes]),
    };
    let path = match &args.scene {
        Some(path) => path.clone(),
        None => engine::scene::default_scene_path()?.with_file_name(default_scene),
    };
    let size = (args.width, args.height);
    let gpu = Gpu::headless()?;
    let target = OffscreenTarget::new(&gpu.device, size);
    let mut configs = Vec::new();
    let subdivisions: &[(u32, u32)] = match kind {
        crate::Compare::Shadows | crate::Compare::Reflections => &[(0, 1), (1, 4), (2, 16)],
        crate::Compare::Lc => &[(0, 1), (1, 4)],
        crate::Compare::Probes => &[(0, 1)],
    };
    for &(level, subdivision) in subdivisions {
        for &mode in modes {
            let mut scene = load_scene(&path, &args.settings.overrides)?;
            scene.settings.profiling = true;
            mode.apply(&mut scene);
            let triangles = subdivide_static_meshes(&mut scene, level);
            let mut renderer = Renderer::new(&gpu, target.format, &scene.settings)?;
            renderer.bake_probes(&gpu, &scene.world, &scene.assets, &scene.settings, |_, _, _| {})?;
            configs.push(BenchConfig {
                label: format!("{} x{subdivision}", mode.name()),
                mode: mode.name(),
                subdivision,
                triangles,
                scene,
                renderer,
                frame_ms: Vec::new(),
                gpu_ms: BTreeMap::new(),
                gpu_median: BTreeMap::new(),
                shadow_bytes: Vec::new(),
                variants_in_use: 0,
            });
        }
    }
    for round in 0..=args.rounds {
        // Round 0 warms up (shader compilation on first draw) and is not recorded.
        let frames = if round == 0 { args.warmup.max(1) } else { args.frames };
        for c in configs.iter_mut() {
            for _ in 0..frames {
                let (ms, cpu) = bench_frame(&gpu, &mut c.renderer, &mut c.scene, args.camera.as_deref(), &target)?;
                if round > 0 {
                    c.frame_ms.push(ms);
                    c.shadow_bytes.push(cpu.shadow_bytes);
                }
                c.variants_in_use = cpu.variants_in_use;
                while let Some(times) = c.renderer.take_gpu_times(&gpu) {
                    if round > 0 {
                        for (pass, t) in times {
                            c.gpu_ms.entry(pass).or_default().push(t);
                        }
                    }
                }
            }
        }
    }

    let mut rows = Vec::new();
    let mut medians = BTreeMap::new();
    for c in configs.iter_mut() {
        let frame = median(&mut c.frame_ms).unwrap_or(f64::NAN);
        let bytes = c.shadow_bytes.iter().copied().max().unwrap_or(0);
        medians.insert((c.mode, c.subdivision), frame);
        c.gpu_median = c
            .gpu_ms
            .iter_mut()
            .filter_map(|(k, v)| median(v).map(|m| (k.clone(), m)))
            .collect();
        let passes: serde_json::Map<String, serde_json::Value> = c
            .gpu_median
            .iter()
            .map(|(k, v)| (k.clone(), serde_json::json!(v)))
            .collect();
        let probes = c
            .scene
            .world
            .query::<&engine::components::ReflectionProbe>()
            .iter()
            .count();
        let variants = c.renderer.shader_variant_stats();
        println!(
            "{:<14} {:>8} tris  frame {:>8.2} ms  shadow writes {:>6.1} MB/frame  gpu {:?}",
            c.label,
            c.triangles,
            frame,
            bytes as f64 / 1e6,
            passes
        );
        rows.push(serde_json::json!({
            "config": c.label, "mode": c.mode, "subdivision": c.subdivision, "static_triangles": c.triangles,
            "frame_ms_median": frame, "frames": c.frame_ms.len(), "shadow_bytes_per_frame": bytes,
            "gpu_ms_median": passes, "probes": probes,
            "shader_variants": { "in_use": c.variants_in_use, "pipelines_built": variants.pipelines, "build_ms": variants.build_ms },
        }));
    }
    let ratio = |a: (&str, u32), b: (&str, u32)| medians[&a] / medians[&b];
    let mut ratios = serde_json::Map::new();
    let mut put = |key: String, value: f64| {
        ratios.insert(key, serde_json::json!(value));
    };
    match kind {
        crate::Compare::Shadows => {
            for s in [1u32, 4, 16] {
                put(format!("shadowmap/lc x{s}"), ratio(("shadowmap", s), ("lc", s)));
                put(format!("lc/none x{s}"), ratio(("lc", s), ("none", s)));
            }
            put("lc x16 / lc x1".into(), ratio(("lc", 16), ("lc", 1)));
            put(
                "shadowmap x16 / shadowmap x1".into(),
                ratio(("shadowmap", 16), ("shadowmap", 1)),
            );
        }
        crate::Compare::Lc => {
            for s in [1u32, 4] {
                put(
                    format!("corrected/uncorrected x{s}"),
                    ratio(("corrected", s), ("uncorrected", s)),
                );
                put(
                    format!("corrected/no-probes x{s}"),
                    ratio(("corrected", s), ("no-probes", s)),
                );
            }
            put(
                "corrected x4 / corrected x1".into(),
                ratio(("corrected", 4), ("corrected", 1)),
            );
        }
        crate::Compare::Reflections => {
            for s in [1u32, 4, 16] {
                put(
                    format!("planar-all/(lc+planar) x{s}"),
                    ratio(("planar-all", s), ("lc+planar", s)),
                );
                put(format!("(lc+planar)/lc x{s}"), ratio(("lc+planar", s), ("lc", s)));
            }
            put(
                "planar-all x16 / x1".into(),
                ratio(("planar-all", 16), ("planar-all", 1)),
            );
            put("lc+planar x16 / x1".into(), ratio(("lc+planar", 16), ("lc+planar", 1)));
        }
        crate::Compare::Probes => {
            put(
                "all probes / 2 probes".into(),
                ratio(("all probes", 1), ("2 probes", 1)),
            );
            let forward = |mode: &str| {
                configs
                    .iter()
                    .find(|c| c.mode == mode)
                    .and_then(|c| c.gpu_median.get("forward").copied())
                    .unwrap_or(f64::NAN)
            };
            put(
                "forward: all probes / 2 probes".into(),
                forward("all probes") / forward("2 probes"),
            );
        }
    }
    for (k, v) in &ratios {
        println!("{k:<30} {:.3}", v.as_f64().unwrap_or(f64::NAN));
    }
    let report = serde_json::json!({
        "scene": path.display().to_string(),
        "adapter": gpu.info.name,
        "backend": format!("{:?}", gpu.info.backend),
        "width": size.0, "height": size.1, "rounds": args.rounds, "frames_per_round": args.frames,
        "configs": rows, "ratios": ratios,
    });
    if let Some(out) = &args.json {
        std::fs::write(out, serde_json::to_string_pretty(&report)? + "\n")
            .with_context(|| format!("writing {}", out.display()))?;
        println!("wrote {}", out.display());
    }
    Ok(())
}

/// Replaces the scene's probes (in name order) by `groups` probes, each covering the
/// space of a run of neighbours: its proxy and influence boxes the bounds of theirs, baked
/// at the centre of its proxy, with the first one's blend margin and resolution. The
/// geometry stays as it is: `--compare probes` sets the probe count against the cost.
fn merge_probes(scene: &mut Scene, groups: usize) {
    use engine::components::{OrientedBox, ReflectionProbe};
    use engine::glam::{Quat, Vec3};
    let probes = engine::render::scene_probes(&scene.world);
    let per_group = probes.len().div_ceil(groups.max(1)).max(1);
    let bounds = |b: &OrientedBox| {
        let half = b.size * 0.5;
        (b.center - half, b.center + half)
    };
    let union = |boxes: &mut dyn Iterator<Item = (Vec3, Vec3)>| {
        let (lo, hi) = boxes.fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), (a, b)| {
            (lo.min(a), hi.max(b))
        });
        OrientedBox {
            center: (lo + hi) * 0.5,
            rotation: Quat::IDENTITY,
            size: hi - lo,
        }
    };
    for (i, group) in probes.chunks(per_group).enumerate() {
        let first = &group[0].1;
        let proxy = union(&mut group.iter().map(|(_, p)| bounds(&p.proxy)));
        let influence = union(&mut group.iter().map(|(_, p)| bounds(&p.influence)));
        let merged = ReflectionProbe {
            name: format!("merged_probe_{i}"),
            bake_position: proxy.center,
            proxy,
            influence,
            hidden: Vec::new(),
            ..first.clone()
        };
        for (entity, _) in group {
            scene.world.despawn(*entity).expect("probe entity exists");
        }
        scene.world.spawn((merged,));
    }
}

/// One benchmark frame: animations advance a fixed 1/60 s (runs are repeatable), then the
/// frame is rendered and waited for (a frame ends when the GPU is done with it). Returns
/// its wall time in milliseconds and the CPU times of its passes.
fn bench_frame(
    gpu: &Gpu,
    renderer: &mut Renderer,
    scene: &mut Scene,
    camera: Option<&str>,
    target: &OffscreenTarget,
) -> Result<(f64, engine::render::FrameCpuTimes)> {
    engine::systems::tick(&mut scene.world, 1.0 / 60.0);
    let size = target.size;
    let view = camera_view(scene, camera, size.0 as f32 / size.1 as f32)?;
    let start = Instant::now();
    let cpu = renderer.render(
        gpu,
        &scene.world,
        &scene.assets,
        &scene.settings,
        &view,
        FrameOutput {
            view: &target.view,
            format: target.format,
            size,
        },
    )?;
    gpu.wait_idle();
    Ok((start.elapsed().as_secs_f64() * 1e3, cpu))
}

/// Splits every triangle of the static entities' meshes into 4^`levels` (benchmarks
/// of cost against triangle count). Returns the static triangle count after.
fn subdivide_static_meshes(scene: &mut Scene, levels: u32) -> usize {
    use engine::components::{MeshHandle, Mobility};
    let mut handles: Vec<MeshHandle> = scene
        .world
        .query::<(&MeshHandle, &Mobility)>()
        .iter()
        .filter(|(_, m)| **m == Mobility::Static)
        .map(|(h, _)| *h)
        .collect();
    handles.sort();
    handles.dedup();
    for h in &handles {
        for _ in 0..levels {
            let finer = scene.assets.mesh(*h).subdivided();
            scene.assets.meshes[h.0 as usize] = finer;
        }
    }
    scene
        .world
        .query::<(&MeshHandle, &Mobility)>()
        .iter()
        .filter(|(_, m)| **m == Mobility::Static)
        .map(|(h, _)| scene.assets.mesh(*h).triangle_count())
        .sum()
}

/// The benchmarks' `--switch NAME=STATE`: the switchable, the state to switch it to, and
/// the state it starts in (switched back every other round).
fn bench_toggle(scene: &Scene, arg: Option<&str>) -> Result<Option<(engine::hecs::Entity, usize, usize)>> {
    let Some(arg) = arg else { return Ok(None) };
    let (name, state) = arg
        .split_once('=')
        .ok_or_else(|| anyhow!("--switch `{arg}`: expected NAME=STATE"))?;
    let (entity, switchable) = crate::session::switchable_named(scene, name)?;
    let to = crate::session::state_named(scene, name, &switchable, state)?;
    Ok(Some((entity, to, switchable.current)))
}

/// `game bench --rebake`: per round, `--frames` frames without a re-bake, then
/// the frames a background re-bake of every probe takes (`engine::rebake`, within
/// `bake.budget_ms` a frame, its work timed with the frame's). Prints and writes the
/// median and the largest frame of each.
fn bench_rebake(args: &BenchArgs) -> Result<()> {
    let path = scene_path(&args.scene)?;
    let mut scene = load_scene(&path, &args.settings.overrides)?;
    let size = (args.width, args.height);
    let gpu = Gpu::headless()?;
    let target = OffscreenTarget::new(&gpu.device, size);
    let mut renderer = scene_renderer(&gpu, &scene, target.format)?;
    let budget = scene.settings.bake.budget_ms;
    for _ in 0..args.warmup.max(1) {
        bench_frame(&gpu, &mut renderer, &mut scene, args.camera.as_deref(), &target)?;
    }
    let (mut plain, mut during) = (Vec::new(), Vec::new());
    let (mut rebake_frames, mut rebaked) = (Vec::new(), Vec::new());
    let toggle = bench_toggle(&scene, args.switch.as_deref())?;
    let mut rebaker = engine::rebake::Rebaker::new(&renderer, &scene.world, &scene.assets, &scene.settings);
    for round in 0..args.rounds {
        for _ in 0..args.frames {
            plain.push(bench_frame(&gpu, &mut renderer, &mut scene, args.camera.as_deref(), &target)?.0);
        }
        match &toggle {
            // The switch goes to its state and back, round by round; the rebaker knows
            // the bound bakes, so it re-bakes only the probes the switch changes.
            Some((entity, state, initial)) => {
                let to = if round % 2 == 0 { *state } else { *initial };
                rebaker.switch(&mut scene.world, *entity, to);
            }
            // A rebaker that knows no bake as current re-bakes every probe, one at a time.
            None => {
                rebaker = engine::rebake::Rebaker::default();
                rebaker.changed();
            }
        }
        let done_before = rebaker.rebakes_done;
        let mut frames = 0;
        while rebaker.busy(&renderer, &scene.world, &scene.assets, &scene.settings) {
            let start = Instant::now();
            rebaker.run(
                &mut renderer,
                &gpu,
                &scene.world,
                &scene.assets,
                &scene.settings,
                budget,
            )?;
            let (_, _) = bench_frame(&gpu, &mut renderer, &mut scene, args.camera.as_deref(), &target)?;
            during.push(start.elapsed().as_secs_f64() * 1e3);
            frames += 1;
            anyhow::ensure!(frames < 10_000, "the re-bake does not end");
        }
        rebake_frames.push(frames);
        rebaked.push(rebaker.rebakes_done - done_before);
    }
    let max = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
    let (plain_max, during_max) = (max(&plain), max(&during));
    let (plain_median, during_median) = (
        median(&mut plain).unwrap_or(f64::NAN),
        median(&mut during).unwrap_or(f64::NAN),
    );
    let probes = engine::render::scene_probes(&scene.world).len();
    let what = match &args.switch {
        Some(s) => format!("--switch {s} and back"),
        None => "every probe".to_string(),
    };
    println!(
        "{what}: {rebaked:?} of {probes} probes re-baked over {rebake_frames:?} frames a round (budget {budget} ms a frame)"
    );
    println!(
        "no re-bake:     frame median {plain_median:.2} ms, largest {plain_max:.2} ms ({} frames)",
        plain.len()
    );
    println!(
        "during re-bake: frame median {during_median:.2} ms, largest {during_max:.2} ms ({} frames)",
        during.len()
    );
    let report = serde_json::json!({
        "scene": path.display().to_string(),
        "adapter": gpu.info.name,
        "width": size.0, "height": size.1,
        "budget_ms": budget, "probes": probes, "switch": args.switch, "rebaked": rebaked, "rebake_frames": rebake_frames,
        "no_rebake": {"frame_ms_median": plain_median, "frame_ms_max": plain_max, "frames": plain.len()},
        "during_rebake": {"frame_ms_median": during_median, "frame_ms_max": during_max, "frames": during.len()},
    });
    if let Some(out) = &args.json {
        std::fs::write(out, serde_json::to_string_pretty(&report)? + "\n")
            .with_context(|| format!("writing {}", out.display()))?;
        println!("wrote {}", out.display());
    }
    Ok(())
}

/// `game bench --judge`: how long the one judgement of bakes (`engine::bake_key`) takes
/// for the scene's probes, against the bakes' own seen depths (baked or loaded first):
/// at load (`BakeJudge::new`, every probe's full key) and per switch (the geometry key
/// of every probe, as play's re-baker judges after a switch; with `--switch`, the time
/// from the switch to the probes it re-bakes being known). Medians of `--rounds` rounds
/// of `--frames` judgements each.
fn bench_judge(args: &BenchArgs) -> Result<()> {
    use engine::bake_key::BakeJudge;
    let path = scene_path(&args.scene)?;
    let mut scene = load_scene(&path, &args.settings.overrides)?;
    let gpu = Gpu::headless()?;
    let renderer = scene_renderer(&gpu, &scene, OffscreenTarget::FORMAT)?;
    let probes = engine::render::scene_probes(&scene.world);
    let seen: Vec<_> = probes
        .iter()
        .map(|(e, p)| {
            renderer
                .seen(*e)
                .cloned()
                .ok_or_else(|| anyhow!("probe `{}` has no finished bake", p.name))
        })
        .collect::<Result<_>>()?;
    let toggle = bench_toggle(&scene, args.switch.as_deref())?;
    // Every probe's key, judged against its own bake's depths.
    let keys = |judge: &BakeJudge| -> Vec<engine::bake_key::BakeKey> {
        probes.iter().zip(&seen).map(|((_, p), s)| judge.key(p, s)).collect()
    };
    let bound: Vec<u64> = keys(&BakeJudge::geometry_only(&scene.world, &scene.assets, &scene.settings))
        .iter()
        .map(|k| k.geometry)
        .collect();
    let (mut load_ms, mut switch_ms, mut stale) = (Vec::new(), Vec::new(), 0);
    for round in 0..args.rounds {
        for i in 0..args.frames {
            let start = Instant::now();
            std::hint::black_box(keys(&BakeJudge::new(&scene.world, &scene.assets, &scene.settings)));
            load_ms.push(start.elapsed().as_secs_f64() * 1e3);

            if let Some((entity, to, back)) = toggle {
                let state = if (round * args.frames + i).is_multiple_of(2) {
                    to
                } else {
                    back
                };
                engine::systems::set_switch(&mut scene.world, entity, state);
            }
            let start = Instant::now();
            engine::systems::propagate_transforms(&mut scene.world);
            let now = keys(&BakeJudge::geometry_only(&scene.world, &scene.assets, &scene.settings));
            switch_ms.push(start.elapsed().as_secs_f64() * 1e3);
            stale = stale.max(now.iter().zip(&bound).filter(|(k, b)| k.geometry != **b).count());
        }
    }
    let (load, switch) = (
        median(&mut load_ms).unwrap_or(f64::NAN),
        median(&mut switch_ms).unwrap_or(f64::NAN),
    );
    let statics = scene
        .world
        .query::<(&engine::components::MeshHandle, Option<&engine::components::Mobility>)>()
        .iter()
        .filter(|(_, m)| m.copied().unwrap_or_default() == engine::components::Mobility::Static)
        .count();
    println!(
        "{}: {} probes, {statics} static draws: judging every bake at load {load:.2} ms, after a switch {switch:.2} ms (medians of {} judgements){}",
        path.display(),
        probes.len(),
        load_ms.len(),
        match &args.switch {
            Some(s) => format!("; --switch {s} makes {stale} of {} probes stale", probes.len()),
            None => String::new(),
        }
    );
    let report = serde_json::json!({
        "scene": path.display().to_string(),
        "probes": probes.len(),
        "static_draws": statics,
        "judge_at_load_ms_median": load,
        "judge_after_switch_ms_median": switch,
        "judgements": load_ms.len(),
        "switch": args.switch,
        "stale_after_switch": stale,
    });
    if let Some(out) = &args.json {
        std::fs::write(out, serde_json::to_string_pretty(&report)? + "\n")
            .with_context(|| format!("writing {}", out.display()))?;
        println!("wrote {}", out.display());
    }
    Ok(())
}

/// `game compare`: FLIP between two images (e.g. the web build's frame and the native
/// one, in `tests/web/run`).
pub fn compare(args: CompareArgs) -> Result<()> {
    let read = |path: &Path| -> Result<image::RgbaImage> {
        // The image error's text already holds its cause: chained, it would say it twice.
        Ok(image::open(path)
            .map_err(|e| anyhow!("reading {}: {e}", path.display()))?
            .to_rgba8())
    };
    let (reference, test) = (read(&args.reference)?, read(&args.test)?);
    anyhow::ensure!(
        reference.dimensions() == test.dimensions(),
        "{} is {}x{} but {} is {}x{}",
        args.reference.display(),
        reference.width(),
        reference.height(),
        args.test.display(),
        test.width(),
        test.height()
    );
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
