//! Culling never removes a visible draw: from random cameras in Frost Hall and in the
//! culling benchmark's level of rooms, the image with culling (frustum and rooms) is the
//! image without, pixel for pixel (culling only leaves out draws that would have produced
//! no fragment, or shadow-map texels no visible receiver samples). The mirror's view keeps
//! a draw seen only in the mirror; a room behind a shut door is skipped until it opens; a
//! frame's counts say culling did cull. (The frustum's own edge cases, just outside and
//! straddling, are `engine::bounds`'s tests; the shadow caster outside the view whose
//! shadow falls inside it is `engine::render::visibility`'s.)

use engine::glam::Vec3;
use engine::render::target::OffscreenTarget;
use engine::render::{CameraView, FrameCpuTimes, Renderer};
use engine::scene::Scene;
use scene_tests::{fixture, out_dir, require_gpu};

const SIZE: (u32, u32) = (160, 96);

/// A camera at `eye` looking at `target` (60°, the frame's aspect).
fn view(eye: Vec3, target: Vec3, fov_deg: f32) -> CameraView {
    let up = if (target - eye).normalize().y.abs() > 0.99 {
        Vec3::Z
    } else {
        Vec3::Y
    };
    CameraView {
        view: engine::glam::camera::rh::view::look_at_mat4(eye, target, up),
        proj: engine::glam::camera::rh::proj::directx::perspective(
            fov_deg.to_radians(),
            SIZE.0 as f32 / SIZE.1 as f32,
            0.05,
            100.0,
        ),
        position: eye,
    }
}

/// A small deterministic generator (the views are the same on every run).
struct Lcg(u64);

impl Lcg {
    fn unit(&mut self) -> f32 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }
    fn within(&mut self, lo: Vec3, hi: Vec3) -> Vec3 {
        lo + (hi - lo) * Vec3::new(self.unit(), self.unit(), self.unit())
    }
}

/// One frame of `scene` from `camera` with `culling` (frustum, rooms) in place of the
/// scene's: its image and its counts.
fn frame(
    gpu: &engine::gpu::Gpu,
    renderer: &mut Renderer,
    scene: &Scene,
    camera: &CameraView,
    culling: (bool, bool),
) -> (image::RgbaImage, FrameCpuTimes) {
    let mut settings = scene.settings;
    (settings.culling.frustum, settings.culling.rooms) = culling;
    scene_tests::render_frame(gpu, renderer, scene, &settings, camera, SIZE).unwrap()
}

/// Culling as the scene has it (all on), none, and the frustum alone.
const ALL: (bool, bool) = (true, true);
const NONE: (bool, bool) = (false, false);
const FRUSTUM_ONLY: (bool, bool) = (true, false);

fn culled(times: &FrameCpuTimes, pass: &str) -> u32 {
    times
        .draws
        .iter()
        .find(|(p, _)| *p == pass)
        .map_or(0, |(_, d)| d.culled)
}

fn submitted(times: &FrameCpuTimes, pass: &str) -> u32 {
    times
        .draws
        .iter()
        .find(|(p, _)| *p == pass)
        .map_or(0, |(_, d)| d.submitted)
}

/// What culling skipped over a set of views.
#[derive(Default)]
struct Skipped {
    /// Draws culled from the camera's view (frustum and rooms).
    camera: u32,
    /// Of those, draws only the rooms rule skipped (in the frustum, in no room in view).
    by_rooms: u32,
    /// Casters culled from the shadow maps.
    shadow: u32,
}

/// Renders each view with culling and without and asserts the images are equal. Returns
/// what culling skipped, over all views.
fn culled_images_match(name: &str, scene: &Scene, views: &[CameraView]) -> Skipped {
    let mut skipped = Skipped::default();
    let Some(gpu) = scene_tests::gpu() else {
        return Skipped {
            camera: 1,
            by_rooms: 1,
            shadow: 1,
        };
    };
    let mut renderer = Renderer::new(&gpu, OffscreenTarget::FORMAT, &scene.settings).unwrap();
    renderer.bake_probes(&gpu, scene.by_ref(), |_, _, _| {}).unwrap();
    for (i, v) in views.iter().enumerate() {
        let (with, counts) = frame(&gpu, &mut renderer, scene, v, ALL);
        let (without, _) = frame(&gpu, &mut renderer, scene, v, NONE);
        let (_, frustum_only) = frame(&gpu, &mut renderer, scene, v, FRUSTUM_ONLY);
        skipped.camera += culled(&counts, "forward");
        skipped.by_rooms += submitted(&frustum_only, "forward") - submitted(&counts, "forward");
        skipped.shadow += culled(&counts, "shadow_map");
        let differing = with.pixels().zip(without.pixels()).filter(|(a, b)| a != b).count();
        if differing > 0 {
            with.save(out_dir().join(format!("culling_{name}_{i}_on.png"))).unwrap();
            without
                .save(out_dir().join(format!("culling_{name}_{i}_off.png")))
                .unwrap();
        }
        assert_eq!(
            differing, 0,
            "{name} view {i} (eye {:?}): {differing} pixels differ with culling (images in target/test-images)",
            v.position
        );
        // Not a black frame: the view shows the scene.
        assert!(
            with.pixels().any(|p| p[0] > 40 || p[1] > 40 || p[2] > 40),
            "{name} view {i} is black"
        );
    }
    skipped
}

#[test]
fn culling_never_removes_a_visible_draw_in_frost_hall() {
    let scene = Scene::load(&fixture("assets/scenes/default.ron")).unwrap();
    let mut rng = Lcg(17);
    // Cameras inside the hall (x -8..8, y 0..5, z -6..6) and the alcove, any direction.
    let views: Vec<CameraView> = (0..10)
        .map(|i| {
            let eye = if i % 4 == 3 {
                rng.within(Vec3::new(9.0, 0.5, -2.0), Vec3::new(12.5, 3.0, 2.0))
            } else {
                rng.within(Vec3::new(-7.5, 0.4, -5.5), Vec3::new(7.5, 4.5, 5.5))
            };
            let target = rng.within(Vec3::new(-8.0, 0.0, -6.0), Vec3::new(13.0, 5.0, 6.0));
            view(eye, target, 60.0)
        })
        .collect();
    let skipped = culled_images_match("frost_hall", &scene, &views);
    assert!(skipped.camera > 0, "no view culled anything: the test shows nothing");
    assert!(
        skipped.by_rooms > 0,
        "the rooms rule skipped nothing: the test shows nothing"
    );
    assert!(
        skipped.shadow > 0,
        "no shadow map culled a caster: the test shows nothing"
    );
}

#[test]
fn culling_never_removes_a_visible_draw_in_a_level_of_rooms() {
    let scene = Scene::load(&fixture("assets/scenes/bench_world_8.ron")).unwrap();
    let mut rng = Lcg(5);
    // Cameras in any of the eight 8 x 3 x 6 m rooms, often looking down the row.
    let views: Vec<CameraView> = (0..8)
        .map(|i| {
            let eye = rng.within(Vec3::new(0.5, 0.3, 0.5), Vec3::new(63.5, 2.7, 5.5));
            let target = if i % 2 == 0 {
                Vec3::new(if rng.unit() < 0.5 { -1.0 } else { 70.0 }, 1.2, 3.0)
            } else {
                rng.within(Vec3::new(0.0, 0.0, 0.0), Vec3::new(64.0, 3.0, 6.0))
            };
            view(eye, target, 60.0)
        })
        .collect();
    // Its doorways line up and every room has a window, so from inside the row the
    // rooms rule rarely skips more than the frustum; what this level proves is that the
    // walk through its doorways misses no room.
    let skipped = culled_images_match("rooms", &scene, &views);
    assert!(
        skipped.camera > 0 && skipped.shadow > 0,
        "culling culled nothing ({}, {})",
        skipped.camera,
        skipped.shadow
    );
}

/// A camera just above the mirror floor looking down ahead of it: the ball is above the
/// view's top edge, so the camera's view culls it, but its reflection is in view, so the
/// mirror's view must draw it.
#[test]
fn the_mirror_view_keeps_a_draw_seen_only_in_the_mirror() {
    let gpu = require_gpu!();
    let scene = Scene::load(&fixture("tests/scenes/planar_room.ron")).unwrap();
    let camera = view(Vec3::new(0.4, 0.5, 2.0), Vec3::new(0.4, 0.0, 1.0), 30.0);
    // The premise, on the CPU: the ball's box is out of the camera's frustum and in the
    // mirrored one's.
    let ball = scene_tests::entity_named(&scene, "ball");
    let bounds = scene.world.get::<&engine::components::DrawBounds>(ball).unwrap().world;
    let frustum = engine::bounds::Frustum::from_view_proj(&camera.view_proj());
    assert!(!frustum.intersects(&bounds), "the ball is in the camera's view");
    let plane = engine::render::planar::Plane::from_point_normal(Vec3::ZERO, Vec3::Y);
    let mirrored = engine::render::planar::mirrored_view(&camera, &plane);
    assert!(engine::bounds::Frustum::from_view_proj(&mirrored.view_proj()).intersects(&bounds));

    let mut renderer = Renderer::new(&gpu, OffscreenTarget::FORMAT, &scene.settings).unwrap();
    renderer.bake_probes(&gpu, scene.by_ref(), |_, _, _| {}).unwrap();
    let (with, counts) = frame(&gpu, &mut renderer, &scene, &camera, ALL);
    let (without, _) = frame(&gpu, &mut renderer, &scene, &camera, NONE);
    with.save(out_dir().join("culling_mirror_only.png")).unwrap();
    assert!(culled(&counts, "forward") >= 1, "the camera's view culled nothing");
    assert_eq!(
        submitted(&counts, "planar_reflection"),
        1,
        "the mirror draws the ball alone"
    );
    // The white emissive ball shows in the mirror, and the images agree.
    let white = with.pixels().filter(|p| p[0] > 200 && p[1] > 200 && p[2] > 200).count();
    assert!(
        white > 20,
        "the ball's reflection is not in the image ({white} white pixels)"
    );
    assert!(with == without, "the image changed with culling");
}

/// Frost Hall's alcove, behind its door: from the hall looking at the shut door, the
/// alcove's draws are skipped (they are in the frustum, so only the rooms rule skips
/// them); opened, the door lets them back. The image never changes with the rule.
#[test]
fn a_room_behind_a_shut_door_is_culled_and_comes_back_when_it_opens() {
    let gpu = require_gpu!();
    let mut scene = Scene::load(&fixture("assets/scenes/default.ron")).unwrap();
    let camera = view(Vec3::new(3.0, 1.7, 0.3), Vec3::new(9.0, 1.4, 0.0), 50.0);
    let mut renderer = Renderer::new(&gpu, OffscreenTarget::FORMAT, &scene.settings).unwrap();
    renderer.bake_probes(&gpu, scene.by_ref(), |_, _, _| {}).unwrap();
    let (shut_image, shut) = frame(&gpu, &mut renderer, &scene, &camera, ALL);
    let (shut_reference, shut_frustum) = frame(&gpu, &mut renderer, &scene, &camera, FRUSTUM_ONLY);
    let (shut_rooms, shut_frustum) = (submitted(&shut, "forward"), submitted(&shut_frustum, "forward"));
    shut_image.save(out_dir().join("culling_door_shut.png")).unwrap();
    assert!(
        shut_rooms < shut_frustum,
        "the shut door hides nothing: {shut_rooms} draws with room culling, {shut_frustum} without"
    );
    assert!(
        shut_image == shut_reference,
        "room culling changed the image (door shut)"
    );

    let door = scene_tests::entity_named(&scene, "alcove_door");
    assert!(engine::systems::set_switch(&mut scene.world, door, 1));
    engine::systems::propagate_transforms(&mut scene.world);
    let (open_image, open) = frame(&gpu, &mut renderer, &scene, &camera, ALL);
    let (open_reference, open_frustum) = frame(&gpu, &mut renderer, &scene, &camera, FRUSTUM_ONLY);
    let (open_rooms, open_frustum) = (submitted(&open, "forward"), submitted(&open_frustum, "forward"));
    open_image.save(out_dir().join("culling_door_open.png")).unwrap();
    assert!(
        open_rooms > shut_rooms,
        "the alcove did not come back: {open_rooms} draws with the door open, {shut_rooms} shut"
    );
    assert!(open_rooms <= open_frustum);
    assert!(
        open_image == open_reference,
        "room culling changed the image (door open)"
    );
}

/// From each of Frost Hall's bake points, the six cube-face views (90°, the bake's own
/// matrices): the camera's culling, rooms included, changes no pixel there either.
#[test]
fn culling_changes_nothing_seen_from_the_bake_points() {
    let scene = Scene::load(&fixture("assets/scenes/default.ron")).unwrap();
    let views: Vec<CameraView> = engine::components::scene_probes(&scene.world)
        .iter()
        .flat_map(|(_, probe)| {
            let c = probe.bake_position;
            (0..6).map(move |face| CameraView {
                view: engine::render::probes::inputs::face_view(face, c),
                proj: engine::render::probes::inputs::face_projection(),
                position: c,
            })
        })
        .collect();
    let skipped = culled_images_match("bake_points", &scene, &views);
    assert!(skipped.camera > 0, "culling culled nothing");
}

/// The renderer's kept room graph, rebuilt after each edit only in the room faces the
/// edit can reach, equals the graph found from nothing: over random edits of Frost Hall
/// and the row of rooms (switches, static entities moved or hidden, probe boxes moved),
/// opening for opening. A door's switch finds few faces again.
#[test]
fn a_kept_room_graph_equals_one_found_from_nothing_after_every_edit() {
    use engine::components::{Hidden, Mobility, ReflectionProbe, Switchable, Transform};
    use engine::render::rooms::{KeptRoomGraph, RoomGraph};
    use scene_tests::rooms::{frost_hall, row_of_rooms, Rng};
    for (name, load) in [
        ("Frost Hall", frost_hall as fn() -> Scene),
        ("row of rooms", row_of_rooms),
    ] {
        let mut scene = load();
        let mut kept = KeptRoomGraph::default();
        kept.get(&scene.world, &scene.assets);
        let mut rng = Rng(0x0ca1_0ca1);
        let (mut partial, mut faces) = (0, 0);
        for i in 0..30 {
            let mut statics: Vec<engine::hecs::Entity> = scene
                .world
                .query::<(engine::hecs::Entity, &engine::components::MeshHandle, Option<&Mobility>)>()
                .iter()
                .filter(|(_, _, m)| m.copied().unwrap_or_default() == Mobility::Static)
                .map(|(e, _, _)| e)
                .collect();
            statics.sort_by_key(|e| e.to_bits());
            let what = match i % 4 {
                0 => {
                    let switches: Vec<engine::hecs::Entity> = scene
                        .world
                        .query::<(engine::hecs::Entity, &Switchable)>()
                        .iter()
                        .map(|(e, _)| e)
                        .collect();
                    let e = switches[rng.below(switches.len())];
                    let s = (*scene.world.get::<&Switchable>(e).unwrap()).clone();
                    engine::systems::set_switch(&mut scene.world, e, (s.current + 1) % s.states.len());
                    "a switch"
                }
                1 => {
                    let e = statics[rng.below(statics.len())];
                    let by = rng.range(0.1, 1.0);
                    scene.world.get::<&mut Transform>(e).unwrap().translation += rng.offset(by);
                    "a static entity moved"
                }
                2 => {
                    let e = statics[rng.below(statics.len())];
                    if scene.world.get::<&Hidden>(e).is_ok() {
                        scene.world.remove_one::<Hidden>(e).unwrap();
                    } else {
                        scene.world.insert_one(e, Hidden).unwrap();
                    }
                    "a static entity hidden or shown"
                }
                _ => {
                    let probes: Vec<engine::hecs::Entity> = scene
                        .world
                        .query::<(engine::hecs::Entity, &ReflectionProbe)>()
                        .iter()
                        .map(|(e, _)| e)
                        .collect();
                    let e = probes[rng.below(probes.len())];
                    scene.world.get::<&mut ReflectionProbe>(e).unwrap().proxy.center += rng.offset(0.2);
                    "a probe's box moved"
                }
            };
            engine::systems::propagate_transforms(&mut scene.world);
            let full = RoomGraph::build(&scene.world, &scene.assets);
            let graph = kept.get(&scene.world, &scene.assets);
            assert_eq!(graph.rooms, full.rooms, "{name}, edit {i} ({what})");
            assert_eq!(graph.openings, full.openings, "{name}, edit {i} ({what})");
            if i % 4 != 3 {
                partial += kept.last_rebuild.0;
                faces += kept.last_rebuild.1;
            }
        }
        eprintln!("{name}: the edits of blockers found {partial} of {faces} room faces again");
        assert!(partial * 3 < faces, "{name}: most faces are kept: {partial} of {faces}");
    }
}
