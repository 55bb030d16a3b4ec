//! `game bench`: timed frames of a scene, CPU and GPU per pass, as JSON; `--compare`
//! and the bake's benchmarks are sent on to their modules. Input: the bench's arguments;
//! output: JSON on stdout or in `--out`.

use super::bench_bake::{bench_judge, bench_rebake, bench_relight};
use super::bench_compare::bench_compare;
use super::bench_rounds::{bench_frame, median};
use crate::app::session::{camera_view, scene_renderer};
use crate::{scene_path, BenchArgs};
use anyhow::{Context, Result};
use engine::gpu::Gpu;
use engine::render::forward::ForwardPass;
use engine::render::probes::atlas::ProbeFormats;
use engine::render::target::OffscreenTarget;
use engine::render::tonemap::TonemapPass;
use engine::scene::Scene;
use std::collections::BTreeMap;

pub fn bench(args: BenchArgs) -> Result<()> {
    if let Some(json) = &args.json {
        crate::app::outputs::refuse_input("--json", json, &[&scene_path(&args.scene)?])?;
    }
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
    if args.relight {
        return bench_relight(&args);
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
    // Draws per pass of the last frame (the bench's camera holds still or follows its
    // path; the last frame stands for them).
    let mut draws = Vec::new();
    let mut draws_unneeded = 0;
    let mut cpu: BTreeMap<&'static str, Vec<f64>> = BTreeMap::new();
    let mut gpu_times: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    for frame in 0..args.warmup + args.frames {
        let (elapsed, times) = bench_frame(&gpu, &mut renderer, &mut scene, args.camera.as_deref(), &target)?;
        let timed = frame >= args.warmup;
        variants_in_use = times.variants_in_use;
        draws = times.draws;
        draws_unneeded = times.draws_unneeded;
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
        let mut pass = serde_json::json!({ "gpu_ms_median": gpu_median, "cpu_ms_median": median(&mut values) });
        if let Some((_, counts)) = draws.iter().find(|(pass, _)| *pass == name) {
            pass["draws_submitted"] = counts.submitted.into();
            pass["draws_culled"] = counts.culled.into();
        }
        passes.insert(name.to_string(), pass);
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
        "draws_unneeded": draws_unneeded,
        "shader_variants": {
            "in_use": variants_in_use,
            "pipelines_built": variants.pipelines,
            "build_ms": variants.build_ms,
        },
        "settings": serde_json::to_value(scene.settings)?,
        "probes": probe_report(&scene, &path, renderer.probe_formats()),
        "texture_bytes_read_estimate": texture_reads_estimate(&scene, size, renderer.probe_formats()),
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

/// Each probe's GPU and file bytes and the atlas's, in the atlas's `formats` (what
/// `bake.format` stands for on this adapter).
fn probe_report(scene: &Scene, path: &std::path::Path, formats: ProbeFormats) -> serde_json::Value {
    let (costs, atlas) =
        engine::render::probes::cache::probe_costs(scene, &engine::render::probes::cache::bake_dir(path), formats);
    serde_json::json!({
        "formats": { "radiance": format!("{:?}", formats.radiance), "transmittance": format!("{:?}", formats.transmittance) },
        "atlas_gpu_bytes": atlas,
        "per_probe": costs.iter().map(|c| serde_json::json!({
            "name": c.name,
            "gpu_bytes": { "radiance": c.radiance_bytes, "transmittance": c.transmittance_bytes, "surface": c.surface_bytes },
            "file_bytes": c.file_bytes,
            "surface_file_bytes": c.surface_file_bytes,
        })).collect::<Vec<_>>(),
    })
}

/// An estimate, not a measurement, of the texture bytes each pass reads in a frame of
/// `size`: every pixel shaded once, its texel footprints times their formats' bytes.
/// Forward: one reflection lookup in one probe (a trilinear footprint: 8 texels of
/// radiance), per LC-shadowed light one transmittance lookup (8 texels), per light with
/// a shadow map its PCF taps (4-byte depths). Tone mapping: the resolved HDR target once
/// (8 bytes a pixel). Probes blended where influences overlap, material textures, the
/// planar view and caches are left out.
fn texture_reads_estimate(scene: &Scene, size: (u32, u32), formats: ProbeFormats) -> serde_json::Value {
    use engine::components::{Light, LightKind};
    let settings = &scene.settings;
    let pixels = size.0 as u64 * size.1 as u64;
    let lights: Vec<Light> = scene.world.query::<&Light>().iter().cloned().collect();
    let lc_lights = if settings.shadows.lc_on() {
        lights.iter().filter(|l| l.lc_shadows).count() as u64
    } else {
        0
    };
    let mapped_lights = if settings.shadows.maps_on() {
        lights
            .iter()
            .filter(|l| !matches!(l.kind, LightKind::Point { .. }))
            .count() as u64
    } else {
        0
    };
    let footprint = 8u64;
    let probes = !engine::components::scene_probes(&scene.world).is_empty();
    let reflection = if probes && settings.reflections.lc {
        pixels * footprint * formats.radiance.bits_per_texel() as u64 / 8
    } else {
        0
    };
    let transmittance = if probes {
        pixels * lc_lights * footprint * formats.transmittance.bits_per_texel() as u64 / 8
    } else {
        0
    };
    let taps = (settings.shadows.pcf.max(1) as u64).pow(2);
    let shadow_maps = pixels * mapped_lights * taps * 4;
    let mut estimate = serde_json::Map::new();
    estimate.insert(
        "note".into(),
        "estimate: every pixel shaded once; texel footprints x format bytes (see game/src/commands/headless/bench.rs)"
            .into(),
    );
    estimate.insert(
        ForwardPass::NAME.into(),
        serde_json::json!({ "probe_radiance": reflection, "probe_transmittance": transmittance, "shadow_maps": shadow_maps }),
    );
    estimate.insert(
        TonemapPass::NAME.into(),
        serde_json::json!({ "hdr_target": pixels * 8 }),
    );
    estimate.into()
}
