//! What every benchmark shares, below them: timed rounds over configurations (each its
//! renderer, scene and samples), one benchmark frame, the median, and the JSON report.
//! Input: the bench's arguments and the configurations; output: samples and the report.

use crate::app::session::camera_view;
use crate::BenchArgs;
use anyhow::{Context, Result};
use engine::gpu::Gpu;
use engine::render::target::OffscreenTarget;
use engine::render::{FrameOutput, Renderer};
use engine::scene::Scene;
use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;

/// The middle value (the mean of the two middle ones for an even count); none of none.
pub(super) fn median(values: &mut [f64]) -> Option<f64> {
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

/// What the timed frames of one configuration measured.
#[derive(Default)]
pub(super) struct Samples {
    pub frame_ms: Vec<f64>,
    pub cpu_ms: BTreeMap<&'static str, Vec<f64>>,
    pub gpu_ms: BTreeMap<String, Vec<f64>>,
    pub shadow_bytes: Vec<u64>,
    /// The last frame's figures (draw counts, variants in use), timed or not.
    pub last: engine::render::FrameCpuTimes,
}

/// A configuration that benchmark rounds render: its renderer, its scene, its samples.
pub(super) trait RoundConfig {
    fn parts(&mut self) -> (&mut Renderer, &mut Scene, &mut Samples);
}

/// Renders `configs` in turn, round by round (`args.rounds` timed rounds of
/// `args.frames` frames after a warm-up round: shader compilation on first draw), so
/// machine noise hits them alike; each keeps its frames' samples.
pub(super) fn run_rounds<C: RoundConfig>(
    gpu: &Gpu,
    target: &OffscreenTarget,
    args: &BenchArgs,
    configs: &mut [C],
) -> Result<()> {
    for round in 0..=args.rounds {
        let (frames, timed) = if round == 0 {
            (args.warmup.max(1), false)
        } else {
            (args.frames, true)
        };
        for c in configs.iter_mut() {
            let (renderer, scene, samples) = c.parts();
            for _ in 0..frames {
                let (ms, cpu) = bench_frame(gpu, renderer, scene, args.camera.as_deref(), target)?;
                if timed {
                    samples.frame_ms.push(ms);
                    samples.shadow_bytes.push(cpu.shadow.bytes_written);
                    for (pass, t) in &cpu.passes {
                        samples.cpu_ms.entry(pass).or_default().push(*t);
                    }
                }
                samples.last = cpu;
                while let Some(times) = renderer.take_gpu_times(gpu) {
                    if timed {
                        for (pass, t) in times {
                            samples.gpu_ms.entry(pass).or_default().push(t);
                        }
                    }
                }
            }
        }
    }
    Ok(())
}

/// One configuration of a `--compare` run; it applies itself to the scene.
/// Prints a comparison's ratios and writes its JSON report (`--json`): the adapter, the
/// run's shape, each configuration's row, the ratios.
pub(super) fn write_report(
    args: &BenchArgs,
    gpu: &Gpu,
    scene: Option<&Path>,
    rows: Vec<serde_json::Value>,
    ratios: serde_json::Map<String, serde_json::Value>,
) -> Result<()> {
    for (k, v) in &ratios {
        println!("{k:<40} {:.3}", v.as_f64().unwrap_or(f64::NAN));
    }
    let report = serde_json::json!({
        "scene": scene.map(|p| p.display().to_string()),
        "adapter": gpu.info.name,
        "backend": format!("{:?}", gpu.info.backend),
        "width": args.width, "height": args.height, "rounds": args.rounds, "frames_per_round": args.frames,
        "configs": rows, "ratios": ratios,
    });
    if let Some(out) = &args.json {
        std::fs::write(out, serde_json::to_string_pretty(&report)? + "\n")
            .with_context(|| format!("writing {}", out.display()))?;
        println!("wrote {}", out.display());
    }
    Ok(())
}

/// One benchmark frame: animations advance a fixed 1/60 s (runs are repeatable), then the
/// frame is rendered and waited for (a frame ends when the GPU is done with it). Returns
/// its wall time in milliseconds and the CPU times of its passes.
pub(super) fn bench_frame(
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
        scene.by_ref(),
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
