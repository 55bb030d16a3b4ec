//! The bake key against the bake itself. For many random edits of a scene — every kind
//! of field of lights, materials, probes, switch states, transforms and settings,
//! including ones that must not matter (exposure, tone mapping, dynamic entities,
//! cameras) — each probe is baked before and after on the GPU, and the judgement of its
//! old bake must say "stale" exactly when the new bake's bytes differ. Run on Frost Hall
//! and on generated rooms; the hand-picked field hash the engine used before fails the
//! same test (it judges a changed bake current).

use engine::components::scene_probes;
use engine::components::{
    Camera, GlobalTransform, Hidden, Light, LightKind, Material, MeshHandle, Mobility, ReflectionProbe, ShadowRole,
    Switchable, Transform,
};
use engine::glam::Quat;
use engine::hecs::Entity;
use engine::render::probes::atlas::ProbeFormats;
use engine::render::probes::{
    key::{BakeJudge, Fnv},
    seen::SeenDistances,
};
use engine::render::rooms::{KeptRoomGraph, RoomGraph};
use engine::render::target::OffscreenTarget;
use engine::render::{ProbeTexture, Renderer};
use engine::scene::Scene;
use engine::settings::{Kind, SETTINGS};
use scene_tests::require_gpu;
use scene_tests::rooms::{frost_hall, generated, row_of_rooms, Rng};

/// Each probe's bake: its cubes' bytes and what its bake point saw.
struct Baked {
    /// All of it: radiance, transmittance, surface bake.
    bytes: Vec<Vec<u8>>,
    /// What the surface key judges: the transmittance and the surface bake.
    surface_bytes: Vec<Vec<u8>>,
    seen: Vec<SeenDistances>,
    /// The atlas's formats (what `bake.format` stands for on this adapter).
    formats: ProbeFormats,
}

fn bake(gpu: &engine::gpu::Gpu, scene: &Scene) -> Baked {
    let mut renderer = Renderer::new(gpu, OffscreenTarget::FORMAT, &scene.settings).unwrap();
    let probes = renderer.configure_probes(gpu, &scene.world, &scene.settings);
    renderer.bake_probes(gpu, scene.by_ref(), |_, _, _| {}).unwrap();
    let mut out = Baked {
        bytes: Vec::new(),
        surface_bytes: Vec::new(),
        seen: Vec::new(),
        formats: renderer.probe_atlas().formats,
    };
    for (entity, _) in &probes {
        let slot = renderer.probe_atlas().slot(*entity).unwrap();
        let mut surface = Vec::new();
        let transmittance = renderer
            .probe_atlas()
            .download(gpu, slot, ProbeTexture::Transmittance)
            .unwrap();
        for cube in std::iter::once(transmittance).chain(renderer.probe_atlas().surface.download(gpu, slot).unwrap()) {
            for level in cube.levels {
                surface.extend_from_slice(&level);
            }
        }
        let mut bytes = Vec::new();
        for level in renderer
            .probe_atlas()
            .download(gpu, slot, ProbeTexture::Radiance)
            .unwrap()
            .levels
        {
            bytes.extend_from_slice(&level);
        }
        bytes.extend_from_slice(&surface);
        out.bytes.push(bytes);
        out.surface_bytes.push(surface);
        out.seen.push(renderer.seen(*entity).unwrap().clone());
    }
    out
}

/// A way of judging bakes: the key of each probe of `scene` judged against `seen`, and
/// what of the bake it judges.
type Judgement = fn(&Scene, &[SeenDistances]) -> Vec<u64>;

/// What a key judges: the surface key the transmittance and surface bake, the light key
/// (and the hand-picked hash) everything, the radiance included.
#[derive(Clone, Copy, Debug)]
enum Judged {
    Surface,
    Everything,
}

fn engine_keys(scene: &Scene, seen: &[SeenDistances]) -> Vec<engine::render::probes::key::BakeKey> {
    let mut rooms = KeptRoomGraph::default();
    let rooms = rooms.for_bakes(scene.by_ref());
    let judge = BakeJudge::new(scene.by_ref(), rooms);
    scene_probes(&scene.world)
        .iter()
        .zip(seen)
        .map(|((_, p), s)| judge.key(p, s))
        .collect()
}

fn engine_surface_judgement(scene: &Scene, seen: &[SeenDistances]) -> Vec<u64> {
    engine_keys(scene, seen).iter().map(|k| k.surface).collect()
}

fn engine_light_judgement(scene: &Scene, seen: &[SeenDistances]) -> Vec<u64> {
    engine_keys(scene, seen).iter().map(|k| k.light).collect()
}

/// What the edit did, for the report.
struct Edit {
    what: String,
}

fn mesh_entities(scene: &Scene) -> Vec<(Entity, Mobility)> {
    let mut out: Vec<(Entity, Mobility)> = scene
        .world
        .query::<(Entity, &MeshHandle, Option<&Mobility>)>()
        .iter()
        .map(|(e, _, m)| (e, m.copied().unwrap_or_default()))
        .collect();
    out.sort_by_key(|(e, _)| e.to_bits());
    out
}

fn name_of(scene: &Scene, e: Entity) -> String {
    scene
        .world
        .get::<&engine::components::Name>(e)
        .map(|n| n.0.clone())
        .unwrap_or_else(|_| format!("{e:?}"))
}

fn sorted<Q: engine::hecs::Query>(scene: &Scene) -> Vec<Entity> {
    let mut v: Vec<Entity> = scene.world.query::<(Entity, Q)>().iter().map(|(e, _)| e).collect();
    v.sort_by_key(|e| e.to_bits());
    v
}

/// One random edit of `scene`, of the kind `kind` picks.
fn edit(scene: &mut Scene, rng: &mut Rng, kind: usize) -> Edit {
    let what = match kind {
        // A light's field.
        0 => {
            let lights = sorted::<&Light>(scene);
            let e = lights[rng.below(lights.len())];
            let name = name_of(scene, e);
            let world = &mut scene.world;
            let mut light = world.get::<&mut Light>(e).unwrap();
            let field = rng.below(7);
            match field {
                0 => {
                    let c = rng.below(3);
                    light.color[c] = (light.color[c] * rng.factor()).max(0.05);
                    format!("light {name}: color[{c}]")
                }
                1 => {
                    light.intensity *= rng.factor();
                    format!("light {name}: intensity")
                }
                2 => {
                    light.softness = light.softness * rng.factor() + rng.range(0.3, 2.0);
                    format!("light {name}: softness")
                }
                3 => {
                    light.lc_shadows = !light.lc_shadows;
                    format!("light {name}: lc_shadows")
                }
                4 => {
                    match &mut light.kind {
                        LightKind::Directional => light.kind = LightKind::Point { range: 12.0 },
                        LightKind::Point { range } => *range *= rng.factor(),
                        LightKind::Spot { outer_deg, .. } => *outer_deg = (*outer_deg * rng.factor()).min(80.0),
                    }
                    format!("light {name}: kind parameters")
                }
                5 => {
                    drop(light);
                    let axis = rng.offset(1.0);
                    let angle = rng.range(0.1, 0.4);
                    let mut t = world.get::<&mut Transform>(e).unwrap();
                    t.rotation = Quat::from_axis_angle(axis, angle) * t.rotation;
                    format!("light {name}: rotation")
                }
                _ => {
                    drop(light);
                    let by = {
                        let size = rng.range(0.3, 1.5);
                        rng.offset(size)
                    };
                    world.get::<&mut Transform>(e).unwrap().translation += by;
                    format!("light {name}: translation")
                }
            }
        }
        // A material field of a mesh entity (static or dynamic).
        1 => {
            let meshes = mesh_entities(scene);
            let (e, mobility) = meshes[rng.below(meshes.len())];
            let name = name_of(scene, e);
            let mut m = scene.world.get::<&mut Material>(e).unwrap();
            let field = rng.below(10);
            let label = match field {
                0 => {
                    let c = rng.below(3);
                    m.base_color[c] = (m.base_color[c] * rng.factor()).clamp(0.02, 1.0);
                    if m.base_color[c] < 0.03 {
                        m.base_color[c] = 0.5;
                    }
                    format!("base_color[{c}]")
                }
                1 => {
                    m.metallic = 1.0 - m.metallic.clamp(0.0, 1.0) * 0.5;
                    "metallic".into()
                }
                2 => {
                    m.roughness = (1.0 - m.roughness).clamp(0.05, 0.95);
                    "roughness".into()
                }
                3 => {
                    let c = rng.below(3);
                    m.emissive[c] += rng.range(0.5, 2.0);
                    format!("emissive[{c}]")
                }
                4 => {
                    m.normal_scale *= rng.factor();
                    "normal_scale".into()
                }
                5 => {
                    m.transmission = if m.transmission > 0.5 { 0.0 } else { 0.8 };
                    "transmission".into()
                }
                6 => {
                    m.ior *= rng.factor();
                    "ior".into()
                }
                7 => {
                    m.dispersion += rng.range(0.05, 0.2);
                    "dispersion".into()
                }
                8 => {
                    m.world_uv_tile = if m.world_uv_tile > 0.0 { 0.0 } else { 1.5 };
                    "world_uv_tile".into()
                }
                _ => {
                    m.double_sided = !m.double_sided;
                    "double_sided".into()
                }
            };
            format!("material of {name} ({mobility:?}): {label}")
        }
        // A transform of a mesh entity (static or dynamic).
        2 => {
            let meshes = mesh_entities(scene);
            let (e, mobility) = meshes[rng.below(meshes.len())];
            let name = name_of(scene, e);
            let mut t = scene.world.get::<&mut Transform>(e).unwrap();
            let label = match rng.below(3) {
                0 => {
                    t.translation += {
                        let size = rng.range(0.2, 1.0);
                        rng.offset(size)
                    };
                    "translation"
                }
                1 => {
                    t.rotation = Quat::from_axis_angle(rng.offset(1.0), rng.range(0.2, 0.6)) * t.rotation;
                    "rotation"
                }
                _ => {
                    t.scale *= rng.factor();
                    "scale"
                }
            };
            format!("transform of {name} ({mobility:?}): {label}")
        }
        // A switchable to another state.
        3 => {
            let switches = sorted::<&Switchable>(scene);
            if switches.is_empty() {
                return edit(scene, rng, 2);
            }
            let e = switches[rng.below(switches.len())];
            let name = name_of(scene, e);
            let s = (*scene.world.get::<&Switchable>(e).unwrap()).clone();
            let next = (s.current + 1 + rng.below(s.states.len() - 1)) % s.states.len();
            engine::systems::set_switch(&mut scene.world, e, next);
            format!("switch {name} to {}", s.states[next].name)
        }
        // A probe's field.
        4 => {
            let probes = sorted::<&ReflectionProbe>(scene);
            let e = probes[rng.below(probes.len())];
            let mut p = scene.world.get::<&mut ReflectionProbe>(e).unwrap();
            let name = p.name.clone();
            let label = match rng.below(5) {
                0 => {
                    p.bake_position += {
                        let size = rng.range(0.1, 0.4);
                        rng.offset(size)
                    };
                    "bake_position"
                }
                1 => {
                    p.proxy.center += {
                        let size = rng.range(0.1, 0.4);
                        rng.offset(size)
                    };
                    "proxy.center"
                }
                2 => {
                    p.proxy.size *= rng.range(1.05, 1.2);
                    "proxy.size"
                }
                3 => {
                    p.influence.size *= rng.factor();
                    "influence.size"
                }
                _ => {
                    p.blend_margin *= rng.factor();
                    "blend_margin"
                }
            };
            format!("probe {name}: {label}")
        }
        // A setting, to another valid value.
        5 => {
            let s = &SETTINGS[rng.below(SETTINGS.len())];
            let settings = &mut scene.settings;
            match &s.kind {
                Kind::Bool { get, set } => set(settings, !get(settings)),
                Kind::Choice { names, get, set } => {
                    let names = names();
                    let now = get(settings);
                    let others: Vec<&str> = names.iter().copied().filter(|n| Some(*n) != now).collect();
                    set(settings, others[rng.below(others.len())]).unwrap();
                }
                _ => {
                    let value = s.value(settings);
                    let parts: Vec<String> = value
                        .split(',')
                        .map(|v| match v.trim().parse::<f32>() {
                            Ok(x) if x > 0.0 => format!("{}", (x * rng.factor()).min(60.0)),
                            Ok(_) => "0.5".to_string(),
                            Err(_) => v.to_string(),
                        })
                        .collect();
                    let _ = s.apply(settings, &parts.join(","));
                }
            }
            format!("setting {}", s.key)
        }
        // An opening closed (or narrowed): a static mesh entity moved and scaled so its
        // box covers one of the rooms' openings.
        7 => {
            let graph = RoomGraph::build(&scene.world, &scene.assets);
            let statics: Vec<Entity> = mesh_entities(scene)
                .into_iter()
                .filter(|(_, m)| *m == Mobility::Static)
                .map(|(e, _)| e)
                .collect();
            if graph.openings.is_empty() || statics.is_empty() {
                return edit(scene, rng, 2);
            }
            let opening = graph.openings[rng.below(graph.openings.len())];
            let e = statics[rng.below(statics.len())];
            let name = name_of(scene, e);
            let local = scene.assets.mesh(*scene.world.get::<&MeshHandle>(e).unwrap()).bounds;
            let size = (local.max - local.min).max(engine::glam::Vec3::splat(1e-3));
            // The opening's box is a cell deep past the face: a slab across it.
            let target = opening.bounds;
            let mut t = scene.world.get::<&mut Transform>(e).unwrap();
            t.rotation = Quat::IDENTITY;
            t.scale = (target.max - target.min).max(engine::glam::Vec3::splat(0.05)) / size;
            t.translation = target.center() - t.scale * (local.min + local.max) * 0.5;
            format!(
                "{name} moved into an opening of room {} toward {:?}",
                opening.room, opening.to
            )
        }
        // A camera.
        _ => {
            let cameras = sorted::<&Camera>(scene);
            let e = cameras[rng.below(cameras.len())];
            let name = name_of(scene, e);
            let world = &mut scene.world;
            if rng.below(2) == 0 {
                world.get::<&mut Camera>(e).unwrap().fov_y_deg *= rng.range(0.7, 0.9);
            } else {
                world.get::<&mut Transform>(e).unwrap().translation += rng.offset(0.5);
            }
            format!("camera {name}")
        }
    };
    engine::systems::propagate_transforms(&mut scene.world);
    Edit { what }
}

/// What one run of the property found.
#[derive(Default)]
struct Findings {
    /// (edit, probe): the bake changed but was judged current. Never allowed.
    stale_judged_current: Vec<String>,
    /// (edit, probe): judged stale, yet baking again changed nothing.
    needless: Vec<String>,
    /// (edit, probe), judging everything: of `needless`, those whose surface key held, so
    /// the judgement asked for a relight, not a re-bake.
    needless_relights: Vec<String>,
    judged: usize,
    changed: usize,
    stale: usize,
}

impl Findings {
    /// The judgement's contract: a changed bake is never judged current, and a bake
    /// judged stale nearly always changes. Input keys cannot be exact the other way: an
    /// input can change a computation whose result is the same for this scene (the LC
    /// shadows of a point light that no boundary hides from any surface its probe sees
    /// are all 1, on or off), so a few needless re-bakes are allowed (at most one stale judgement in six), and
    /// listed. Needless relights are allowed up to one stale judgement in two: the light
    /// key cannot see a lamp's cube shadow map stop its light before every surface a probe
    /// sees (Frost Hall's alcove lamp for the hall's probes), and a relight is what any
    /// light edit costs in play anyway (`relight_schedule.rs` relights on every change of
    /// the lights), so the key's precision there saves relights at load only.
    fn assert_holds(&self, what: &str) {
        assert!(
            self.stale_judged_current.is_empty(),
            "{what}: changed bakes judged current: {:#?}",
            self.stale_judged_current
        );
        let rebakes = self.needless.len() - self.needless_relights.len();
        assert!(
            rebakes * 6 <= self.stale,
            "{what}: {rebakes} of {} stale judgements needless re-bakes: {:#?}",
            self.stale,
            self.needless
        );
        assert!(
            self.needless_relights.len() * 2 <= self.stale,
            "{what}: {} of {} stale judgements needless relights: {:#?}",
            self.needless_relights.len(),
            self.stale,
            self.needless_relights
        );
    }
}

/// Applies `edits` random edits to fresh copies of the scene `load` makes, bakes before
/// and after, and compares the judgement with the bytes.
fn run_property(
    gpu: &engine::gpu::Gpu,
    load: &dyn Fn() -> Scene,
    (judgement, judged): (Judgement, Judged),
    seed: u64,
    (edits, kinds): (usize, usize),
) -> Findings {
    let base = load();
    let before = bake(gpu, &base);
    let keys_before = judgement(&base, &before.seen);
    let surfaces_before = engine_surface_judgement(&base, &before.seen);
    let names: Vec<String> = scene_probes(&base.world).into_iter().map(|(_, p)| p.name).collect();
    let mut rng = Rng(seed);
    let mut out = Findings::default();
    for i in 0..edits {
        let mut scene = load();
        let kind = i % kinds;
        let edit = edit(&mut scene, &mut rng, kind);
        let after = bake(gpu, &scene);
        let keys_after = judgement(&scene, &before.seen);
        let surfaces_after = engine_surface_judgement(&scene, &before.seen);
        // The loader's other half of the judgement (`render::probes::cache`): a bake loads only into
        // an atlas of the formats it is stored in (a `bake.format` edit can change them).
        let same_formats = before.formats == after.formats;
        for (p, name) in names.iter().enumerate() {
            let stale = keys_before[p] != keys_after[p] || !same_formats;
            let changed = match judged {
                Judged::Surface => before.surface_bytes[p] != after.surface_bytes[p],
                Judged::Everything => before.bytes[p] != after.bytes[p],
            };
            out.judged += 1;
            out.changed += changed as usize;
            out.stale += stale as usize;
            let line = format!("edit {i} ({}), probe {name}", edit.what);
            if changed && !stale {
                out.stale_judged_current.push(line);
            } else if stale && !changed {
                let relight = matches!(judged, Judged::Everything) && surfaces_before[p] == surfaces_after[p];
                if relight && same_formats {
                    out.needless_relights.push(line.clone());
                }
                out.needless.push(line);
            }
        }
    }
    out
}

fn report(what: &str, f: &Findings) {
    eprintln!(
        "{what}: {} judgements, {} bakes changed, {} judged stale; {} changed bakes judged current, {} needless ({} of them relights)",
        f.judged,
        f.changed,
        f.stale,
        f.stale_judged_current.len(),
        f.needless.len(),
        f.needless_relights.len()
    );
    for line in f.stale_judged_current.iter().take(12) {
        eprintln!("  changed but judged current: {line}");
    }
    for line in f.needless.iter().take(12) {
        eprintln!("  judged stale, unchanged: {line}");
    }
}

const EDITS: usize = 42;

#[test]
fn frost_hall_bakes_are_stale_exactly_when_baking_again_changes_them() {
    let gpu = require_gpu!();
    for (judgement, judged) in [
        (engine_surface_judgement as Judgement, Judged::Surface),
        (engine_light_judgement, Judged::Everything),
    ] {
        let f = run_property(&gpu, &frost_hall, (judgement, judged), 0x5eed_0001, (EDITS, 7));
        report(&format!("Frost Hall, {judged:?}"), &f);
        assert!(f.changed > EDITS / 4, "the edits should change bakes: {}", f.changed);
        f.assert_holds("Frost Hall");
    }
}

#[test]
fn generated_rooms_bakes_are_stale_exactly_when_baking_again_changes_them() {
    let gpu = require_gpu!();
    let mut all = Findings::default();
    for (seed, judged) in (1..=4u64).flat_map(|seed| [(seed, Judged::Surface), (seed, Judged::Everything)]) {
        let load = move || generated(seed);
        let judgement: Judgement = match judged {
            Judged::Surface => engine_surface_judgement,
            Judged::Everything => engine_light_judgement,
        };
        let f = run_property(&gpu, &load, (judgement, judged), 0xabcd_0000 + seed, (21, 7));
        report(&format!("generated room {seed}, {judged:?}"), &f);
        all.stale_judged_current.extend(f.stale_judged_current);
        all.needless.extend(f.needless);
        all.needless_relights.extend(f.needless_relights);
        all.judged += f.judged;
        all.changed += f.changed;
        all.stale += f.stale;
    }
    report("generated rooms, all", &all);
    assert!(
        all.changed > all.judged / 4,
        "the edits should change bakes: {} of {}",
        all.changed,
        all.judged
    );
    all.assert_holds("generated rooms");
}

/// A row of rooms, where bake faces skip rooms: with every kind of edit and the ones that
/// change which rooms a face reaches (a probe's box moved, an opening closed), no changed
/// bake is judged current.
#[test]
fn row_of_rooms_bakes_are_stale_exactly_when_baking_again_changes_them() {
    let gpu = require_gpu!();
    for (judgement, judged) in [
        (engine_surface_judgement as Judgement, Judged::Surface),
        (engine_light_judgement, Judged::Everything),
    ] {
        let f = run_property(&gpu, &row_of_rooms, (judgement, judged), 0x0f_0ca1, (24, 8));
        report(&format!("row of rooms, {judged:?}"), &f);
        assert!(f.changed > 0, "the edits should change bakes");
        f.assert_holds("row of rooms");
    }
}

/// How many (face, draw) pairs of `scene`'s bakes room culling skips: drawn by the
/// face's frustum, not by its rooms.
fn room_culled_pairs(scene: &Scene) -> usize {
    use engine::render::probes::inputs::{drawing_faces, face_frusta, face_rooms, BakeInputs};
    use engine::render::room_view::{RoomFilter, RoomSet};
    let graph = RoomGraph::build(&scene.world, &scene.assets);
    let inputs = BakeInputs::gather(&scene.world, &scene.assets, 0, false);
    let all: [RoomFilter; 6] = Default::default();
    let mut skipped = 0;
    for (_, probe) in scene_probes(&scene.world) {
        let c = probe.bake_position;
        let (frusta, rooms) = (face_frusta(c), face_rooms(&graph, c, &scene.settings.culling));
        for d in &inputs.draws {
            let touching = RoomSet::touching(&graph.rooms, &d.bounds);
            let culled = drawing_faces(&frusta, &rooms, &d.bounds, touching);
            let unculled = drawing_faces(&frusta, &all, &d.bounds, touching);
            skipped += (unculled & !culled).count_ones() as usize;
        }
    }
    skipped
}

/// Room culling in bake faces skips only what the bake point cannot see: every bake with
/// it equals the bake without it, byte for byte (its cubes, its surface bake and what its
/// point saw), on Frost Hall, the generated rooms and the row of rooms, and it does skip
/// draws there (else the comparison would show nothing).
#[test]
fn room_culled_bakes_equal_unculled_ones() {
    let gpu = require_gpu!();
    let scenes: Vec<(String, Scene)> = [
        ("Frost Hall".to_string(), frost_hall()),
        ("row of rooms".into(), row_of_rooms()),
    ]
    .into_iter()
    .chain((1..=4u64).map(|seed| (format!("generated room {seed}"), generated(seed))))
    .collect();
    let mut skipped_somewhere = 0;
    for (name, scene) in scenes {
        assert!(
            scene.settings.culling.culls_rooms(),
            "{name}: room culling is on by default"
        );
        let skipped = room_culled_pairs(&scene);
        eprintln!("{name}: room culling skips {skipped} (face, draw) pairs of its bakes");
        skipped_somewhere += skipped;
        let culled = bake(&gpu, &scene);
        let mut unculled_scene = scene;
        unculled_scene.settings.culling.rooms = false;
        assert_eq!(room_culled_pairs(&unculled_scene), 0, "{name}: no room culling");
        let unculled = bake(&gpu, &unculled_scene);
        for p in 0..culled.bytes.len() {
            assert!(
                culled.bytes[p] == unculled.bytes[p],
                "{name}: probe {p}'s bake changed with room culling"
            );
            assert!(
                culled.seen[p] == unculled.seen[p],
                "{name}: probe {p}'s seen depths changed"
            );
        }
    }
    assert!(
        skipped_somewhere > 100,
        "room culling skipped {skipped_somewhere} pairs"
    );
}

/// The judgement that keeps its visibility results between edits (play's re-baker, the
/// editor) gives the keys the judgement from nothing gives, over random edits of every
/// kind, while testing only what the edits moved: fewer draws than judging from nothing.
#[test]
fn judging_with_kept_results_equals_judging_from_nothing() {
    use engine::render::probes::seen_memo::SeenMemo;
    let gpu = require_gpu!();
    for (name, load) in [
        ("row of rooms", row_of_rooms as fn() -> Scene),
        ("Frost Hall", frost_hall),
    ] {
        let base = load();
        let baked = bake(&gpu, &base);
        let probes = scene_probes(&base.world);
        let mut memo = SeenMemo::default();
        let mut rng = Rng(0x6e_e0);
        let (mut tested, mut tested_from_nothing) = (0, 0);
        // One scene edited again and again, as in the editor.
        let mut scene = load();
        for i in 0..40 {
            let edit = edit(&mut scene, &mut rng, i % 8);
            let mut rooms = KeptRoomGraph::default();
            let rooms = rooms.for_bakes(scene.by_ref());
            let judge = BakeJudge::new(scene.by_ref(), rooms);
            let before = memo.tested;
            let mut from_nothing = SeenMemo::default();
            for ((entity, _), seen) in probes.iter().zip(&baked.seen) {
                // The probe as the scene now has it (an edit may move it).
                let probe = (*scene.world.get::<&ReflectionProbe>(*entity).unwrap()).clone();
                let kept = judge.key_remembering((*entity, &probe), seen, &mut memo);
                assert_eq!(
                    kept,
                    judge.key(&probe, seen),
                    "{name}, edit {i} ({}): keys differ",
                    edit.what
                );
                judge.key_remembering((*entity, &probe), seen, &mut from_nothing);
            }
            if i > 0 {
                tested += memo.tested - before;
                tested_from_nothing += from_nothing.tested;
            }
        }
        eprintln!("{name}: {tested} draws tested with kept results, {tested_from_nothing} from nothing");
        assert!(
            tested * 4 < tested_from_nothing,
            "{name}: kept results should spare most tests"
        );
    }
}

/// The hash this engine used before (`bake_hash.rs` until this test): a hand-picked list
/// of fields. Kept here as the wrong implementation the property must catch.
fn hand_picked_judgement(scene: &Scene, _seen: &[SeenDistances]) -> Vec<u64> {
    let (world, assets, settings) = (&scene.world, &scene.assets, &scene.settings);
    scene_probes(world)
        .iter()
        .map(|(_, probe)| {
            let mut parts = Vec::new();
            for (entity, mesh, material, global, mobility, role) in world
                .query::<(
                    Entity,
                    &MeshHandle,
                    &Material,
                    &GlobalTransform,
                    Option<&Mobility>,
                    Option<&ShadowRole>,
                )>()
                .without::<&Hidden>()
                .iter()
            {
                if mobility.copied().unwrap_or_default() != Mobility::Static || probe.hidden.contains(&entity) {
                    continue;
                }
                let data = assets.mesh(*mesh);
                let mut h = Fnv::default();
                h.bytes(bytemuck::cast_slice(&data.vertices))
                    .bytes(bytemuck::cast_slice(&data.indices));
                h.f32s(&global.0.to_cols_array());
                h.f32s(&material.base_color).f32s(&[
                    material.metallic,
                    material.roughness,
                    material.normal_scale,
                    material.transmission,
                    material.ior,
                    material.dispersion,
                    material.world_uv_tile,
                ]);
                h.f32s(&material.emissive).u64(material.double_sided as u64);
                h.u64((ShadowRole::of(Mobility::Static, role.copied()) == ShadowRole::Boundary) as u64);
                parts.push(h.finish());
            }
            for (light, global) in world.query::<(&Light, &GlobalTransform)>().iter() {
                let mut h = Fnv::default();
                match light.kind {
                    LightKind::Directional => h.u64(0),
                    LightKind::Point { range } => h.u64(1).f32s(&[range]),
                    LightKind::Spot {
                        range,
                        inner_deg,
                        outer_deg,
                    } => h.u64(2).f32s(&[range, inner_deg, outer_deg]),
                };
                h.f32s(&light.color).f32s(&[light.intensity]);
                h.f32s(&global.0.to_cols_array());
                parts.push(h.finish());
            }
            parts.sort_unstable();
            let mut h = Fnv::default();
            for p in parts {
                h.u64(p);
            }
            let a = &settings.ambient;
            h.f32s(&a.sky).f32s(&a.ground).f32s(&[a.intensity]);
            h.f32s(&probe.bake_position.to_array());
            h.f32s(&probe.proxy.center.to_array())
                .f32s(&probe.proxy.rotation.to_array())
                .f32s(&probe.proxy.size.to_array());
            h.u64(probe.resolution as u64).u64(probe.mips as u64);
            h.finish()
        })
        .collect()
}

#[test]
fn the_hand_picked_hash_fails_the_property() {
    let gpu = require_gpu!();
    let f = run_property(
        &gpu,
        &frost_hall,
        (hand_picked_judgement, Judged::Everything),
        0x5eed_0001,
        (EDITS, 7),
    );
    report("Frost Hall, hand-picked hash", &f);
    // It re-bakes for edits the bake cannot see. (That it misses the light's softness, a
    // stale bake judged current, is shown edit by edit in
    // `the_suns_softness_makes_every_frost_hall_bake_stale`: which edits a seed draws
    // here depends on the settings table, whose every entry an edit may pick.)
    assert!(
        !f.needless.is_empty(),
        "the old hash re-bakes for edits the bake cannot see"
    );
}

/// Frost Hall baked and judged before and after one edit of light `name`.
struct LightEdit {
    base: Scene,
    edited: Scene,
    before: Baked,
    after: Baked,
    /// Each probe's key, old and new, both judged against what the first bake saw.
    old: Vec<u64>,
    new: Vec<u64>,
}

fn edit_light(gpu: &engine::gpu::Gpu, name: &str, edit: impl FnOnce(&mut Light)) -> LightEdit {
    let base = frost_hall();
    let before = bake(gpu, &base);
    let edited = frost_hall();
    let light = scene_tests::entity_named(&edited, name);
    edit(&mut edited.world.get::<&mut Light>(light).unwrap());
    let after = bake(gpu, &edited);
    let (old, new) = (
        engine_light_judgement(&base, &before.seen),
        engine_light_judgement(&edited, &before.seen),
    );
    LightEdit {
        base,
        edited,
        before,
        after,
        old,
        new,
    }
}

/// The example: only the sun's softness changes (0.6 → 3.0). All three of Frost
/// Hall's bakes change, and all three are judged stale.
#[test]
fn the_suns_softness_makes_every_frost_hall_bake_stale() {
    let gpu = require_gpu!();
    let LightEdit {
        base,
        edited: soft,
        before,
        after,
        old,
        new,
    } = edit_light(&gpu, "sun", |sun| sun.softness = 3.0);
    for p in 0..old.len() {
        assert_ne!(before.bytes[p], after.bytes[p], "probe {p}'s bake reads the softness");
        assert_ne!(old[p], new[p], "probe {p} must be judged stale");
    }
    let legacy = (hand_picked_judgement(&base, &[]), hand_picked_judgement(&soft, &[]));
    assert_eq!(legacy.0, legacy.1, "the old hash judged them current");
}

/// The alcove's lamp stands inside the alcove probe's proxy box, where the technique
/// does not shadow a light: turning its LC shadows on (with any softness) changes no
/// texel of that bake, and the key says so; a probe whose box the lamp is outside of, and
/// which sees the lamp light a surface behind a boundary, may change, and is judged so.
#[test]
fn a_lamp_inside_a_probes_box_does_not_stale_it_through_its_lc_shadows() {
    let gpu = require_gpu!();
    let LightEdit {
        base,
        before,
        after,
        old,
        new,
        ..
    } = edit_light(&gpu, "alcove_lamp", |light| {
        assert!(!light.lc_shadows, "the scene's lamp casts no LC shadow");
        light.lc_shadows = true;
        light.softness = 2.5;
    });
    let names: Vec<String> = scene_probes(&base.world).into_iter().map(|(_, p)| p.name).collect();
    let alcove = names.iter().position(|n| n == "alcove_probe").unwrap();
    assert_eq!(
        before.bytes[alcove], after.bytes[alcove],
        "the lamp is inside the alcove's box"
    );
    assert_eq!(old[alcove], new[alcove], "so the alcove's bake stays current");
    for p in 0..names.len() {
        if before.bytes[p] != after.bytes[p] {
            assert_ne!(old[p], new[p], "{}: a changed bake judged current", names[p]);
        }
    }
}

/// Frost Hall with small probes and its shutters shut, its named material `material`
/// edited by `edit`.
fn frost_hall_shut(material: &str, edit: impl Fn(&mut engine::scene::MaterialDesc)) -> Scene {
    let mut file = scene_tests::rooms::frost_hall_file();
    for e in &mut file.entities {
        if let Some(s) = e.switch.as_mut().filter(|_| e.name.starts_with("shutter")) {
            s.initial = "closed".into();
        }
    }
    edit(file.materials.get_mut(material).expect("Frost Hall names it"));
    scene_tests::build_scene(scene_tests::rooms::FROST_HALL, &file)
}

/// An edit of a named material (`materials:` of Frost Hall) reaches every entity that
/// takes it, and re-bakes exactly the probes whose bakes it changes: the shut shutters'
/// wood is seen by the hall's and the ice sculpture's bake points, not the alcove's.
#[test]
fn a_named_material_edit_rebakes_exactly_the_probes_it_changes() {
    let gpu = require_gpu!();
    let base = frost_hall_shut("shutter_wood", |_| {});
    let before = bake(&gpu, &base);
    let keys_before = engine_surface_judgement(&base, &before.seen);
    let edited = frost_hall_shut("shutter_wood", |m| m.base_color = Some([0.2, 0.5, 0.3, 1.0]));
    let after = bake(&gpu, &edited);
    let keys_after = engine_surface_judgement(&edited, &before.seen);
    let names: Vec<String> = scene_probes(&base.world).into_iter().map(|(_, p)| p.name).collect();
    let mut stale = Vec::new();
    for (p, name) in names.iter().enumerate() {
        let (is_stale, changed) = (
            keys_before[p] != keys_after[p],
            before.surface_bytes[p] != after.surface_bytes[p],
        );
        eprintln!("{name}: judged stale {is_stale}, bake changed {changed}");
        assert_eq!(is_stale, changed, "{name}: the judgement and the bake disagree");
        if is_stale {
            stale.push(name.as_str());
        }
    }
    assert!(
        !stale.is_empty() && stale.len() < names.len(),
        "the edit reaches some probes and not others: {stale:?}"
    );
}

/// Frost Hall's pillars are a part (`assets/parts/pillar.ron`, placed four times); the
/// same hall with each pillar's mesh written in place, as the file had it before, bakes
/// the same bytes in every probe, and its keys are the same (so a bake made from either
/// file is current for the other).
#[test]
fn frost_halls_instanced_pillars_bake_as_written_in_place() {
    let gpu = require_gpu!();
    let instanced = scene_tests::rooms::frost_hall_file();
    let mut in_place = instanced.clone();
    let mut placed = 0;
    for e in &mut in_place.entities {
        if e.instance.as_deref() == Some("../parts/pillar.ron") {
            e.instance = None;
            e.mesh = Some(engine::scene::MeshSource::Gltf("../models/pillar.gltf".into()));
            e.shadow_role = Some(engine::components::ShadowRole::Interior);
            placed += 1;
        }
    }
    assert_eq!(placed, 4, "Frost Hall places its four pillars as a part");
    let (instanced, in_place) = (
        scene_tests::build_scene(scene_tests::rooms::FROST_HALL, &instanced),
        scene_tests::build_scene(scene_tests::rooms::FROST_HALL, &in_place),
    );
    let (a, b) = (bake(&gpu, &instanced), bake(&gpu, &in_place));
    assert_eq!(a.bytes.len(), 3);
    for (p, (a, b)) in a.bytes.iter().zip(&b.bytes).enumerate() {
        assert!(a == b, "probe {p}: the instanced pillars bake other bytes");
    }
    let keys = |scene: &Scene, seen: &[SeenDistances]| -> Vec<(u64, u64)> {
        engine_keys(scene, seen).iter().map(|k| (k.surface, k.light)).collect()
    };
    assert_eq!(keys(&instanced, &a.seen), keys(&in_place, &b.seen));
}
