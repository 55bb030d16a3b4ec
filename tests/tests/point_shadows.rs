//! Point lights' cube shadow maps against a CPU ray cast of the same triangles
//! (`tests/scenes/lamp_rooms.ron`: two rooms, a doorway, a lamp in the west room that LC
//! cannot shadow, a dynamic crate before the west wall). For each pixel whose camera ray
//! hits the surface under test, the ray cast says whether the lamp sees the point; the
//! GPU's lamp light there is the frame with the lamp less the frame without it. Pixels
//! within two of a ray-cast shadow edge are left out (the PCF penumbra). Reflections are
//! off: the bakes still hold the lamp's light through the wall (the bake's shadows are
//! not part of this step), and only the frame's direct light is under test.

use engine::components::Light;
use engine::hecs::Entity;
use engine::render::target::OffscreenTarget;
use engine::render::Renderer;
use engine::scene::Scene;
use scene_tests::raycast::{Pinhole, Ray, RayCaster};
use scene_tests::{out_dir, require_gpu};

const SIZE: (u32, u32) = (240, 135);

fn load(point_lights: u32) -> Scene {
    let mut scene = Scene::load(&scene_tests::fixture("tests/scenes/lamp_rooms.ron")).unwrap();
    scene.settings.shadows.point_lights = point_lights;
    scene.settings.reflections.lc = false;
    scene
}

fn render(gpu: &engine::gpu::Gpu, scene: &Scene, camera: &str) -> image::RgbaImage {
    let mut renderer = Renderer::new(gpu, OffscreenTarget::FORMAT, &scene.settings).unwrap();
    renderer
        .bake_probes(gpu, &scene.world, &scene.assets, &scene.settings, |_, _, _| {})
        .unwrap();
    let view = scene_tests::camera_view(scene, Some(camera), SIZE).unwrap();
    renderer
        .render_image(gpu, &scene.world, &scene.assets, &scene.settings, &view, SIZE)
        .unwrap()
}

/// Per pixel: None off `surface` (or where `keep` rejects the hit point), else whether
/// the lamp sees the point (the ray to it reaches it unblocked).
fn lamp_sees(
    scene: &Scene,
    camera: &str,
    surface: &str,
    keep: impl Fn(engine::glam::Vec3) -> bool,
) -> Vec<Option<bool>> {
    let caster = RayCaster::new(scene);
    let pinhole = Pinhole::new(scene, scene.camera(Some(camera)).unwrap(), SIZE);
    let target = scene_tests::entity_named(scene, surface);
    let lamp = scene_tests::entity_named(scene, "lamp");
    let lamp_at = scene
        .world
        .get::<&engine::components::GlobalTransform>(lamp)
        .unwrap()
        .translation();
    (0..SIZE.1)
        .flat_map(|y| (0..SIZE.0).map(move |x| (x, y)))
        .map(|(x, y)| {
            let hit = caster.cast(&pinhole.ray(x, y, SIZE))?;
            if hit.entity != target || !keep(hit.position) {
                return None;
            }
            let origin = hit.position + hit.normal * 1e-3;
            let to_lamp = lamp_at - origin;
            let blocked = caster
                .cast(&Ray {
                    origin,
                    dir: to_lamp.normalize(),
                })
                .is_some_and(|h| h.t < to_lamp.length() - 1e-3);
            Some(!blocked)
        })
        .collect()
}

/// How the lamp's light in the frame (`lit` less `unlit`, red channel, of 255) agrees
/// with `reference`: pixels the lamp sees must gain more than `seen_gain`, pixels it does
/// not see at most 2/255. Returns (disagreeing, compared) pixels away from shadow edges.
fn disagreements(
    lit: &image::RgbaImage,
    unlit: &image::RgbaImage,
    reference: &[Option<bool>],
    seen_gain: i32,
) -> (usize, usize) {
    let (w, h) = (SIZE.0 as i32, SIZE.1 as i32);
    let (mut wrong, mut n) = (0, 0);
    for y in 2..h - 2 {
        for x in 2..w - 2 {
            let Some(sees) = reference[(y * w + x) as usize] else {
                continue;
            };
            let near_edge =
                (-2..=2).any(|dy| (-2..=2).any(|dx| reference[((y + dy) * w + x + dx) as usize] != Some(sees)));
            if near_edge {
                continue;
            }
            n += 1;
            let gain = lit.get_pixel(x as u32, y as u32)[0] as i32 - unlit.get_pixel(x as u32, y as u32)[0] as i32;
            let agrees = if sees { gain > seen_gain } else { gain <= 2 };
            wrong += usize::from(!agrees);
        }
    }
    (wrong, n)
}

/// The frame of `scene` without its lamp.
fn without_lamp(mut scene: Scene) -> Scene {
    let lamps: Vec<Entity> = scene.world.query::<(Entity, &Light)>().iter().map(|(e, _)| e).collect();
    for lamp in lamps {
        scene.world.despawn(lamp).unwrap();
    }
    scene
}

/// The east room's floor: where the shared wall hides the lamp it gets none of its light,
/// where the doorway lets it through it is lit. Without the lamp's cube map the wall
/// hides nothing (the lamp stands in the west probe's box, where LC cannot shadow it).
#[test]
fn a_lamp_stays_in_its_room() {
    let gpu = require_gpu!();
    let east_floor = |p: engine::glam::Vec3| p.x > 0.2;
    let reference = lamp_sees(&load(2), "camera", "floor", east_floor);
    let hidden = reference.iter().filter(|r| **r == Some(false)).count();
    let seen = reference.iter().filter(|r| **r == Some(true)).count();
    assert!(
        hidden > 2000 && seen > 1000,
        "the view holds both: {hidden} hidden, {seen} seen"
    );
    let unlit = render(&gpu, &without_lamp(load(2)), "camera");
    let mut report = Vec::new();
    for point_lights in [2, 0] {
        let lit = render(&gpu, &load(point_lights), "camera");
        lit.save(out_dir().join(format!("lamp_rooms_point_lights_{point_lights}.png")))
            .unwrap();
        let (wrong, n) = disagreements(&lit, &unlit, &reference, 8);
        eprintln!("east floor, shadows.point_lights={point_lights}: {wrong} of {n} pixels disagree with the ray cast");
        report.push((wrong, n));
    }
    let (wrong, n) = report[0];
    assert!(
        wrong * 200 <= n,
        "with cube maps the ray cast holds: {wrong} of {n} disagree"
    );
    let (wrong_off, n_off) = report[1];
    assert!(
        wrong_off * 3 >= n_off,
        "without, the lamp leaks through the wall: {wrong_off} of {n_off}"
    );
}

/// A dynamic crate between the lamp and the west wall shadows the wall where the ray cast
/// puts its shadow.
#[test]
fn a_dynamic_object_casts_the_lamps_shadow_where_the_ray_cast_puts_it() {
    let gpu = require_gpu!();
    let reference = lamp_sees(&load(2), "west_camera", "wall_west", |_| true);
    let shadowed = reference.iter().filter(|r| **r == Some(false)).count();
    assert!(shadowed > 200, "the crate's shadow is in view: {shadowed} pixels");
    let unlit = render(&gpu, &without_lamp(load(2)), "west_camera");
    let lit = render(&gpu, &load(2), "west_camera");
    lit.save(out_dir().join("lamp_rooms_crate_shadow.png")).unwrap();
    let (wrong, n) = disagreements(&lit, &unlit, &reference, 8);
    eprintln!(
        "west wall with the crate's shadow: {wrong} of {n} pixels disagree with the ray cast ({shadowed} shadowed)"
    );
    assert!(wrong * 200 <= n, "{wrong} of {n} disagree");
}
