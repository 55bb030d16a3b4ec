//! The bake's benchmarks: `game bench --rebake` (frames while a background re-bake runs
//! against frames without), `--relight` (a probe's relight against its full re-bake, and
//! frames while the sun moves with relighting on and off) and `--judge` (the time to
//! judge every probe's bake key),
//! each optionally after `--switch NAME=STATE`. Input: the bench's arguments; output:
//! medians and maxima as text and JSON.

use super::bench_rounds::{bench_frame, median};
use crate::app::session::{camera_view, load_scene, scene_renderer};
use crate::{scene_path, BenchArgs};
use anyhow::{anyhow, Context, Result};
use engine::gpu::Gpu;
use engine::render::target::OffscreenTarget;
use engine::render::Renderer;
use engine::scene::Scene;
use std::time::Instant;

/// The benchmarks' `--switch NAME=STATE`: the switchable, the state to switch it to, and
/// the state it starts in (switched back every other round).
pub(super) fn bench_toggle(scene: &Scene, arg: Option<&str>) -> Result<Option<(engine::hecs::Entity, usize, usize)>> {
    let Some(arg) = arg else { return Ok(None) };
    let (name, state) = arg
        .split_once('=')
        .ok_or_else(|| anyhow!("--switch `{arg}`: expected NAME=STATE"))?;
    let (entity, switchable) = crate::app::session::switchable_named(scene, name)?;
    let to = crate::app::session::state_named(scene, name, &switchable, state)?;
    Ok(Some((entity, to, switchable.current)))
}

/// `game bench --rebake`: per round, `--frames` frames without a re-bake, then
/// the frames a background re-bake of every probe takes (`engine::render::probes::rebake`, within
/// `bake.budget_ms` a frame, its work timed with the frame's). Prints and writes the
/// median and the largest frame of each.
pub(super) fn bench_rebake(args: &BenchArgs) -> Result<()> {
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
    let mut rebaker = engine::render::probes::rebake::Rebaker::new(&mut renderer, scene.by_ref());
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
                rebaker = engine::render::probes::rebake::Rebaker::default();
                rebaker.changed();
            }
        }
        let done_before = rebaker.rebakes_done;
        let mut frames = 0;
        while rebaker.busy(&mut renderer, scene.by_ref()) {
            let start = Instant::now();
            rebaker.run(&mut renderer, &gpu, scene.by_ref(), budget)?;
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
    let probes = engine::components::scene_probes(&scene.world).len();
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

/// `game bench --relight`: per face size (64, 128, 256), every probe relit and every
/// probe re-baked, `--rounds` times each, alternated; medians per probe. Then `--frames`
/// frames while the sun moves at the scene's day-cycle speed (60 frames a second), with
/// play's relight schedule on (`bake.relights_per_frame`, at least 1) and off, alternated
/// round by round: frame medians and maxima, the relight's work timed with the frame's.
pub(super) fn bench_relight(args: &BenchArgs) -> Result<()> {
    use engine::components::ReflectionProbe;
    use engine::render::probes::relight_schedule::RelightSchedule;
    let path = scene_path(&args.scene)?;
    let base = load_scene(&path, &args.settings.overrides)?;
    let gpu = Gpu::headless()?;
    let probes = engine::components::scene_probes(&base.world);
    anyhow::ensure!(!probes.is_empty(), "{}: no probes to relight", path.display());
    let mut sizes = Vec::new();
    for size in [64u32, 128, 256] {
        let mut scene = load_scene(&path, &args.settings.overrides)?;
        for p in scene.world.query_mut::<&mut ReflectionProbe>() {
            p.resolution = size;
            p.mips = p.mips.min(engine::limits::full_chain(size));
        }
        let mut renderer = Renderer::new(&gpu, OffscreenTarget::FORMAT, &scene.settings)?;
        renderer.bake_probes(&gpu, scene.by_ref(), |_, _, _| {})?;
        let all: Vec<_> = engine::components::scene_probes(&scene.world)
            .iter()
            .map(|(e, _)| *e)
            .collect();
        let (mut relight_ms, mut bake_ms) = (Vec::new(), Vec::new());
        for _ in 0..args.rounds {
            let start = Instant::now();
            renderer.relight_probes(&gpu, scene.by_ref(), &all)?;
            relight_ms.push(start.elapsed().as_secs_f64() * 1e3 / all.len() as f64);
            let start = Instant::now();
            renderer.bake_selected(&gpu, scene.by_ref(), &all, |_, _, _| {})?;
            bake_ms.push(start.elapsed().as_secs_f64() * 1e3 / all.len() as f64);
        }
        let (relight, bake) = (
            median(&mut relight_ms).unwrap_or(f64::NAN),
            median(&mut bake_ms).unwrap_or(f64::NAN),
        );
        println!(
            "{size}² a face: relight {relight:.2} ms a probe, re-bake {bake:.2} ms a probe ({:.1}x), medians of {} rounds",
            bake / relight,
            args.rounds
        );
        sizes.push(serde_json::json!({"size": size, "relight_ms": relight, "rebake_ms": bake}));
    }

    let mut scene = base;
    let budget = scene.settings.bake.relights_per_frame.max(1);
    let size = (args.width, args.height);
    let target = OffscreenTarget::new(&gpu.device, size);
    let mut renderer = scene_renderer(&gpu, &scene, target.format)?;
    for _ in 0..args.warmup.max(1) {
        bench_frame(&gpu, &mut renderer, &mut scene, args.camera.as_deref(), &target)?;
    }
    let camera = |scene: &Scene| {
        camera_view(scene, args.camera.as_deref(), 1.0)
            .map(|v| v.position)
            .unwrap_or_default()
    };
    let mut schedule = RelightSchedule::new(&renderer, &scene.world, &scene.settings);
    let moving = scene
        .world
        .query::<&engine::components::DayCycle>()
        .iter()
        .next()
        .is_some();
    if !moving {
        println!(
            "{}: no day cycle, the sun stands still (nothing to relight)",
            path.display()
        );
    }
    let (mut on, mut off) = (Vec::new(), Vec::new());
    for round in 0..args.rounds * 2 {
        let relighting = round % 2 == 0;
        scene.settings.bake.relights_per_frame = if relighting { budget } else { 0 };
        for _ in 0..args.frames {
            // bench_frame advances the day by a 60 Hz frame, as play does.
            let start = Instant::now();
            schedule.run(&mut renderer, &gpu, scene.by_ref(), camera(&scene))?;
            bench_frame(&gpu, &mut renderer, &mut scene, args.camera.as_deref(), &target)?;
            let ms = start.elapsed().as_secs_f64() * 1e3;
            if relighting {
                on.push(ms)
            } else {
                off.push(ms)
            }
        }
    }
    let max = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
    let (on_max, off_max) = (max(&on), max(&off));
    let (on_median, off_median) = (
        median(&mut on).unwrap_or(f64::NAN),
        median(&mut off).unwrap_or(f64::NAN),
    );
    println!(
        "sun moving, relighting on ({budget} a frame): frame median {on_median:.2} ms, largest {on_max:.2} ms ({} frames, {} relights)",
        on.len(),
        schedule.relights_done
    );
    println!(
        "sun moving, relighting off:            frame median {off_median:.2} ms, largest {off_max:.2} ms ({} frames)",
        off.len()
    );
    let report = serde_json::json!({
        "scene": path.display().to_string(),
        "adapter": gpu.info.name,
        "width": size.0, "height": size.1, "probes": probes.len(),
        "per_probe": sizes,
        "relights_per_frame": budget, "relights": schedule.relights_done, "day_cycle": moving,
        "relighting": {"frame_ms_median": on_median, "frame_ms_max": on_max, "frames": on.len()},
        "not_relighting": {"frame_ms_median": off_median, "frame_ms_max": off_max, "frames": off.len()},
    });
    if let Some(out) = &args.json {
        std::fs::write(out, serde_json::to_string_pretty(&report)? + "\n")
            .with_context(|| format!("writing {}", out.display()))?;
        println!("wrote {}", out.display());
    }
    Ok(())
}

/// What judging a scene's bakes costs (`engine::render::probes::key`): medians in ms.
pub(super) struct JudgeTimes {
    /// Every probe's both keys judged from nothing (`BakeJudge::new`), as at load, the
    /// rooms already found (the frames need them anyway).
    pub load_ms: f64,
    /// Every probe's surface key after a switch, judged with the results kept from the
    /// judgement before (as play's re-baker and the editor judge).
    pub switch_ms: f64,
    /// The same from nothing: what the judgement after a switch cost before results were
    /// kept.
    pub switch_unkept_ms: f64,
    /// Finding the rooms' openings again after the switch (the frame needs them too).
    pub rooms_ms: f64,
    /// Draws tested against a bake's depths per judgement after a switch (median), of
    /// the static draws times the probes.
    pub tested_per_switch: usize,
    /// The most probes a switch made stale.
    pub stale: usize,
    pub judgements: usize,
}

/// Times `judgements` judgements of `scene`'s bakes (bound in `renderer`, with their
/// depths) at load and after each switch of `toggle` (to its state and back, in turn;
/// without one, the judgement after no change).
pub(super) fn judge_times(
    renderer: &mut Renderer,
    scene: &mut Scene,
    toggle: Option<(engine::hecs::Entity, usize, usize)>,
    judgements: usize,
) -> Result<JudgeTimes> {
    use engine::render::probes::key::{BakeJudge, BakeKey};
    use engine::render::probes::seen_memo::SeenMemo;
    let probes = engine::components::scene_probes(&scene.world);
    let seen: Vec<_> = probes
        .iter()
        .map(|(e, p)| {
            renderer
                .seen(*e)
                .cloned()
                .ok_or_else(|| anyhow!("probe `{}` has no finished bake", p.name))
        })
        .collect::<Result<_>>()?;
    let mut memo = SeenMemo::default();
    let keys = |judge: &BakeJudge, memo: Option<&mut SeenMemo>| -> Vec<BakeKey> {
        match memo {
            Some(memo) => (probes.iter().zip(&seen))
                .map(|((e, p), s)| judge.key_remembering((*e, p), s, memo))
                .collect(),
            None => probes.iter().zip(&seen).map(|((_, p), s)| judge.key(p, s)).collect(),
        }
    };
    let rooms = renderer.bake_rooms(scene.by_ref()).clone();
    let bound: Vec<u64> = keys(&BakeJudge::surface_only(scene.by_ref(), &rooms), Some(&mut memo))
        .iter()
        .map(|k| k.surface)
        .collect();
    let (mut load_ms, mut switch_ms, mut unkept_ms, mut rooms_ms, mut tested) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut stale = 0;
    for i in 0..judgements {
        let rooms = renderer.bake_rooms(scene.by_ref()).clone();
        let start = Instant::now();
        std::hint::black_box(keys(&BakeJudge::new(scene.by_ref(), &rooms), None));
        load_ms.push(start.elapsed().as_secs_f64() * 1e3);

        if let Some((entity, to, back)) = toggle {
            engine::systems::set_switch(&mut scene.world, entity, if i % 2 == 0 { to } else { back });
        }
        engine::systems::propagate_transforms(&mut scene.world);
        let start = Instant::now();
        let rooms = renderer.bake_rooms(scene.by_ref()).clone();
        rooms_ms.push(start.elapsed().as_secs_f64() * 1e3);
        let before = memo.tested;
        let start = Instant::now();
        let judge = BakeJudge::surface_only(scene.by_ref(), &rooms);
        let now = keys(&judge, Some(&mut memo));
        switch_ms.push(start.elapsed().as_secs_f64() * 1e3);
        tested.push((memo.tested - before) as f64);
        let start = Instant::now();
        let unkept = keys(&BakeJudge::surface_only(scene.by_ref(), &rooms), None);
        unkept_ms.push(start.elapsed().as_secs_f64() * 1e3);
        anyhow::ensure!(
            now == unkept,
            "the judgement with kept results differs from one from nothing"
        );
        stale = stale.max(now.iter().zip(&bound).filter(|(k, b)| k.surface != **b).count());
    }
    let med = |v: &mut Vec<f64>| median(v).unwrap_or(f64::NAN);
    Ok(JudgeTimes {
        load_ms: med(&mut load_ms),
        switch_ms: med(&mut switch_ms),
        switch_unkept_ms: med(&mut unkept_ms),
        rooms_ms: med(&mut rooms_ms),
        tested_per_switch: med(&mut tested) as usize,
        stale,
        judgements,
    })
}

impl JudgeTimes {
    pub(super) fn json(&self) -> serde_json::Value {
        serde_json::json!({
            "judge_at_load_ms_median": self.load_ms,
            "judge_after_switch_ms_median": self.switch_ms,
            "judge_after_switch_from_nothing_ms_median": self.switch_unkept_ms,
            "rooms_after_switch_ms_median": self.rooms_ms,
            "draws_tested_after_switch_median": self.tested_per_switch,
            "stale_after_switch": self.stale,
            "judgements": self.judgements,
        })
    }
}

/// `game bench --judge`: how long the one judgement of bakes (`engine::render::probes::key`)
/// takes for the scene's probes, against the bakes' own seen depths (baked or loaded
/// first): at load and after a switch (`JudgeTimes`; with `--switch`, that switch to its
/// state and back in turn). Medians of `--rounds` x `--frames` judgements.
pub(super) fn bench_judge(args: &BenchArgs) -> Result<()> {
    let path = scene_path(&args.scene)?;
    let mut scene = load_scene(&path, &args.settings.overrides)?;
    let gpu = Gpu::headless()?;
    let mut renderer = scene_renderer(&gpu, &scene, OffscreenTarget::FORMAT)?;
    let toggle = bench_toggle(&scene, args.switch.as_deref())?;
    let times = judge_times(
        &mut renderer,
        &mut scene,
        toggle,
        (args.rounds * args.frames).max(1) as usize,
    )?;
    let probes = engine::components::scene_probes(&scene.world).len();
    let statics = scene
        .world
        .query::<(&engine::components::MeshHandle, Option<&engine::components::Mobility>)>()
        .iter()
        .filter(|(_, m)| m.copied().unwrap_or_default() == engine::components::Mobility::Static)
        .count();
    println!(
        "{}: {probes} probes, {statics} static draws: judging every bake at load {:.2} ms, after a switch {:.2} ms \
         ({} draws tested; {:.2} ms from nothing; finding the rooms again {:.2} ms) (medians of {} judgements){}",
        path.display(),
        times.load_ms,
        times.switch_ms,
        times.tested_per_switch,
        times.switch_unkept_ms,
        times.rooms_ms,
        times.judgements,
        match &args.switch {
            Some(s) => format!("; --switch {s} makes {} of {probes} probes stale", times.stale),
            None => String::new(),
        }
    );
    let mut report = serde_json::json!({
        "scene": path.display().to_string(),
        "probes": probes,
        "static_draws": statics,
        "switch": args.switch,
    });
    if let (Some(report), serde_json::Value::Object(times)) = (report.as_object_mut(), times.json()) {
        report.extend(times);
    }
    if let Some(out) = &args.json {
        std::fs::write(out, serde_json::to_string_pretty(&report)? + "\n")
            .with_context(|| format!("writing {}", out.display()))?;
        println!("wrote {}", out.display());
    }
    Ok(())
}
