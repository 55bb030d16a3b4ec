//! Point lights' cube shadow maps against a CPU ray cast of the same triangles
//! (`tests/scenes/lamp_rooms.ron`: two rooms, a doorway, a lamp in the west room that LC
//! cannot shadow, a dynamic crate before the west wall). For each pixel whose camera ray
//! hits the surface under test, the ray cast says whether the lamp sees the point; the
//! GPU's lamp light there is the frame with the lamp less the frame without it. Pixels
//! within two of a ray-cast shadow edge are left out (the PCF penumbra). In the frame
//! tests reflections are off, so only the frame's direct light is under test; the bakes
//! are tested on their own: the dark room's probe, texel by texel against the same ray
//! cast from its bake point.

use engine::components::Light;
use engine::hecs::Entity;
use engine::render::target::OffscreenTarget;
use engine::render::Renderer;
use engine::scene::Scene;
use scene_tests::raycast::{Hit, Pinhole, Ray, RayCaster};
use scene_tests::{out_dir, require_gpu};

const SIZE: (u32, u32) = (240, 135);

fn load(point_lights: u32) -> Scene {
    let mut scene = Scene::load(&scene_tests::fixture("tests/scenes/lamp_rooms.ron")).unwrap();
    scene.settings.shadows.point_lights = point_lights;
    scene.settings.reflections.lc = false;
    scene
}

fn render(gpu: &engine::gpu::Gpu, scene: &Scene, camera: &str) -> image::RgbaImage {
    let mut renderer = scene_tests::baked_renderer(gpu, scene);
    let view = scene_tests::camera_view(scene, Some(camera), SIZE).unwrap();
    renderer.render_image(gpu, scene.by_ref(), &view, SIZE).unwrap()
}

/// One frame of `scene` from `view` into `target`: what the shadow pass did, and the image.
fn render_frame(
    gpu: &engine::gpu::Gpu,
    renderer: &mut Renderer,
    scene: &Scene,
    view: &engine::render::CameraView,
    target: &OffscreenTarget,
) -> (engine::render::shadow_map::ShadowWork, image::RgbaImage) {
    let output = engine::render::FrameOutput {
        view: &target.view,
        format: target.format,
        size: SIZE,
    };
    let cpu = renderer.render(gpu, scene.by_ref(), view, output).unwrap();
    (cpu.shadow, target.read_rgba8(&gpu.device, &gpu.queue).unwrap())
}

/// Where the lamp stands.
fn lamp_position(scene: &Scene) -> engine::glam::Vec3 {
    let lamp = scene_tests::entity_named(scene, "lamp");
    let global = scene.world.get::<&engine::components::GlobalTransform>(lamp).unwrap();
    global.translation()
}

/// Whether the ray from `hit` to the lamp at `lamp_at` reaches it, past every entity but
/// those in `skip`.
fn lamp_reaches(caster: &RayCaster, skip: &[Entity], lamp_at: engine::glam::Vec3, hit: &Hit) -> bool {
    let origin = hit.position + hit.normal * 1e-3;
    let to_lamp = lamp_at - origin;
    let ray = Ray {
        origin,
        dir: to_lamp.normalize(),
    };
    !caster
        .cast_excluding(&ray, skip)
        .is_some_and(|h| h.t < to_lamp.length() - 1e-3)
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
    let lamp_at = lamp_position(scene);
    (0..SIZE.1)
        .flat_map(|y| (0..SIZE.0).map(move |x| (x, y)))
        .map(|(x, y)| {
            let hit = caster.cast(&pinhole.ray(x, y, SIZE))?;
            if hit.entity != target || !keep(hit.position) {
                return None;
            }
            Some(lamp_reaches(&caster, &[], lamp_at, &hit))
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

/// The east probe's radiance (level 0, red channel, linear), per face, row and column.
fn east_radiance(gpu: &engine::gpu::Gpu, renderer: &Renderer, scene: &Scene) -> Vec<f32> {
    let probe = scene_tests::entity_named(scene, "east_probe");
    let slot = renderer.probe_atlas().slot(probe).unwrap();
    let cube = renderer
        .probe_atlas()
        .download(gpu, slot, engine::render::ProbeTexture::Radiance)
        .unwrap();
    cube.format
        .decode_image(&cube.levels[0], cube.size)
        .iter()
        .map(|t| t[0])
        .collect()
}

/// Per texel of the east probe's base level (face, row, column): None where its ray from
/// the bake point sees no surface, else whether the lamp sees the surface point there.
/// The crate, dynamic, is in no bake and casts into none.
fn east_texels_lamp_sees(scene: &Scene) -> (u32, Vec<Option<bool>>) {
    let caster = RayCaster::new(scene);
    let skip = [scene_tests::entity_named(scene, "crate")];
    let probe = scene_tests::entity_named(scene, "east_probe");
    let (c, size) = {
        let p = scene.world.get::<&engine::components::ReflectionProbe>(probe).unwrap();
        (p.bake_position, p.resolution)
    };
    let lamp_at = lamp_position(scene);
    let texels = (0..6)
        .flat_map(|face| (0..size).flat_map(move |y| (0..size).map(move |x| (face, x, y))))
        .map(|(face, x, y)| {
            let (right, up, forward) = engine::render::probes::inputs::FACE_BASES[face];
            let s = (x as f32 + 0.5) / size as f32 * 2.0 - 1.0;
            let t = (y as f32 + 0.5) / size as f32 * 2.0 - 1.0;
            let dir = (forward + right * s - up * t).normalize();
            let hit = caster.cast_excluding(&Ray { origin: c, dir }, &skip)?;
            Some(lamp_reaches(&caster, &skip, lamp_at, &hit))
        })
        .collect();
    (size, texels)
}

/// How the lamp's light in the east probe's bake (`lit` less `unlit`) agrees with the ray
/// cast: texels whose surface the lamp does not see gain no more than the 16-bit
/// format's noise (1/1000 of the unlit value plus 1/4096), texels it sees gain more
/// (the dimmest, far and grazing, gain 20 times that). Texels beside one of the other
/// answer (on the face) are left out. Returns (disagreeing, compared, hidden compared).
fn bake_disagreements(size: u32, reference: &[Option<bool>], lit: &[f32], unlit: &[f32]) -> (usize, usize, usize) {
    let at = |face: u32, x: i64, y: i64| -> Option<Option<bool>> {
        let inside = (0..size as i64).contains(&x) && (0..size as i64).contains(&y);
        inside.then(|| reference[((face * size) as i64 * size as i64 + y * size as i64 + x) as usize])
    };
    let (mut wrong, mut n, mut hidden) = (0, 0, 0);
    for face in 0..6u32 {
        for y in 0..size as i64 {
            for x in 0..size as i64 {
                let Some(Some(sees)) = at(face, x, y) else { continue };
                let near_edge =
                    (-1..=1).any(|dy| (-1..=1).any(|dx| at(face, x + dx, y + dy).is_some_and(|r| r != Some(sees))));
                if near_edge {
                    continue;
                }
                let i = ((face * size) as i64 * size as i64 + y * size as i64 + x) as usize;
                let gain = lit[i] - unlit[i];
                let noise = unlit[i] * 1e-3 + 1.0 / 4096.0;
                let agrees = if sees { gain > noise } else { gain.abs() <= noise };
                if !agrees && std::env::var("DEBUG_TEXELS").is_ok() {
                    eprintln!("face {face} ({x}, {y}) sees {sees} gain {gain} unlit {}", unlit[i]);
                }
                n += 1;
                hidden += usize::from(!sees);
                wrong += usize::from(!agrees);
            }
        }
    }
    (wrong, n, hidden)
}

/// The dark room's probe holds no lamp light: where the shared wall hides the lamp from
/// a surface the east probe sees, its bake (a surface bake relit, as every bake is) is
/// what it is without the lamp; through the doorway it holds the lamp's light. A relight
/// without the lamp's shadow map leaks the lamp through the wall, and this fails.
#[test]
fn the_dark_rooms_probe_holds_no_lamp_light() {
    let gpu = require_gpu!();
    let bake = |scene: &Scene, relight: Option<engine::render::variant::FrameVariant>| {
        let mut renderer = Renderer::new(&gpu, OffscreenTarget::FORMAT, &scene.settings).unwrap();
        if let Some(frame) = relight {
            renderer.use_relight_variant(&gpu, frame).unwrap();
        }
        renderer.bake_probes(&gpu, scene.by_ref(), |_, _, _| {}).unwrap();
        east_radiance(&gpu, &renderer, scene)
    };
    let sixteen_bit = |mut scene: Scene| {
        scene.settings.bake.format = engine::settings::ProbeStorage::Float16;
        scene
    };
    let scene = sixteen_bit(load(2));
    let (size, reference) = east_texels_lamp_sees(&scene);
    let unlit = bake(&sixteen_bit(without_lamp(load(2))), None);
    let lit = bake(&scene, None);
    let (wrong, n, hidden) = bake_disagreements(size, &reference, &lit, &unlit);
    eprintln!("east probe's bake: {wrong} of {n} texels disagree with the ray cast ({hidden} hidden from the lamp)");
    assert!(
        hidden > 500 && n - hidden > 50,
        "the probe sees both: {hidden} hidden of {n}"
    );
    assert!(wrong * 100 <= n, "{wrong} of {n} disagree");

    // The relight's variant without shadow maps: the wall lets the lamp through.
    let mut leaky = engine::render::probes::inputs::RADIANCE_FRAME;
    leaky
        .features
        .remove(engine::render::variant::FrameFeatures::SHADOW_MAPS);
    let leaked = bake(&scene, Some(leaky));
    let (wrong_leaky, _, _) = bake_disagreements(size, &reference, &leaked, &unlit);
    eprintln!("without the lamp's map in the relight: {wrong_leaky} of {n} disagree");
    assert!(
        wrong_leaky * 2 >= hidden,
        "the leak is caught: {wrong_leaky} of {hidden} hidden"
    );
}

/// Kept faces are the faces drawn again: over frames in which the crate stands still,
/// then moves, the frame with `shadows.keep_unchanged` is the frame without it byte for
/// byte. With nothing moving the lamp's six faces are kept; when the crate moves, only
/// the faces it was or is in are drawn again.
#[test]
fn kept_lamp_faces_are_the_faces_drawn_again() {
    let gpu = require_gpu!();
    let mut frames = Vec::new();
    for keep in [true, false] {
        let mut scene = load(2);
        scene.settings.shadows.keep_unchanged = keep;
        let mut renderer = scene_tests::baked_renderer(&gpu, &scene);
        let view = scene_tests::camera_view(&scene, Some("west_camera"), SIZE).unwrap();
        let target = OffscreenTarget::new(&gpu.device, SIZE);
        let crate_entity = scene_tests::entity_named(&scene, "crate");
        let mut run = Vec::new();
        for frame in 0..4 {
            if frame == 3 {
                scene
                    .world
                    .get::<&mut engine::components::Transform>(crate_entity)
                    .unwrap()
                    .translation
                    .z -= 0.3;
                engine::systems::propagate_transforms(&mut scene.world);
            }
            run.push(render_frame(&gpu, &mut renderer, &scene, &view, &target));
        }
        frames.push(run);
    }
    let (kept, drawn) = (&frames[0], &frames[1]);
    for (frame, ((k, kept_image), (d, drawn_image))) in kept.iter().zip(drawn).enumerate() {
        eprintln!(
            "frame {frame}: kept run drew {} faces and kept {}; the other drew {}",
            k.layers_rendered, k.layers_kept, d.layers_rendered
        );
        assert_eq!(d.layers_rendered, 6, "without keeping, every face every frame");
        assert!(kept_image == drawn_image, "frame {frame}: kept faces changed the image");
    }
    assert_eq!((kept[0].0.layers_rendered, kept[0].0.layers_kept), (6, 0));
    for still in &kept[1..3] {
        assert_eq!((still.0.layers_rendered, still.0.layers_kept), (0, 6), "nothing moved");
    }
    let moved = kept[3].0;
    assert!(
        (1..6).contains(&moved.layers_rendered) && moved.layers_rendered + moved.layers_kept == 6,
        "the crate's faces only: {moved:?}"
    );
    assert_eq!(moved.bytes_written, moved.layers_rendered as u64 * 512 * 512 * 4);
}

/// A face that looks at nothing the camera sees is not drawn, and the frame is the frame
/// that draws all six (culling off) byte for byte: looking straight down at a patch of
/// the east floor, of the lamp's faces only the one toward it is needed.
#[test]
fn faces_no_view_sees_are_skipped() {
    let gpu = require_gpu!();
    let mut frames = Vec::new();
    for culling in [true, false] {
        let mut scene = load(2);
        scene.settings.culling.frustum = culling;
        let mut renderer = scene_tests::baked_renderer(&gpu, &scene);
        let view = scene_tests::camera_view(&scene, Some("floor_camera"), SIZE).unwrap();
        let target = OffscreenTarget::new(&gpu.device, SIZE);
        frames.push(render_frame(&gpu, &mut renderer, &scene, &view, &target));
    }
    let ((culled, culled_image), (all, all_image)) = (&frames[0], &frames[1]);
    eprintln!(
        "faces drawn: {} with culling, {} without",
        culled.layers_rendered, all.layers_rendered
    );
    culled_image
        .save(out_dir().join("lamp_rooms_floor_camera.png"))
        .unwrap();
    assert_eq!(all.layers_rendered, 6);
    assert!(culled.layers_rendered < 6, "a face is skipped: {culled:?}");
    assert!(culled_image == all_image, "skipping faces changed the frame");
}
