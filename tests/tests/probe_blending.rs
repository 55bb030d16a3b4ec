//! Normal-aware probe blending: two rooms side by side, A glowing green and B red, share
//! a wall with a doorway, and each room's influence box reaches 1 m into the other
//! through it. The mirror face of the wall in room A must reflect room A alone: with
//! `lc.normal_blend` the share of B's red in it is measured near zero, without it (the
//! influence boxes alone) near half. Across the doorway, on a mirror floor (facing both
//! bake points, reflecting a ceiling that only A's bake sees), the blend stays as
//! continuous as the influence ramps make it: the largest step per 0.1 m is bounded as in
//! `local_cubemaps.rs`'s blending test, a 1 cm margin breaks the bound, and the floor's
//! colours are those of the influence boxes alone.

use engine::components::Transform;
use engine::glam::Vec3;
use engine::render::target::OffscreenTarget;
use engine::render::Renderer;
use engine::scene::{parse_scene, Scene};
use scene_tests::raycast::{Pinhole, Ray};
use scene_tests::{out_dir, require_gpu, srgb_to_linear};
use std::path::Path;

const SIZE: (u32, u32) = (240, 160);
/// The shared wall's faces: room A's at x = -HALF_WALL, room B's at +HALF_WALL.
const HALF_WALL: f32 = 0.1;
/// The doorway through the shared wall spans |z| < DOOR.
const DOOR: f32 = 1.0;

/// What the test varies: whether room A's face of the shared wall is a mirror (else it
/// glows green like the rest of room A), whether one white ceiling spans both rooms,
/// hidden from B's bake (else each room has its own), the probes' blend margin,
/// normal-aware blending, and the camera.
struct Setup {
    mirror_wall: bool,
    shared_ceiling: bool,
    margin: f32,
    normal_blend: bool,
    camera: ([f32; 3], [f32; 3]),
}

fn rooms(setup: &Setup) -> Scene {
    let mirror = "material: Some((base_color: Some((1.0, 1.0, 1.0, 1.0)), metallic: Some(1.0), roughness: Some(0.0)))";
    let glow = |c: &str| format!("material: Some((base_color: Some((0.0, 0.0, 0.0, 1.0)), emissive: Some(({c}))))");
    let (green, red) = (glow("0.0, 0.6, 0.0"), glow("0.6, 0.0, 0.0"));
    let mut entities = vec![format!(
        "(name: \"floor\", transform: (scale: (8.0, 1.0, 6.0)), mesh: Some(Primitive(Plane)), {mirror})"
    )];
    if setup.shared_ceiling {
        entities.push(format!(
            "(name: \"ceiling\", transform: (translation: (0.0, 3.0, 0.0), rotation_deg: (180.0, 0.0, 0.0), scale: (8.0, 1.0, 6.0)), mesh: Some(Primitive(Plane)), {})",
            glow("0.6, 0.6, 0.6")
        ));
    }
    // Each room's shell, facing in: ceiling, outer wall, north and south walls.
    for (room, side, colour) in [("a", -1.0f32, &green), ("b", 1.0, &red)] {
        let cx = 2.0 * side;
        if !setup.shared_ceiling {
            entities.push(format!(
                "(name: \"{room}_ceiling\", transform: (translation: ({cx}, 3.0, 0.0), rotation_deg: (180.0, 0.0, 0.0), scale: (4.0, 1.0, 6.0)), mesh: Some(Primitive(Plane)), {colour})"
            ));
        }
        entities.push(format!(
            "(name: \"{room}_outer\", transform: (translation: ({}, 1.5, 0.0), rotation_deg: (0.0, 0.0, {}), scale: (3.0, 1.0, 6.0)), mesh: Some(Primitive(Plane)), {colour})",
            4.0 * side,
            90.0 * side
        ));
        for (wall, z, turn) in [("north", -3.0, 90.0), ("south", 3.0, -90.0)] {
            entities.push(format!(
                "(name: \"{room}_{wall}\", transform: (translation: ({cx}, 1.5, {z}), rotation_deg: ({turn}, 0.0, 0.0), scale: (4.0, 1.0, 3.0)), mesh: Some(Primitive(Plane)), {colour})"
            ));
        }
        // The room's face of the shared wall, on both sides of the doorway.
        let face = if room == "a" && setup.mirror_wall {
            mirror
        } else {
            colour.as_str()
        };
        let half = (3.0 - DOOR) / 2.0;
        for (part, z) in [("n", -(DOOR + half)), ("s", DOOR + half)] {
            entities.push(format!(
                "(name: \"{room}_shared_{part}\", transform: (translation: ({}, 1.5, {z}), rotation_deg: (0.0, 0.0, {}), scale: (3.0, 1.0, {})), mesh: Some(Primitive(Plane)), {face})",
                HALF_WALL * side,
                -90.0 * side,
                2.0 * half
            ));
        }
        // Baked at the room's centre; the influence reaches 1 m through the wall, and so
        // does the proxy box: a corrected lookup is defined only inside its box.
        let hide = if room == "b" && setup.shared_ceiling {
            "[\"ceiling\"]"
        } else {
            "[]"
        };
        entities.push(format!(
            "(name: \"{room}_probe\", transform: (translation: ({}, 1.5, 0.0), scale: (5.0, 3.0, 6.0)),
              probe: Some((resolution: 64, blend_margin: {}, bake_point: Some(({cx}, 1.5, 0.0)), hide: {hide},
                           influence: Some((center: ({}, 1.5, 0.0), size: (5.5, 5.0, 8.0))))))",
            1.5 * side,
            setup.margin,
            1.75 * side
        ));
    }
    let ((ex, ey, ez), (tx, ty, tz)) = (
        (setup.camera.0[0], setup.camera.0[1], setup.camera.0[2]),
        (setup.camera.1[0], setup.camera.1[1], setup.camera.1[2]),
    );
    entities.push(format!(
        "(name: \"camera\", transform: (translation: ({ex}, {ey}, {ez}), look_at: Some(({tx}, {ty}, {tz}))), camera: Some((fov_y_deg: 80.0)))"
    ));
    let text = format!(
        "(settings: (tonemap: Clamp, msaa: 1, ambient: (intensity: 0.0), shadows: (mode: None), lc: (normal_blend: {})),
          entities: [{}])",
        setup.normal_blend,
        entities.join(",\n")
    );
    let path = Path::new("two_rooms.ron");
    Scene::from_file(path, &parse_scene(path, &text).unwrap()).unwrap_or_else(|e| panic!("{e}"))
}

fn render(gpu: &engine::gpu::Gpu, scene: &Scene, name: &str) -> image::RgbaImage {
    let image = scene_tests::render(gpu, scene, None, SIZE).unwrap();
    image.save(out_dir().join(format!("{name}.png"))).unwrap();
    image
}

/// Linear radiance of a pixel.
fn linear(image: &image::RgbaImage, x: u32, y: u32) -> [f32; 3] {
    let p = image.get_pixel(x, y).0;
    [0, 1, 2].map(|c| srgb_to_linear(p[c]))
}

/// Room B's share (red over red + green) of what room A's mirror wall reflects, over
/// the pixels whose ray meets that face away from its edges; and their count.
fn share_of_b(gpu: &engine::gpu::Gpu, normal_blend: bool) -> (f32, usize) {
    let scene = rooms(&Setup {
        mirror_wall: true,
        shared_ceiling: false,
        margin: 1.0,
        normal_blend,
        camera: ([-3.2, 1.5, 0.0], [0.0, 1.5, 0.0]),
    });
    let name = if normal_blend {
        "blend_wall_normal"
    } else {
        "blend_wall_plain"
    };
    let image = render(gpu, &scene, name);
    let camera = Pinhole::new(&scene, scene.camera(None).unwrap(), SIZE);
    let (mut red, mut green, mut pixels) = (0.0, 0.0, 0);
    for y in 0..SIZE.1 {
        for x in 0..SIZE.0 {
            let ray: Ray = camera.ray(x, y, SIZE);
            if ray.dir.x <= 1e-4 {
                continue;
            }
            let hit: Vec3 = ray.origin + ray.dir * ((-HALF_WALL - ray.origin.x) / ray.dir.x);
            let on_face = hit.z.abs() > DOOR + 0.1 && hit.z.abs() < 2.9 && hit.y > 0.1 && hit.y < 2.9;
            if on_face {
                let [r, g, _] = linear(&image, x, y);
                red += r;
                green += g;
                pixels += 1;
            }
        }
    }
    (red / (red + green).max(1e-6), pixels)
}

#[test]
fn a_wall_reflects_only_its_own_room() {
    let gpu = require_gpu!();
    let (normal, pixels) = share_of_b(&gpu, true);
    let (plain, _) = share_of_b(&gpu, false);
    eprintln!("room B's share in room A's mirror wall over {pixels} px: {normal:.4} normal-aware, {plain:.4} by influence alone");
    assert!(pixels > 4000, "the wall should fill the view: {pixels}");
    assert!(normal < 0.01, "room B leaks into room A's wall: {normal}");
    // The test can fail: the influence boxes alone give B most of its 0.9 weight there.
    assert!(plain > 0.3, "{plain}");
}

/// Colour of the mirror floor at z = 0 across the doorway, x from -1.5 to 1.5 m in 0.1 m
/// steps (3 x 3 pixels around the point's projection), with the camera moving along, so
/// that the floor point always reflects the ray to the same spot of the ceiling above it:
/// white through A's bake, black through B's (its bake does not see the ceiling). The
/// colour moves only with the weights.
fn doorway_sweep(gpu: &engine::gpu::Gpu, margin: f32, normal_blend: bool, name: &str) -> Vec<[f32; 3]> {
    let mut scene = rooms(&Setup {
        mirror_wall: false,
        shared_ceiling: true,
        margin,
        normal_blend,
        camera: ([-1.5, 2.5, 0.6], [-1.5, 0.0, 0.0]),
    });
    let mut renderer = Renderer::new(gpu, OffscreenTarget::FORMAT, &scene.settings).unwrap();
    // Baked once: the camera moves, the scene does not.
    renderer.bake_probes(gpu, scene.by_ref(), |_, _, _| {}).unwrap();
    let camera = scene_tests::entity_named(&scene, "camera");
    (0..=STEPS)
        .map(|step| {
            let x = -1.5 + 0.1 * step as f32;
            scene.world.get::<&mut Transform>(camera).unwrap().translation.x = x;
            engine::systems::propagate_transforms(&mut scene.world);
            let view = scene_tests::camera_view(&scene, None, SIZE).unwrap();
            let image = renderer.render_image(gpu, scene.by_ref(), &view, SIZE).unwrap();
            if step == STEPS / 2 {
                image.save(out_dir().join(format!("{name}.png"))).unwrap();
            }
            scene_tests::mean_linear_around(&image, &view, Vec3::new(x, 0.0, 0.0), 1)
        })
        .collect()
}

/// The sweep's steps (0.1 m each) across the 2 m where the influences overlap.
const STEPS: usize = 30;

#[test]
fn the_blend_across_a_doorway_stays_continuous() {
    let gpu = require_gpu!();
    let blended = doorway_sweep(&gpu, 1.0, true, "blend_doorway");
    let plain = doorway_sweep(&gpu, 1.0, false, "blend_doorway_plain");
    let hard = doorway_sweep(&gpu, 0.01, true, "blend_doorway_hard");
    let total = (0..3)
        .map(|c| (blended[STEPS][c] - blended[0][c]).abs())
        .fold(0.0, f32::max);
    eprintln!(
        "doorway blend over 31 floor points 0.1 m apart: total change {total:.3}, largest step {:.3} with a 1 m margin, {:.3} with a 1 cm margin",
        scene_tests::max_step(&blended),
        scene_tests::max_step(&hard)
    );
    eprintln!("{blended:.3?}");
    assert!(total > 0.2, "the probes should differ clearly at the ends: {total}");
    assert!(
        scene_tests::max_step(&blended) < 0.15 * total,
        "blend jumps: {blended:?}"
    );
    assert!(
        scene_tests::max_step(&hard) > 0.2 * total,
        "a 1 cm margin should jump: {hard:?}"
    );
    // The floor faces both bake points: normal-aware blending leaves it as it was.
    let moved = blended
        .iter()
        .zip(&plain)
        .flat_map(|(a, b)| (0..3).map(move |c| (a[c] - b[c]).abs()))
        .fold(0.0, f32::max);
    assert!(moved < 1e-3, "the floor's blend changed by {moved}");
}
