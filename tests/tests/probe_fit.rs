//! Fitting probes to rooms and measuring proxy boxes (`engine::render::probes::fit`), against a CPU
//! ray cast of the same triangles: Frost Hall's fitted boxes are its shipped ones (door
//! shut and open); the error figures equal those a brute-force ray cast gives; the
//! proxy-error debug view is zero in a room that is its own box and, for a box shrunk by
//! a metre, marks the walls with the angle the same formula gives on the CPU.

use engine::components::ReflectionProbe;
use engine::glam::{Mat4, Vec3};
use engine::render::probes::fit::{
    angle_deg, fit_proxy, mean_and_p95, proxy_error, sphere_directions, RoomSample, ERROR_DIRECTIONS, FIT_DIRECTIONS,
    REFLECTOR_DIRECTIONS, REFLECTOR_LIFT,
};
use engine::scene::{parse_scene, Scene};
use engine::static_geometry::StaticGeometry;
use scene_tests::raycast::{Pinhole, Ray, RayCaster};
use scene_tests::{out_dir, require_gpu, srgb_to_linear};

fn probes(scene: &Scene) -> Vec<ReflectionProbe> {
    engine::components::scene_probes(&scene.world)
        .into_iter()
        .map(|(_, p)| p)
        .collect()
}

/// Frost Hall with its door in `door` state at the start.
fn frost_hall(door: &str) -> Scene {
    let path = engine::scene::default_scene_path().unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert_eq!(
        text.matches("initial: \"closed\"").count(),
        1,
        "the door is the one switch that starts closed"
    );
    let text = text.replace("initial: \"closed\"", &format!("initial: \"{door}\""));
    Scene::from_file(&path, &parse_scene(&path, &text).unwrap()).unwrap()
}

#[test]
fn frost_halls_fitted_boxes_are_its_shipped_boxes() {
    for door in ["closed", "open"] {
        let scene = frost_hall(door);
        for probe in probes(&scene) {
            let geometry = StaticGeometry::of_world(&scene.world, &scene.assets, &probe.hidden);
            let fit = fit_proxy(&RoomSample::cast(&geometry, probe.bake_position, FIT_DIRECTIONS)).unwrap();
            let (from, to) = (probe.proxy.bounds(), fit.proxy.bounds());
            let moved = (to.min - from.min).abs().max((to.max - from.max).abs()).max_element();
            eprintln!(
                "door {door}: {} fitted {:?}, faces moved at most {moved:.4} m",
                probe.name, fit.proxy
            );
            assert!(
                moved < 0.01,
                "door {door}: {}: {:?} vs shipped {:?}",
                probe.name,
                fit.proxy,
                probe.proxy
            );
            assert_eq!(fit.yaw_deg, 0.0);
        }
    }
}

/// The error figures by the module's definition, with every ray cast by the tests' own
/// brute-force caster instead of the engine's BVH.
fn figures_by_brute_force(scene: &Scene, probe: &ReflectionProbe) -> (f32, f32, f32) {
    let caster = RayCaster::new(scene);
    let skip: Vec<_> = transparent_or_moving(scene);
    let cast = |origin: Vec3, dir: Vec3| caster.cast_excluding(&Ray { origin, dir }, &skip);
    let c = probe.bake_position;
    let reflectors: Vec<(Vec3, Vec3)> = sphere_directions(REFLECTOR_DIRECTIONS)
        .into_iter()
        .filter_map(|d| cast(c, d).filter(|h| h.face_normal.dot(d) < 0.0))
        .map(|h| (h.position + h.face_normal * REFLECTOR_LIFT, h.face_normal))
        .filter(|(p, _)| probe.influence.contains(*p))
        .collect();
    let world_to_box = probe.proxy.world_to_unit();
    let directions = sphere_directions(ERROR_DIRECTIONS);
    let mut per_direction = Vec::new();
    let mut hits = 0;
    for d in &directions {
        let Some(hit) = cast(c, *d) else { continue };
        hits += 1;
        let p = hit.position;
        let errors: Vec<f32> = reflectors
            .iter()
            .filter(|(s, n)| (p - *s).dot(*n) > 0.0)
            .filter(|(s, _)| {
                let to_p = p - *s;
                let length = to_p.length() - 2.0 * REFLECTOR_LIFT;
                cast(*s, to_p / to_p.length()).is_none_or(|h| h.t >= length)
            })
            .map(|(s, _)| angle_deg(engine::lc::local_correct(*s, p - *s, &world_to_box, c), p - c))
            .collect();
        if !errors.is_empty() {
            per_direction.push(errors.iter().sum::<f32>() / errors.len() as f32);
        }
    }
    let (mean, p95) = mean_and_p95(&mut per_direction);
    (mean, p95, 1.0 - hits as f32 / directions.len() as f32)
}

fn transparent_or_moving(scene: &Scene) -> Vec<engine::hecs::Entity> {
    use engine::components::{Material, Mobility};
    scene
        .world
        .query::<(engine::hecs::Entity, &Material, Option<&Mobility>)>()
        .iter()
        .filter(|(_, m, mobility)| {
            m.transmission > 0.0 || m.base_color[3] < 1.0 || *mobility == Some(&Mobility::Dynamic)
        })
        .map(|(e, _, _)| e)
        .collect()
}

#[test]
fn the_error_figures_agree_with_a_brute_force_ray_cast() {
    let scene = frost_hall("closed");
    for probe in probes(&scene) {
        let geometry = StaticGeometry::of_world(&scene.world, &scene.assets, &probe.hidden);
        let engine = proxy_error(&geometry, &probe);
        let (mean, p95, escaped) = figures_by_brute_force(&scene, &probe);
        eprintln!(
            "{}: engine {engine:?}; brute force mean {mean:.3} p95 {p95:.3} escaped {escaped:.4}",
            probe.name
        );
        // The two casters disagree only on rays through triangle edges.
        assert!(
            (engine.mean_deg - mean).abs() <= 0.02 * mean.max(0.1),
            "{}: {engine:?} vs {mean}",
            probe.name
        );
        assert!(
            (engine.p95_deg - p95).abs() <= 0.05 * p95.max(0.1),
            "{}: {engine:?} vs {p95}",
            probe.name
        );
        assert!(
            (engine.escaped - escaped).abs() < 0.005,
            "{}: {engine:?} vs {escaped}",
            probe.name
        );
    }
}

/// The debug view's error at a pixel, decoded from its colour (green 0°, yellow 3°,
/// red 10°; the room renders with the Clamp tone map, so colours arrive as shaded);
/// None for the grey of no probe.
fn decoded_error(pixel: [u8; 4]) -> Option<f32> {
    let (r, g, b) = (
        srgb_to_linear(pixel[0]),
        srgb_to_linear(pixel[1]),
        srgb_to_linear(pixel[2]),
    );
    if b > 0.1 {
        None
    } else if g > 0.999 {
        Some(3.0 * r)
    } else {
        Some(3.0 + 7.0 * (1.0 - g))
    }
}

/// The shader's formula on the CPU: the lookup of `p` along the ray from `eye` (entered
/// into the box first) against the true direction.
fn expected_error(probe: &ReflectionProbe, eye: Vec3, p: Vec3) -> f32 {
    let world_to_box: Mat4 = probe.proxy.world_to_unit();
    let d = p - eye;
    let (o, db) = (world_to_box.transform_point3(eye), world_to_box.transform_vector3(d));
    let t1 = (Vec3::NEG_ONE - o) / db;
    let t2 = (Vec3::ONE - o) / db;
    let enter = t1.min(t2).max_element().max(0.0);
    let lookup = engine::lc::local_correct(eye + d * enter, d, &world_to_box, probe.bake_position);
    angle_deg(lookup, p - probe.bake_position)
}

fn render_error_view(gpu: &engine::gpu::Gpu, scene: &mut Scene, name: &str) -> image::RgbaImage {
    scene.settings.debug_view = engine::settings::DebugView::ProxyError;
    let image = scene_tests::render(gpu, scene, None, (192, 128)).unwrap();
    image.save(out_dir().join(format!("{name}.png"))).unwrap();
    image
}

#[test]
fn the_debug_view_is_zero_on_the_room_and_marks_a_shrunk_boxs_walls() {
    let gpu = require_gpu!();
    let path = "tests/scenes/lc_room.ron";
    let mut file = scene_tests::scene_file(path);
    let mut exact = scene_tests::build_scene(path, &file);
    let image = render_error_view(&gpu, &mut exact, "proxy_error_exact");
    let texel = probes(&exact)[0].resolution as f32;
    let texel_deg = (2.0 / texel).atan().to_degrees();
    let errors: Vec<Option<f32>> = image.pixels().map(|p| decoded_error(p.0)).collect();
    let off = errors.iter().filter(|e| e.is_none_or(|e| e > texel_deg * 0.5)).count();
    eprintln!(
        "own box: {off} of {} pixels over half a texel ({texel_deg:.2}°)",
        errors.len()
    );
    assert!(
        off * 1000 < errors.len(),
        "{off} pixels off in a room that is its own box"
    );

    // The box shrunk by a metre each way (applying to the room as before): the walls
    // are off, by what the CPU says.
    let probe = file.entities.iter_mut().find(|e| e.name == "probe").unwrap();
    probe.transform.scale = [5.0, 2.0, 7.0];
    probe.probe.as_mut().unwrap().influence = Some(engine::scene::BoxDesc {
        center: [0.0, 1.5, 0.0],
        size: [7.0, 4.0, 9.0],
        rotation_deg: [0.0; 3],
    });
    let mut shrunk = scene_tests::build_scene(path, &file);
    let image = render_error_view(&gpu, &mut shrunk, "proxy_error_shrunk");
    let probe = probes(&shrunk)[0].clone();
    let caster = RayCaster::new(&shrunk);
    let camera = Pinhole::new(&shrunk, shrunk.camera(None).unwrap(), (192, 128));
    let (mut compared, mut agree, mut marked) = (0, 0, 0);
    for (x, y, pixel) in image.enumerate_pixels() {
        let Some(hit) = caster.cast(&camera.ray(x, y, (192, 128))) else {
            continue;
        };
        let want = expected_error(&probe, camera.position, hit.position);
        let Some(got) = decoded_error(pixel.0) else {
            compared += 1;
            continue;
        };
        // Past 10° the colour saturates; within a pixel of an edge the hit may differ.
        if want > 9.5 {
            marked += usize::from(got > 9.0);
            compared += 1;
            agree += usize::from(got > 9.0);
            continue;
        }
        compared += 1;
        marked += usize::from(got > 1.0);
        agree += usize::from((got - want).abs() < 0.25 + 0.03 * want);
    }
    eprintln!("shrunk box: {agree} of {compared} pixels agree with the CPU, {marked} marked over 1°");
    assert!(agree * 100 >= compared * 98, "{agree} of {compared}");
    assert!(
        marked * 2 > compared,
        "most of the room is off the shrunk box: {marked} of {compared}"
    );
    // And the figures say so too.
    let geometry = StaticGeometry::of_world(&shrunk.world, &shrunk.assets, &[]);
    let before = proxy_error(
        &StaticGeometry::of_world(&exact.world, &exact.assets, &[]),
        &probes(&exact)[0],
    );
    let after = proxy_error(&geometry, &probe);
    eprintln!("figures: own box {before:?}; shrunk {after:?}");
    assert!(before.p95_deg < before.texel_deg * 0.1, "{before:?}");
    assert!(after.mean_deg > 1.0, "{after:?}");
}
