//! `game bench --compare world`: the culling benchmark. The generated levels of 1, 8 and
//! 32 rooms (`assets/tools/make_bench_world.py`), the camera in the first room seeing it
//! alone, each with culling on, and the 32 rooms again with `culling.frustum = false`:
//! what a frame pays for rooms nobody sees, and what culling saves. Configurations run
//! interleaved round by round. Input: the bench's arguments; output: a table, ratios
//! against one room, and JSON with per-pass CPU and GPU medians, draws submitted and
//! culled per pass, triangles, bake time per probe, and the bake judgement's times at
//! load and after a switch of the first room's shutter (`bench_bake.rs`, `JudgeTimes`).

use super::bench_bake::{bench_toggle, judge_times, JudgeTimes};
use super::bench_rounds::{median, run_rounds, write_report, RoundConfig, Samples};
use crate::app::session::load_scene;
use crate::BenchArgs;
use anyhow::Result;
use engine::gpu::Gpu;
use engine::render::target::OffscreenTarget;
use engine::render::visibility::DrawCounts;
use engine::render::Renderer;
use engine::scene::Scene;
use std::collections::BTreeMap;
use std::time::Instant;

/// One level of the comparison, with its renderer and samples.
struct WorldConfig {
    label: String,
    rooms: usize,
    culling: bool,
    scene: Scene,
    renderer: Renderer,
    triangles: usize,
    probes: usize,
    bake_ms_per_probe: f64,
    judge: JudgeTimes,
    samples: Samples,
}

/// The switch whose judgement the bench times (in every level: the first room's).
const SWITCH: &str = "r0_shutter=closed";
/// Judgements timed per level (an even number: the shutter ends as it started).
const JUDGEMENTS: usize = 8;

impl RoundConfig for WorldConfig {
    fn parts(&mut self) -> (&mut Renderer, &mut Scene, &mut Samples) {
        (&mut self.renderer, &mut self.scene, &mut self.samples)
    }
}

/// The levels compared: rooms, and whether culling is on.
const LEVELS: [(usize, bool); 4] = [(1, true), (8, true), (32, true), (32, false)];

/// Triangles of every drawn mesh entity of `scene`.
fn scene_triangles(scene: &Scene) -> usize {
    scene
        .world
        .query::<&engine::components::MeshHandle>()
        .without::<&engine::components::Hidden>()
        .iter()
        .map(|h| scene.assets.mesh(*h).triangle_count())
        .sum()
}

pub(super) fn bench_world(args: &BenchArgs) -> Result<()> {
    anyhow::ensure!(
        args.scene.is_none(),
        "--compare world renders the generated levels assets/scenes/bench_world_N.ron; it takes no scene"
    );
    let scenes = engine::scene::default_scene_path()?;
    let size = (args.width, args.height);
    let gpu = Gpu::headless()?;
    let target = OffscreenTarget::new(&gpu.device, size);
    let mut configs = Vec::new();
    for (rooms, culling) in LEVELS {
        let path = scenes.with_file_name(format!("bench_world_{rooms}.ron"));
        let mut scene = load_scene(&path, &args.settings.overrides)?;
        scene.settings.profiling = true;
        scene.settings.culling.frustum = culling;
        let mut renderer = Renderer::new(&gpu, target.format, &scene.settings)?;
        // The first bake builds the bake's pipelines; the second is timed.
        renderer.bake_probes(&gpu, scene.by_ref(), |_, _, _| {})?;
        let start = Instant::now();
        let probes = renderer.bake_probes(&gpu, scene.by_ref(), |_, _, _| {})?;
        let bake_ms = start.elapsed().as_secs_f64() * 1e3;
        let toggle = bench_toggle(&scene, Some(SWITCH))?;
        let judge = judge_times(&mut renderer, &mut scene, toggle, JUDGEMENTS)?;
        configs.push(WorldConfig {
            label: format!(
                "{rooms} room{}{}",
                if rooms == 1 { "" } else { "s" },
                if culling { "" } else { ", unculled" }
            ),
            rooms,
            culling,
            triangles: scene_triangles(&scene),
            scene,
            renderer,
            probes,
            bake_ms_per_probe: bake_ms / probes.max(1) as f64,
            judge,
            samples: Samples::default(),
        });
    }
    run_rounds(&gpu, &target, args, &mut configs)?;

    let mut rows = Vec::new();
    let mut frames = BTreeMap::new();
    let mut bakes = BTreeMap::new();
    println!(
        "{:<18} {:>8} {:>10} {:>14} {:>16} {:>12} {:>12} {:>14}",
        "level", "tris", "frame ms", "camera draws", "shadow draws", "bake ms/probe", "judge load", "judge switch"
    );
    for c in configs.iter_mut() {
        let frame = median(&mut c.samples.frame_ms).unwrap_or(f64::NAN);
        frames.insert((c.rooms, c.culling), frame);
        bakes.insert((c.rooms, c.culling), c.bake_ms_per_probe);
        let draws = &c.samples.last.draws;
        let counts = |pass: &str| -> DrawCounts {
            draws
                .iter()
                .find(|(p, _)| *p == pass)
                .map(|(_, d)| *d)
                .unwrap_or_default()
        };
        let mut passes = serde_json::Map::new();
        for (pass, values) in c.samples.cpu_ms.iter_mut() {
            let d = counts(pass);
            let cpu = median(values);
            let gpu = c.samples.gpu_ms.get_mut(*pass).and_then(|v| median(v));
            passes.insert(
                pass.to_string(),
                serde_json::json!({
                    "cpu_ms_median": cpu, "gpu_ms_median": gpu,
                    "draws_submitted": d.submitted, "draws_culled": d.culled,
                    "cpu_us_per_submitted_draw": cpu.filter(|_| d.submitted > 0).map(|ms| ms * 1e3 / d.submitted as f64),
                }),
            );
        }
        let camera = counts(engine::render::forward::ForwardPass::NAME);
        let shadow = counts(engine::render::shadow_map::ShadowMapPass::NAME);
        println!(
            "{:<18} {:>8} {:>10.2} {:>6} ({:>5} culled) {:>6} ({:>5} culled) {:>13.1} {:>9.2} ms {:>11.2} ms",
            c.label,
            c.triangles,
            frame,
            camera.submitted,
            camera.culled,
            shadow.submitted,
            shadow.culled,
            c.bake_ms_per_probe,
            c.judge.load_ms,
            c.judge.switch_ms
        );
        rows.push(serde_json::json!({
            "config": c.label, "rooms": c.rooms, "culling": c.culling, "triangles": c.triangles,
            "probes": c.probes, "bake_ms_per_probe": c.bake_ms_per_probe,
            "frame_ms_median": frame, "frames": c.samples.frame_ms.len(), "passes": passes,
            "judge": c.judge.json(), "judge_switch": SWITCH,
        }));
    }
    let mut ratios = serde_json::Map::new();
    for rooms in [8, 32] {
        ratios.insert(
            format!("frame: {rooms} rooms / 1 room"),
            serde_json::json!(frames[&(rooms, true)] / frames[&(1, true)]),
        );
        ratios.insert(
            format!("bake per probe: {rooms} rooms / 1 room"),
            serde_json::json!(bakes[&(rooms, true)] / bakes[&(1, true)]),
        );
    }
    for rooms in [8, 32] {
        let judge = |r: usize| {
            &configs
                .iter()
                .find(|c| c.rooms == r && c.culling)
                .expect("every level")
                .judge
        };
        ratios.insert(
            format!("judge at load: {rooms} rooms / 1 room"),
            serde_json::json!(judge(rooms).load_ms / judge(1).load_ms),
        );
        ratios.insert(
            format!("judge after a switch: {rooms} rooms / 1 room"),
            serde_json::json!(judge(rooms).switch_ms / judge(1).switch_ms),
        );
    }
    ratios.insert(
        "frame: 32 rooms unculled / culled".into(),
        serde_json::json!(frames[&(32, false)] / frames[&(32, true)]),
    );
    write_report(args, &gpu, None, rows, ratios)
}
