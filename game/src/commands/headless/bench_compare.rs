//! `game bench --compare KIND`: several configurations of one scene (techniques on and
//! off, probe counts, mesh subdivisions) rendered in turn, round by round, each with its
//! own scene copy and renderer, and their medians and ratios. Input: the bench's
//! arguments and the comparison; output: a table and JSON.

use super::bench_rounds::{median, run_rounds, write_report, RoundConfig, Samples};
use crate::app::session::load_scene;
use crate::BenchArgs;
use anyhow::{Context, Result};
use engine::gpu::Gpu;
use engine::render::target::OffscreenTarget;
use engine::render::Renderer;
use engine::scene::Scene;
use engine::settings::{Named, ReflectionPreset, ShadowMode};
use std::collections::BTreeMap;
use std::path::Path;

/// One configuration of a comparison: its own scene copy, renderer and samples.
pub(super) struct BenchConfig {
    label: String,
    mode: &'static str,
    subdivision: u32,
    triangles: usize,
    scene: Scene,
    renderer: Renderer,
    samples: Samples,
    /// Per pass, the median of `samples.gpu_ms` (filled after the runs).
    gpu_median: BTreeMap<String, f64>,
}

impl RoundConfig for BenchConfig {
    fn parts(&mut self) -> (&mut Renderer, &mut Scene, &mut Samples) {
        (&mut self.renderer, &mut self.scene, &mut self.samples)
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum BenchMode {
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
    /// The camera view at 1, 2 or 4 samples per pixel.
    Msaa(u32),
    /// The scene drawn at this fraction of the output's size (`render.scale`).
    Scale(f32),
    /// Four lamps added to the room ([`add_lamps`]), `shadowed` of them with cube shadow
    /// maps; `kept`: unchanged faces kept from the frame before (`shadows.keep_unchanged`).
    Lamps {
        shadowed: u32,
        kept: bool,
    },
    /// The reflection room's mirror floor and the wall mirrors of [`BENCH_MIRRORS`] at
    /// indices `walls` as further reflectors, with `budget` planar views
    /// (`reflections.planar_views`).
    Mirrors {
        walls: &'static [usize],
        budget: u32,
    },
}

/// Wall mirrors [`BenchMode::Mirrors`] adds to the reflection room (10 x 4 x 10 m, the
/// camera at its south end looking north): (name, centre, rotation in degrees). The
/// north and side ones face the camera's view; the south one hangs behind the camera.
const BENCH_MIRRORS: [(&str, [f32; 3], [f32; 3]); 4] = [
    ("mirror_north", [0.0, 1.8, -4.99], [90.0, 0.0, 0.0]),
    ("mirror_east", [4.99, 1.8, -2.0], [0.0, 0.0, 90.0]),
    ("mirror_west", [-4.99, 1.8, -2.0], [0.0, 0.0, -90.0]),
    ("mirror_south", [0.0, 1.8, 4.99], [-90.0, 0.0, 0.0]),
];

/// Adds the wall mirrors of [`BENCH_MIRRORS`] at indices `walls` to the reflection
/// room's file: 3 x 2 m polished metal panels, planar reflectors at the floor's scale.
fn add_mirrors(file: &mut engine::scene::SceneFile, walls: &[usize]) {
    use engine::assets::primitives::Primitive;
    use engine::scene::{EntityDesc, MaterialDesc, MeshSource};
    for (name, at, rotation) in walls.iter().map(|i| BENCH_MIRRORS[*i]) {
        let mut mirror = EntityDesc::new(name);
        mirror.transform.translation = at;
        mirror.transform.rotation_deg = rotation;
        mirror.transform.scale = [3.0, 1.0, 2.0];
        mirror.mesh = Some(MeshSource::Primitive(Primitive::Plane));
        mirror.material = Some(MaterialDesc {
            base_color: Some([0.9, 0.9, 0.92, 1.0]),
            metallic: Some(1.0),
            roughness: Some(0.02),
            ..Default::default()
        });
        mirror.planar_reflector = Some(engine::components::PlanarReflector { resolution_scale: 0.5 });
        file.entities.push(mirror);
    }
}

/// The scene of one configuration: the file at `path` (with the mirrors a
/// [`BenchMode::Mirrors`] adds), with `overrides`.
fn load_config_scene(path: &Path, overrides: &[String], mode: BenchMode) -> Result<Scene> {
    let BenchMode::Mirrors { walls, .. } = mode else {
        return load_scene(path, overrides);
    };
    let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let mut file = engine::scene::parse_scene(path, &text)?;
    add_mirrors(&mut file, walls);
    let mut scene = Scene::from_file(path, &file)?;
    scene.settings.apply_overrides(overrides)?;
    Ok(scene)
}

/// Lamps [`BenchMode::Lamps`] adds: four, under the ceiling of the bench room (10 x 4 x
/// 10 m), each reaching most of it.
const BENCH_LAMPS: [[f32; 3]; 4] = [[-2.5, 3.2, -2.5], [2.5, 3.2, -2.5], [-2.5, 3.2, 2.5], [2.5, 3.2, 2.5]];

/// Spawns [`BENCH_LAMPS`] into `scene`: point lights of range 8 m without LC shadows
/// (they stand inside the room's probe box).
fn add_lamps(scene: &mut Scene) {
    use engine::components::{GlobalTransform, Light, LightKind, Name, Transform};
    for (i, at) in BENCH_LAMPS.iter().enumerate() {
        let transform = Transform {
            translation: (*at).into(),
            ..Default::default()
        };
        let light = Light {
            kind: LightKind::Point { range: 8.0 },
            color: [1.0, 0.85, 0.7],
            intensity: 3.0,
            softness: 0.0,
            lc_shadows: false,
        };
        scene.world.spawn((
            Name(format!("bench_lamp_{i}")),
            transform,
            GlobalTransform(transform.matrix()),
            light,
        ));
    }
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
            BenchMode::Msaa(1) => "msaa 1",
            BenchMode::Msaa(2) => "msaa 2",
            BenchMode::Msaa(_) => "msaa 4",
            BenchMode::Scale(s) if s >= 1.0 => "scale 1.0",
            BenchMode::Scale(s) if s >= 0.75 => "scale 0.75",
            BenchMode::Scale(_) => "scale 0.5",
            BenchMode::Lamps { shadowed: 0, .. } => "lamps 0",
            BenchMode::Lamps { shadowed: 1, .. } => "lamps 1",
            BenchMode::Lamps { kept: true, .. } => "lamps 4",
            BenchMode::Lamps { kept: false, .. } => "lamps 4 redrawn",
            BenchMode::Mirrors { walls: [], .. } => "mirrors 1",
            BenchMode::Mirrors { walls: [0], .. } => "mirrors 2",
            BenchMode::Mirrors {
                walls: [_, _, _],
                budget: 2,
            } => "mirrors 4 budget 2",
            BenchMode::Mirrors { walls: [_, _, _], .. } => "mirrors 4 budget 4",
            BenchMode::Mirrors { .. } => "mirrors 2 + 1 behind",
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
            BenchMode::Msaa(samples) => s.msaa = samples,
            BenchMode::Scale(scale) => s.render.scale = scale,
            BenchMode::Lamps { shadowed, kept } => {
                s.shadows.point_lights = shadowed;
                s.shadows.keep_unchanged = kept;
                add_lamps(scene);
            }
            // The mirrors were added to the file (`load_config_scene`).
            BenchMode::Mirrors { budget, .. } => s.reflections.planar_views = budget,
        }
    }
}

/// `game bench --compare KIND`, configurations interleaved round by round so machine
/// noise hits them alike; animations (the sun's `spin`) advance every frame.
/// - `shadows`: LC shadows against a shadow map of the whole static shell re-rendered
///   every frame, and against no shadows, with the shell at 1x, 4x and 16x its triangles;
///   then four lamps added, 0, 1 and 4 of them with cube shadow maps (kept while nothing
///   in them moves), and 4 drawn every frame.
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
        crate::Compare::Msaa => (
            "default.ron",
            &[BenchMode::Msaa(1), BenchMode::Msaa(2), BenchMode::Msaa(4)],
        ),
        crate::Compare::Scale => (
            "default.ron",
            &[BenchMode::Scale(1.0), BenchMode::Scale(0.75), BenchMode::Scale(0.5)],
        ),
        // Several scenes, not several configurations of one: its own module.
        crate::Compare::World => return super::bench_world::bench_world(args),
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
        crate::Compare::Probes | crate::Compare::World | crate::Compare::Msaa | crate::Compare::Scale => &[(0, 1)],
    };
    let mut plan: Vec<((u32, u32), BenchMode)> = subdivisions
        .iter()
        .flat_map(|&level| modes.iter().map(move |&mode| (level, mode)))
        .collect();
    if kind == crate::Compare::Shadows {
        // Lamps at the shell's own triangles: 0, 1 and 4 with cube maps, and 4 drawn
        // every frame.
        for (shadowed, kept) in [(0, true), (1, true), (4, true), (4, false)] {
            plan.push(((0, 1), BenchMode::Lamps { shadowed, kept }));
        }
    }
    if kind == crate::Compare::Reflections {
        // 1, 2 and 4 mirrors in view, at the default budget of 2 views and above it, and
        // a mirror behind the camera (it must cost nothing), at the shell's triangles.
        let walls: [(&'static [usize], u32); 5] = [(&[], 2), (&[0], 2), (&[0, 1, 2], 2), (&[0, 1, 2], 4), (&[0, 3], 4)];
        for (walls, budget) in walls {
            plan.push(((0, 1), BenchMode::Mirrors { walls, budget }));
        }
    }
    for ((level, subdivision), mode) in plan {
        {
            let mut scene = load_config_scene(&path, &args.settings.overrides, mode)?;
            scene.settings.profiling = true;
            mode.apply(&mut scene);
            let triangles = subdivide_static_meshes(&mut scene, level);
            let mut renderer = Renderer::new(&gpu, target.format, &scene.settings)?;
            renderer.bake_probes(&gpu, scene.by_ref(), |_, _, _| {})?;
            configs.push(BenchConfig {
                label: format!("{} x{subdivision}", mode.name()),
                mode: mode.name(),
                subdivision,
                triangles,
                scene,
                renderer,
                samples: Samples::default(),
                gpu_median: BTreeMap::new(),
            });
        }
    }
    run_rounds(&gpu, &target, args, &mut configs)?;

    let mut rows = Vec::new();
    let mut medians = BTreeMap::new();
    for c in configs.iter_mut() {
        let frame = median(&mut c.samples.frame_ms).unwrap_or(f64::NAN);
        let bytes = c.samples.shadow_bytes.iter().copied().max().unwrap_or(0);
        medians.insert((c.mode, c.subdivision), frame);
        c.gpu_median = c
            .samples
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
        let last = &c.samples.last;
        let shadow_draws = last
            .draws
            .iter()
            .find(|(pass, _)| *pass == engine::render::shadow_map::ShadowMapPass::NAME)
            .map(|(_, d)| *d)
            .unwrap_or_default();
        println!(
            "{:<20} {:>8} tris  frame {:>8.2} ms  shadow writes {:>6.1} MB/frame  layers drawn {} kept {}  shadow casters listed {} culled {} drawn {}  gpu {:?}",
            c.label,
            c.triangles,
            frame,
            bytes as f64 / 1e6,
            last.shadow.layers_rendered,
            last.shadow.layers_kept,
            shadow_draws.submitted,
            shadow_draws.culled,
            last.shadow.draws_submitted,
            passes
        );
        // The planar views: each one's texels and draws, and the pass's medians per view.
        let planar = &last.planar_views;
        let planar_name = engine::render::planar::PlanarReflectionPass::NAME;
        let cpu_planar = c.samples.cpu_ms.get_mut(planar_name).and_then(|v| median(v));
        let gpu_planar = c.gpu_median.get(planar_name).copied();
        let per_view = |ms: Option<f64>| ms.map(|ms| ms / planar.len().max(1) as f64);
        if !planar.is_empty() {
            let views: Vec<String> = planar
                .iter()
                .map(|v| format!("{}x{} texels {} draws", v.texels.0, v.texels.1, v.draws.submitted))
                .collect();
            println!(
                "{:<20} planar views {}: {}; per view CPU {:.3} ms GPU {}",
                "",
                planar.len(),
                views.join(", "),
                per_view(cpu_planar).unwrap_or(f64::NAN),
                per_view(gpu_planar).map_or("-".to_string(), |ms| format!("{ms:.3} ms"))
            );
        }
        let planar_views: Vec<serde_json::Value> = planar
            .iter()
            .map(|v| {
                serde_json::json!({
                    "layer": v.layer, "texels": [v.texels.0, v.texels.1], "weight": v.weight,
                    "draws": { "submitted": v.draws.submitted, "culled": v.draws.culled },
                })
            })
            .collect();
        rows.push(serde_json::json!({
            "planar_views": planar_views,
            "planar_ms_per_view": { "cpu": per_view(cpu_planar), "gpu": per_view(gpu_planar) },
            "config": c.label, "mode": c.mode, "subdivision": c.subdivision, "static_triangles": c.triangles,
            "frame_ms_median": frame, "frames": c.samples.frame_ms.len(), "shadow_bytes_per_frame": bytes,
            "shadow_layers": { "rendered": last.shadow.layers_rendered, "kept": last.shadow.layers_kept },
            "shadow_draws": { "listed": shadow_draws.submitted, "culled": shadow_draws.culled, "drawn": last.shadow.draws_submitted },
            "gpu_ms_median": passes, "probes": probes,
            "shader_variants": { "in_use": c.samples.last.variants_in_use, "pipelines_built": variants.pipelines, "build_ms": variants.build_ms },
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
            put("lamps 1 / lamps 0".into(), ratio(("lamps 1", 1), ("lamps 0", 1)));
            put("lamps 4 / lamps 0".into(), ratio(("lamps 4", 1), ("lamps 0", 1)));
            put(
                "lamps 4 redrawn / lamps 4".into(),
                ratio(("lamps 4 redrawn", 1), ("lamps 4", 1)),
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
            for (a, b) in [
                ("mirrors 2", "mirrors 1"),
                ("mirrors 4 budget 2", "mirrors 2"),
                ("mirrors 4 budget 4", "mirrors 4 budget 2"),
                ("mirrors 2 + 1 behind", "mirrors 2"),
            ] {
                put(format!("{a} / {b}"), ratio((a, 1), (b, 1)));
            }
        }
        crate::Compare::World => {}
        crate::Compare::Msaa | crate::Compare::Scale => {
            // Each configuration against the first: the frame, and the forward pass alone.
            let forward = |mode: &str| forward_median(&configs, mode);
            let (base, others) = modes.split_first().expect("a comparison has configurations");
            for other in others {
                let (a, b) = (other.name(), base.name());
                put(format!("{a} / {b}"), ratio((a, 1), (b, 1)));
                put(format!("forward: {a} / {b}"), forward(a) / forward(b));
            }
        }
        crate::Compare::Probes => {
            put(
                "all probes / 2 probes".into(),
                ratio(("all probes", 1), ("2 probes", 1)),
            );
            let forward = |mode: &str| forward_median(&configs, mode);
            put(
                "forward: all probes / 2 probes".into(),
                forward("all probes") / forward("2 probes"),
            );
        }
    }
    write_report(args, &gpu, Some(&path), rows, ratios)
}

/// The forward pass's median GPU time of the configuration `mode` (NaN without one).
fn forward_median(configs: &[BenchConfig], mode: &str) -> f64 {
    configs
        .iter()
        .find(|c| c.mode == mode)
        .and_then(|c| c.gpu_median.get(engine::render::forward::ForwardPass::NAME).copied())
        .unwrap_or(f64::NAN)
}

/// Replaces the scene's probes (in name order) by `groups` probes, each covering the
/// space of a run of neighbours: its proxy and influence boxes the bounds of theirs, baked
/// at the centre of its proxy, with the first one's blend margin and resolution. The
/// geometry stays as it is: `--compare probes` sets the probe count against the cost.
pub(super) fn merge_probes(scene: &mut Scene, groups: usize) {
    use engine::components::{OrientedBox, ReflectionProbe};
    use engine::glam::{Quat, Vec3};
    let probes = engine::components::scene_probes(&scene.world);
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

/// Splits every triangle of the static entities' meshes into 4^`levels` (benchmarks
/// of cost against triangle count). Returns the static triangle count after.
pub(super) fn subdivide_static_meshes(scene: &mut Scene, levels: u32) -> usize {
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
