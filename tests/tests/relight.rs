//! The relit bake against the forward bake, its plain path. A probe's radiance is baked
//! as a surface bake plus a relight (`render/probes/relight.rs`); the forward bake draws
//! the same faces shaded by the frame's fragment shader. Both are compared texel for
//! texel, in the 16-bit format (the scratch cube's own) and in the packed one the
//! engine stores by default, on Frost Hall and on generated rooms, before and after
//! random light edits (colour, intensity, direction, position, kind, a light added or
//! removed, ambient) that are relit, not re-baked. A relight after an edit also equals a
//! fresh relit bake under the new lights byte for byte. A relight that ignores the LC
//! shadow, or shades with another function, fails the same comparison. And a scripted
//! run whose sun moves three hours, relit by play's schedule, ends on the frame a bake
//! at the end hour gives (`tests/scenes/sunlit_mirror.ron`).

use engine::components::scene_probes;
use engine::components::{GlobalTransform, Light, LightKind, Transform};
use engine::cube_file::{CubeData, TexelFormat};
use engine::glam::{Quat, Vec3};
use engine::gpu::Gpu;
use engine::hecs::Entity;
use engine::render::probes::bake_pass::RadianceBake;
use engine::render::probes::relight_schedule::RelightSchedule;
use engine::render::target::OffscreenTarget;
use engine::render::variant::{FrameFeatures, FrameVariant};
use engine::render::{ProbeTexture, Renderer};
use engine::scene::Scene;
use engine::settings::ProbeStorage;
use scene_tests::require_gpu;
use scene_tests::rooms::{frost_hall, generated, Rng};

/// The bound a relit radiance texel keeps to the forward bake's, per channel, in the
/// 16-bit format: within `RELATIVE` of the larger of the two, or `ABSOLUTE` (for
/// near-black texels). The surface bake stores 16-bit colours and normals, so the
/// relight's inputs carry the 16-bit format's rounding (2^-11 relative) once before the
/// shading, and the scratch cube rounds its result again; the prefilter averages, so a
/// level's error stays within a few such steps (measured: under half the bound).
const RELATIVE: f32 = 1.0 / 256.0;
const ABSOLUTE: f32 = 1.0 / 4096.0;

/// In the packed format (11- and 10-bit floats, 6 and 5 mantissa bits), the same two
/// values may round to neighbouring steps: the bound adds one step of the format.
fn packed_step(channel: usize) -> f32 {
    if channel % 4 == 2 {
        1.0 / 32.0
    } else {
        1.0 / 64.0
    }
}

/// Every probe's radiance in the atlas, in slot order of `scene_probes`.
fn radiance(gpu: &Gpu, renderer: &Renderer, scene: &Scene) -> Vec<CubeData> {
    scene_probes(&scene.world)
        .iter()
        .map(|(e, _)| {
            let slot = renderer.probe_atlas().slot(*e).unwrap();
            renderer
                .probe_atlas()
                .download(gpu, slot, ProbeTexture::Radiance)
                .unwrap()
        })
        .collect()
}

fn bake(gpu: &Gpu, scene: &Scene, how: RadianceBake) -> (Renderer, Vec<CubeData>) {
    let mut renderer = Renderer::new(gpu, OffscreenTarget::FORMAT, &scene.settings).unwrap();
    renderer.set_radiance_bake(how);
    renderer.bake_probes(gpu, scene.by_ref(), |_, _, _| {}).unwrap();
    let cubes = radiance(gpu, &renderer, scene);
    (renderer, cubes)
}

/// How two radiance bakes of one scene compare.
#[derive(Debug, Default)]
struct Comparison {
    channels: usize,
    identical: usize,
    /// Channels past the bound.
    outside: usize,
    /// The largest error, in units of the bound.
    worst: f32,
}

/// Level `level` of `cube`, decoded: every texel's channels in order.
fn texel_channels(cube: &CubeData, level: usize) -> Vec<f32> {
    let size = cube.level_size(level);
    cube.format
        .decode_image(&cube.levels[level], size)
        .into_iter()
        .flatten()
        .collect()
}

fn compare(got: &[CubeData], want: &[CubeData]) -> Comparison {
    let mut c = Comparison::default();
    for (g, w) in got.iter().zip(want) {
        assert_eq!((g.size, g.format, g.levels.len()), (w.size, w.format, w.levels.len()));
        let step = |channel| match g.format {
            TexelFormat::Rg11b10Ufloat => packed_step(channel),
            _ => 0.0,
        };
        for level in 0..g.levels.len() {
            let channels = texel_channels(g, level).into_iter().zip(texel_channels(w, level));
            for (channel, (a, b)) in channels.enumerate() {
                c.channels += 1;
                c.identical += (a.to_bits() == b.to_bits()) as usize;
                let bound = ((RELATIVE + step(channel)) * a.abs().max(b.abs())).max(ABSOLUTE);
                let error = (a - b).abs() / bound;
                c.outside += (error > 1.0) as usize;
                c.worst = c.worst.max(error);
            }
        }
    }
    c
}

fn report(what: &str, c: &Comparison) {
    eprintln!(
        "{what}: {} channels, {:.2}% identical, worst {:.3} of the bound, {} outside",
        c.channels,
        100.0 * c.identical as f32 / c.channels.max(1) as f32,
        c.worst,
        c.outside
    );
}

fn scenes() -> Vec<(String, Scene)> {
    let mut out = vec![("Frost Hall".to_string(), frost_hall())];
    for seed in 1..=3 {
        out.push((format!("generated room {seed}"), generated(seed)));
    }
    out
}

/// The relit bake is the forward bake within the bound, in the 16-bit format and in the
/// packed one (where most texels round to the same bits).
#[test]
fn a_relit_bake_is_the_forward_bake_within_the_bound() {
    let gpu = require_gpu!();
    for (name, mut scene) in scenes() {
        for storage in [ProbeStorage::Float16, ProbeStorage::Packed] {
            scene.settings.bake.format = storage;
            let (_, forward) = bake(&gpu, &scene, RadianceBake::Forward);
            let (_, relit) = bake(&gpu, &scene, RadianceBake::Relit);
            let c = compare(&relit, &forward);
            report(&format!("{name}, {storage:?}, relit against forward"), &c);
            assert!(c.channels > 0);
            assert_eq!(c.outside, 0, "{name} {storage:?}: {c:?}");
        }
    }
}

/// One random edit of the lights or the ambient, as the editor or play would make it.
fn edit_lights(scene: &mut Scene, rng: &mut Rng) -> String {
    let lights: Vec<Entity> = scene.world.query::<(Entity, &Light)>().iter().map(|(e, _)| e).collect();
    let pick = lights[rng.below(lights.len())];
    let what = rng.below(8);
    let world = &mut scene.world;
    let said = match what {
        0 => {
            let mut l = world.get::<&mut Light>(pick).unwrap();
            l.color = [rng.range(0.2, 1.0), rng.range(0.2, 1.0), rng.range(0.2, 1.0)];
            "colour"
        }
        1 => {
            world.get::<&mut Light>(pick).unwrap().intensity *= rng.factor();
            "intensity"
        }
        2 => {
            let mut t = world.get::<&mut Transform>(pick).unwrap();
            t.rotation =
                Quat::from_rotation_y(rng.range(-0.6, 0.6)) * Quat::from_rotation_x(rng.range(-0.3, 0.3)) * t.rotation;
            "direction"
        }
        3 => {
            world.get::<&mut Transform>(pick).unwrap().translation += rng.offset(0.8);
            "position"
        }
        4 => {
            let mut l = world.get::<&mut Light>(pick).unwrap();
            l.kind = match l.kind {
                LightKind::Directional => LightKind::Point { range: 6.0 },
                LightKind::Point { range } => LightKind::Spot {
                    range,
                    inner_deg: 20.0,
                    outer_deg: 40.0,
                },
                LightKind::Spot { .. } => LightKind::Directional,
            };
            "kind"
        }
        5 => {
            let at = Vec3::new(rng.range(-2.0, 2.0), rng.range(1.0, 2.5), rng.range(-2.0, 2.0));
            world.spawn((
                Transform {
                    translation: at,
                    ..Default::default()
                },
                GlobalTransform::default(),
                Light {
                    kind: LightKind::Point { range: 5.0 },
                    color: [1.0, 0.7, 0.4],
                    intensity: 3.0,
                    softness: 0.0,
                    lc_shadows: false,
                },
            ));
            "a light added"
        }
        6 if lights.len() > 1 => {
            world.despawn(pick).unwrap();
            "a light removed"
        }
        _ => {
            let a = &mut scene.settings.ambient;
            a.sky = [rng.range(0.1, 0.6), rng.range(0.1, 0.6), rng.range(0.1, 0.6)];
            a.intensity *= rng.factor();
            "ambient"
        }
    };
    engine::systems::propagate_transforms(&mut scene.world);
    said.to_string()
}

/// Light edits relit, never re-baked: each relit probe equals a fresh relit bake under
/// the new lights byte for byte, and the forward bake within the bound.
#[test]
fn relit_probes_follow_light_edits_as_a_fresh_bake_would() {
    let gpu = require_gpu!();
    let mut rng = Rng(0x5eed_0f11_9417);
    for (name, mut scene) in scenes() {
        scene.settings.bake.format = ProbeStorage::Packed;
        let (mut renderer, _) = bake(&gpu, &scene, RadianceBake::Relit);
        let bakes = renderer.bakes_done();
        for round in 0..4 {
            let edit = edit_lights(&mut scene, &mut rng);
            let probes: Vec<Entity> = scene_probes(&scene.world).iter().map(|(e, _)| *e).collect();
            renderer.relight_probes(&gpu, scene.by_ref(), &probes).unwrap();
            assert_eq!(renderer.bakes_done(), bakes, "a relight draws no bake");
            let relit = radiance(&gpu, &renderer, &scene);
            let (_, fresh) = bake(&gpu, &scene, RadianceBake::Relit);
            assert!(
                relit == fresh,
                "{name}, edit {round} ({edit}): the relit probes are not the fresh relit bake's bytes"
            );
            let (_, forward) = bake(&gpu, &scene, RadianceBake::Forward);
            let c = compare(&relit, &forward);
            report(&format!("{name}, edit {round} ({edit}), relit against forward"), &c);
            assert_eq!(c.outside, 0, "{name}, edit {round} ({edit}): {c:?}");
        }
    }
}

/// The comparison catches a relight that leaves out the LC shadow, and one that shades
/// with another function (the reflection term alone, a debug view's): each lands outside
/// the bound on a room the sun shines into.
#[test]
fn a_wrong_relight_fails_the_comparison() {
    let gpu = require_gpu!();
    let mut scene = generated(1);
    scene.settings.bake.format = ProbeStorage::Float16;
    let (_, forward) = bake(&gpu, &scene, RadianceBake::Forward);
    let bake_frame = engine::render::probes::inputs::RADIANCE_FRAME;
    let wrong = [
        (
            "without LC shadows",
            FrameVariant {
                features: bake_frame.features - FrameFeatures::LC_SHADOWS,
                ..bake_frame
            },
        ),
        (
            "another shading function",
            FrameVariant {
                debug_view: engine::settings::DebugView::Reflection,
                ..bake_frame
            },
        ),
    ];
    for (what, frame) in wrong {
        let mut renderer = Renderer::new(&gpu, OffscreenTarget::FORMAT, &scene.settings).unwrap();
        renderer.use_relight_variant(&gpu, frame).unwrap();
        renderer.bake_probes(&gpu, scene.by_ref(), |_, _, _| {}).unwrap();
        let c = compare(&radiance(&gpu, &renderer, &scene), &forward);
        report(&format!("relight {what}"), &c);
        assert!(c.outside > 100, "a relight {what} passed: {c:?}");
    }
}

/// Pixels of `a` and `b` whose channels differ by more than `step` (of 255).
fn pixels_off(a: &image::RgbaImage, b: &image::RgbaImage, step: u8) -> f32 {
    let off = a
        .pixels()
        .zip(b.pixels())
        .filter(|(p, q)| p.0.iter().zip(q.0).any(|(x, y)| x.abs_diff(y) > step))
        .count();
    off as f32 / (a.width() * a.height()) as f32
}

/// The moving sun: a scripted run moves the sun three hours over 90 frames while play's
/// relight schedule relights one probe a frame (the default); its last frame against a
/// run baked at the end hour with the sun still. The camera looks into a mirror that
/// sees the floor's sunlit patch through the probe. With relighting it matches: under
/// 0.5% of the pixels off by more than 12/255 (measured: none). Without it, the reflected
/// patch stays where the bake hour put it (about 2% of the frame off).
#[test]
fn reflections_follow_the_moving_sun() {
    let gpu = require_gpu!();
    let path = scene_tests::fixture("tests/scenes/sunlit_mirror.ron");
    let size = (320, 180);
    const FRAMES: usize = 90;
    const HOURS: f32 = 3.0;
    let run = |relights_per_frame: u32| {
        let mut scene = Scene::load(&path).unwrap();
        scene.settings.bake.relights_per_frame = relights_per_frame;
        let mut renderer = Renderer::new(&gpu, OffscreenTarget::FORMAT, &scene.settings).unwrap();
        renderer.bake_probes(&gpu, scene.by_ref(), |_, _, _| {}).unwrap();
        let mut schedule = RelightSchedule::new(&renderer, &scene.world, &scene.settings);
        for _ in 0..FRAMES {
            engine::systems::scrub_day(&mut scene.world, HOURS / FRAMES as f32);
            engine::systems::propagate_transforms(&mut scene.world);
            schedule
                .run(&mut renderer, &gpu, scene.by_ref(), Vec3::new(-1.2, 1.6, 0.0))
                .unwrap();
        }
        let view = scene_tests::camera_view(&scene, None, size).unwrap();
        let image = renderer.render_image(&gpu, scene.by_ref(), &view, size).unwrap();
        (image, schedule.relights_done, renderer.bakes_done())
    };
    let (relit, relights, bakes) = run(1);
    let (frozen, none, _) = run(0);
    let mut end = Scene::load(&path).unwrap();
    engine::systems::scrub_day(&mut end.world, HOURS);
    engine::systems::propagate_transforms(&mut end.world);
    let baked = scene_tests::render(&gpu, &end, None, size).unwrap();
    let out = scene_tests::out_dir();
    for (name, image) in [("relit", &relit), ("frozen", &frozen), ("baked_at_end", &baked)] {
        image.save(out.join(format!("sunlit_mirror_{name}.png"))).unwrap();
    }
    let (relit_off, frozen_off) = (pixels_off(&relit, &baked, 12), pixels_off(&frozen, &baked, 12));
    eprintln!(
        "sun moved {HOURS} h over {FRAMES} frames: {relights} relights, {bakes} bake(s); off by > 12/255 against a bake at the end hour: relit {:.2}%, not relit {:.2}%",
        100.0 * relit_off,
        100.0 * frozen_off
    );
    assert_eq!((bakes, none), (1, 0), "one bake at load; no relight when off");
    assert!(
        relights as usize >= FRAMES,
        "a relight every frame while the sun moves: {relights}"
    );
    assert!(relit_off < 0.005, "the relit mirror matches: {relit_off}");
    // The moved patch covers about 2% of the frame (measured 1.9%): the frozen mirror
    // shows it where it was.
    assert!(frozen_off > 0.01, "the test sees the bake hour's light: {frozen_off}");
}
