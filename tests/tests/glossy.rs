//! Distance-based roughness of probe reflections: a glossy metal floor reflects a wall
//! whose left half glows white (as does the left side wall, so the edge is a clean step). The reflected vertical edge's 10-90% width, measured on
//! the floor in metres across rows at three distances from the wall, grows with the
//! distance when the roughness follows it; without it (`lc.distance_roughness=false`)
//! it does not widen and is much wider near the wall. A mirror floor gives the same
//! pixels either way.

use engine::glam::Vec3;
use engine::scene::{parse_scene, Scene};
use scene_tests::raycast::{Pinhole, Ray};
use scene_tests::{out_dir, require_gpu, srgb_to_linear};
use std::path::Path;

const SIZE: (u32, u32) = (240, 160);

fn room(roughness: f32, distance_roughness: bool) -> Scene {
    let text = format!(
        r#"(
    settings: (tonemap: Clamp, msaa: 1, ambient: (intensity: 0.0), lc: (distance_roughness: {distance_roughness}), shadows: (mode: None)),
    entities: [
        (name: "floor", transform: (scale: (6.0, 1.0, 8.0)), mesh: Some(Primitive(Plane)),
         material: Some((base_color: Some((1.0, 1.0, 1.0, 1.0)), metallic: Some(1.0), roughness: Some({roughness})))),
        (name: "white", transform: (translation: (-1.5, 1.5, -4.0), rotation_deg: (90.0, 0.0, 0.0), scale: (3.0, 1.0, 3.0)),
         mesh: Some(Primitive(Plane)), material: Some((base_color: Some((0.0, 0.0, 0.0, 1.0)), emissive: Some((1.0, 1.0, 1.0))))),
        (name: "white_side", transform: (translation: (-3.0, 1.5, 0.0), rotation_deg: (0.0, 0.0, -90.0), scale: (3.0, 1.0, 8.0)),
         mesh: Some(Primitive(Plane)), material: Some((base_color: Some((0.0, 0.0, 0.0, 1.0)), emissive: Some((1.0, 1.0, 1.0))))),
        (name: "dark", transform: (translation: (1.5, 1.5, -4.0), rotation_deg: (90.0, 0.0, 0.0), scale: (3.0, 1.0, 3.0)),
         mesh: Some(Primitive(Plane)), material: Some((base_color: Some((0.0, 0.0, 0.0, 1.0))))),
        (name: "probe", transform: (translation: (0.0, 1.5, 0.0), scale: (6.0, 3.0, 8.0)), probe: Some((resolution: 256))),
        (name: "camera", transform: (translation: (0.0, 2.2, 3.8), look_at: Some((0.0, 0.0, -2.0))), camera: Some((fov_y_deg: 55.0))),
    ],
)"#
    );
    let path = Path::new("glossy_room.ron");
    Scene::from_file(path, &parse_scene(path, &text).unwrap()).unwrap()
}

/// Where the pixel's ray meets the floor (y = 0), if it does.
fn on_floor(ray: &Ray) -> Option<Vec3> {
    (ray.dir.y < -1e-4).then(|| ray.origin + ray.dir * (-ray.origin.y / ray.dir.y))
}

/// The width in metres (along x, on the floor) of the bright-to-dark edge in the image
/// row whose floor point lies `from_wall` metres from the wall: with n the value scaled
/// to [0, 1] across the row, 6 x the integral of n (1 - n) over the floor's x, which is
/// the width of a linear ramp (and grows with any blur), robust to the profile's noise.
fn edge_width(image: &image::RgbaImage, camera: &Pinhole, from_wall: f32) -> f32 {
    let row = (0..SIZE.1)
        .min_by(|a, b| {
            let z =
                |y| on_floor(&camera.ray(SIZE.0 / 2, y, SIZE)).map_or(f32::INFINITY, |p| (p.z + 4.0 - from_wall).abs());
            z(*a).total_cmp(&z(*b))
        })
        .unwrap();
    let values: Vec<f32> = (0..SIZE.0)
        .map(|x| srgb_to_linear(image.get_pixel(x, row).0[0]))
        .collect();
    let bright = values.iter().cloned().fold(0.0f32, f32::max);
    let dark = values.iter().cloned().fold(1.0f32, f32::min);
    let xs: Vec<Option<f32>> = (0..SIZE.0)
        .map(|x| on_floor(&camera.ray(x, row, SIZE)).map(|p| p.x))
        .collect();
    let mut integral = 0.0;
    for x in 1..SIZE.0 as usize {
        let (Some(a), Some(b)) = (xs[x - 1], xs[x]) else {
            continue;
        };
        let n = ((values[x] - dark) / (bright - dark).max(1e-6)).clamp(0.0, 1.0);
        integral += n * (1.0 - n) * (b - a).abs();
    }
    6.0 * integral
}

fn render(gpu: &engine::gpu::Gpu, scene: &Scene, name: &str) -> image::RgbaImage {
    let image = scene_tests::render(gpu, scene, None, SIZE).unwrap();
    image.save(out_dir().join(format!("{name}.png"))).unwrap();
    image
}

#[test]
fn glossy_reflections_sharpen_near_the_wall_they_reflect() {
    let gpu = require_gpu!();
    let distances = [0.8, 2.4, 4.0];
    let widths = |scene: &Scene, name: &str| {
        let image = render(&gpu, scene, name);
        let camera = Pinhole::new(scene, scene.camera(None).unwrap(), SIZE);
        distances.map(|d| edge_width(&image, &camera, d))
    };
    let with = widths(&room(0.1, true), "glossy_distance");
    let without = widths(&room(0.1, false), "glossy_uniform");
    eprintln!("edge width (m) at {distances:?} m from the wall: distance-based {with:?}, uniform {without:?}");
    assert!(with[0] < with[1] && with[1] < with[2], "widens with distance: {with:?}");
    // Roughly linear: the two steps (equal in distance) within a factor of two.
    let (first, second) = (with[1] - with[0], with[2] - with[1]);
    assert!(first < 2.0 * second && second < 2.0 * first, "{with:?}");
    assert!(
        with[0] * 2.0 < without[0],
        "sharper near the wall than the uniform blur: {with:?} vs {without:?}"
    );
    // The widening is the distance-based roughness's: the uniform blur does not widen.
    assert!(without[2] <= without[0], "{without:?}");

    // A mirror floor: the same floor pixels either way (the walls, of the default
    // roughness, are glossy and do change).
    let scene = room(0.0, true);
    let mirror = render(&gpu, &scene, "glossy_mirror");
    let plain = render(&gpu, &room(0.0, false), "glossy_mirror_plain");
    let camera = Pinhole::new(&scene, scene.camera(None).unwrap(), SIZE);
    let mut floor_pixels = 0;
    for (x, y, pixel) in mirror.enumerate_pixels() {
        let Some(p) = on_floor(&camera.ray(x, y, SIZE)) else {
            continue;
        };
        if p.x.abs() < 2.95 && p.z.abs() < 3.95 {
            floor_pixels += 1;
            assert_eq!(
                pixel,
                plain.get_pixel(x, y),
                "floor pixel ({x}, {y}) of a mirror changed"
            );
        }
    }
    assert!(floor_pixels > 5000, "{floor_pixels}");
}
