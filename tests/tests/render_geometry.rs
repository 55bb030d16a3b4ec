//! GPU renders checked against the CPU ray caster and the CPU BRDF: the renderer's
//! transforms, projection, rasterisation and shading, pixel by pixel.

use engine::components::{GlobalTransform, Light};
use engine::glam::Vec3;
use engine::scene::Scene;
use scene_tests::raycast::{Pinhole, RayCaster};
use scene_tests::shading::{brdf_times_cos, sample_light};
use scene_tests::{fixture, linear_to_srgb, out_dir, render, require_gpu};

const SIZE: (u32, u32) = (256, 192);

/// Per-pixel coverage from the CPU ray cast.
fn cpu_mask(scene: &Scene, size: (u32, u32)) -> Vec<bool> {
    let caster = RayCaster::new(scene);
    let camera = Pinhole::new(scene, scene.camera(None).unwrap(), size);
    (0..size.1)
        .flat_map(|y| (0..size.0).map(move |x| (x, y)))
        .map(|(x, y)| caster.cast(&camera.ray(x, y, size)).is_some())
        .collect()
}

/// Pixels whose mask value differs from the reference, not counting pixels on the
/// reference silhouette (a pixel centre within one pixel of an edge may go either way).
fn interior_mismatches(reference: &[bool], test: &[bool], size: (u32, u32)) -> usize {
    let (w, h) = (size.0 as i32, size.1 as i32);
    let at = |x: i32, y: i32| reference[(y.clamp(0, h - 1) * w + x.clamp(0, w - 1)) as usize];
    let mut count = 0;
    for y in 0..h {
        for x in 0..w {
            let r = at(x, y);
            let on_edge = (-1..=1).any(|dy| (-1..=1).any(|dx| at(x + dx, y + dy) != r));
            if !on_edge && test[(y * w + x) as usize] != r {
                count += 1;
            }
        }
    }
    count
}

#[test]
fn unit_cube_covers_the_pixels_ray_casting_predicts() {
    let gpu = require_gpu!();
    let scene = Scene::load(&fixture("tests/scenes/unit_cube.ron")).unwrap();
    let image = render(&gpu, &scene, None, SIZE).unwrap();
    image.save(out_dir().join("unit_cube.png")).unwrap();
    let gpu_mask: Vec<bool> = image.pixels().map(|p| p[0] > 8 || p[1] > 8 || p[2] > 8).collect();
    let reference = cpu_mask(&scene, SIZE);

    let covered = reference.iter().filter(|c| **c).count();
    let total = (SIZE.0 * SIZE.1) as usize;
    assert!(
        covered > total / 20 && covered < total / 2,
        "fixture should cover a fair share: {covered}/{total}"
    );

    let mismatches = interior_mismatches(&reference, &gpu_mask, SIZE);
    eprintln!("cube coverage: {covered} px covered, {mismatches} interior mismatches");
    assert_eq!(mismatches, 0, "GPU coverage differs from the ray cast away from edges");

    // The check can fail: the same image flipped vertically (a classic clip-space
    // mistake) or mirrored horizontally disagrees with the ray cast by a wide margin.
    let flipped: Vec<bool> = (0..SIZE.1)
        .rev()
        .flat_map(|y| (0..SIZE.0).map(move |x| (x, y)))
        .map(|(x, y)| gpu_mask[(y * SIZE.0 + x) as usize])
        .collect();
    let mirrored: Vec<bool> = (0..SIZE.1)
        .flat_map(|y| (0..SIZE.0).rev().map(move |x| (x, y)))
        .map(|(x, y)| gpu_mask[(y * SIZE.0 + x) as usize])
        .collect();
    for (what, wrong) in [("flipped", flipped), ("mirrored", mirrored)] {
        let m = interior_mismatches(&reference, &wrong, SIZE);
        assert!(
            m > covered / 4,
            "a {what} image should fail the check, got only {m} mismatches"
        );
    }
}

/// Predicted sRGB colour of a pixel of `sphere_lit.ron` from the CPU BRDF, for a light
/// travelling along `light_dir` with irradiance `irradiance`.
fn predicted(hit: &scene_tests::raycast::Hit, eye: Vec3, light_dir: Vec3, irradiance: Vec3) -> [f32; 3] {
    let m = &hit.material;
    let base = Vec3::new(m.base_color[0], m.base_color[1], m.base_color[2]);
    let v = (eye - hit.position).normalize();
    let radiance = brdf_times_cos(base, m.metallic, m.roughness, hit.normal, v, -light_dir) * irradiance;
    [
        linear_to_srgb(radiance.x),
        linear_to_srgb(radiance.y),
        linear_to_srgb(radiance.z),
    ]
}

#[test]
fn directional_light_shading_matches_the_cpu_brdf() {
    let gpu = require_gpu!();
    let scene = Scene::load(&fixture("tests/scenes/sphere_lit.ron")).unwrap();
    let image = render(&gpu, &scene, None, SIZE).unwrap();
    image.save(out_dir().join("sphere_lit.png")).unwrap();

    let (light, light_global) = {
        let mut q = scene.world.query::<(&Light, &GlobalTransform)>();
        let (l, g) = q.iter().next().unwrap();
        (*l, *g)
    };
    let light_dir = light_global.forward();
    let irradiance = Vec3::from(light.color) * light.intensity;
    let caster = RayCaster::new(&scene);
    let camera = Pinhole::new(&scene, scene.camera(None).unwrap(), SIZE);

    let (mut n, mut sum, mut max, mut wrong_sum, mut lit, mut dark) = (0, 0.0f32, 0.0f32, 0.0f32, 0, 0);
    // The "wrong" model: the light mirrored left-right, as a sign error would do.
    let mirrored_dir = Vec3::new(-light_dir.x, light_dir.y, light_dir.z);
    for y in (0..SIZE.1).step_by(3) {
        for x in (0..SIZE.0).step_by(3) {
            let ray = camera.ray(x, y, SIZE);
            let Some(hit) = caster.cast(&ray) else { continue };
            // Skip grazing pixels: at the silhouette a pixel mixes sphere and background.
            if hit.normal.dot(-ray.dir) < 0.25 {
                continue;
            }
            let px = image.get_pixel(x, y);
            let gpu_rgb = [0, 1, 2].map(|c| px[c] as f32 / 255.0);
            let cpu = predicted(&hit, camera.position, light_dir, irradiance);
            let wrong = predicted(&hit, camera.position, mirrored_dir, irradiance);
            for c in 0..3 {
                let e = (gpu_rgb[c] - cpu[c]).abs();
                sum += e;
                max = max.max(e);
                wrong_sum += (gpu_rgb[c] - wrong[c]).abs();
                n += 1;
            }
            if cpu[0] > 0.3 {
                lit += 1;
            } else if cpu[0] == 0.0 {
                dark += 1;
            }
        }
    }
    let mean = sum / n as f32;
    let wrong_mean = wrong_sum / n as f32;
    eprintln!(
        "N.L shading: {} samples, mean abs error {:.4} ({:.2}/255), max {:.4} ({:.2}/255); mirrored-light model: mean {:.4}",
        n / 3,
        mean,
        mean * 255.0,
        max,
        max * 255.0,
        wrong_mean
    );
    assert!(
        lit > 100 && dark > 100,
        "fixture should show lit and unlit sides ({lit} lit, {dark} dark)"
    );
    assert!(mean < 1.5 / 255.0, "mean error {mean}");
    assert!(max < 6.0 / 255.0, "max error {max}");
    assert!(
        wrong_mean > 10.0 * mean.max(1.0 / 255.0),
        "a mirrored light should fail clearly: {wrong_mean}"
    );
}

#[test]
fn point_and_spot_lights_match_the_cpu_model() {
    let gpu = require_gpu!();
    let scene = Scene::load(&fixture("tests/scenes/floor_lights.ron")).unwrap();
    let image = render(&gpu, &scene, None, SIZE).unwrap();
    image.save(out_dir().join("floor_lights.png")).unwrap();
    let lights: Vec<(Light, GlobalTransform)> = scene
        .world
        .query::<(&Light, &GlobalTransform)>()
        .iter()
        .map(|(l, g)| (*l, *g))
        .collect();
    let caster = RayCaster::new(&scene);
    let camera = Pinhole::new(&scene, scene.camera(None).unwrap(), SIZE);

    // `ignore_falloff` evaluates the wrong model: no range window and no cone.
    let predict = |hit: &scene_tests::raycast::Hit, ignore_falloff: bool| -> [f32; 3] {
        let m = &hit.material;
        let base = Vec3::new(m.base_color[0], m.base_color[1], m.base_color[2]);
        let v = (camera.position - hit.position).normalize();
        let mut radiance = Vec3::ZERO;
        for (light, global) in &lights {
            let (l, irradiance) = if ignore_falloff {
                let offset = global.translation() - hit.position;
                (
                    offset.normalize(),
                    Vec3::from(light.color) * light.intensity / offset.length_squared(),
                )
            } else {
                sample_light(light, global, hit.position)
            };
            radiance += brdf_times_cos(base, m.metallic, m.roughness, hit.normal, v, l) * irradiance;
        }
        [
            linear_to_srgb(radiance.x),
            linear_to_srgb(radiance.y),
            linear_to_srgb(radiance.z),
        ]
    };
    let (mut n, mut sum, mut max, mut wrong_sum) = (0usize, 0.0f32, 0.0f32, 0.0f32);
    let (mut in_cone, mut unlit) = (0, 0);
    for y in (0..SIZE.1).step_by(2) {
        for x in (0..SIZE.0).step_by(2) {
            let Some(hit) = caster.cast(&camera.ray(x, y, SIZE)) else {
                continue;
            };
            let px = image.get_pixel(x, y);
            let cpu = predict(&hit, false);
            let wrong = predict(&hit, true);
            for c in 0..3 {
                let g = px[c] as f32 / 255.0;
                let e = (g - cpu[c]).abs();
                sum += e;
                max = max.max(e);
                wrong_sum += (g - wrong[c]).abs();
                n += 1;
            }
            if cpu[2] > 0.5 && cpu[0] < cpu[2] {
                in_cone += 1;
            }
            if cpu == [0.0; 3] {
                unlit += 1;
            }
        }
    }
    let (mean, wrong_mean) = (sum / n as f32, wrong_sum / n as f32);
    eprintln!(
        "point+spot shading: {} samples, mean abs error {:.2}/255, max {:.2}/255; model without range window and cone: mean {:.2}/255",
        n / 3,
        mean * 255.0,
        max * 255.0,
        wrong_mean * 255.0
    );
    assert!(
        in_cone > 50 && unlit > 50,
        "fixture should show the spot's disc and unlit floor ({in_cone}, {unlit})"
    );
    assert!(mean < 1.5 / 255.0, "mean error {mean}");
    assert!(max < 6.0 / 255.0, "max error {max}");
    assert!(
        wrong_mean > 10.0 * mean.max(1.0 / 255.0),
        "the wrong model should fail clearly: {wrong_mean}"
    );
}

#[test]
fn projection_follows_webgpu_depth_convention() {
    // Depth 0 at the near plane, 1 at the far plane, +Y up in clip space.
    let camera = engine::components::Camera {
        name: "c".into(),
        fov_y_deg: 60.0,
        near: 0.5,
        far: 50.0,
    };
    let proj = camera.projection(1.5);
    let clip = |z: f32, y: f32| {
        let c = proj * engine::glam::Vec4::new(0.0, y, z, 1.0);
        (c.z / c.w, c.y / c.w)
    };
    assert!(clip(-0.5, 0.0).0.abs() < 1e-6);
    assert!((clip(-50.0, 0.0).0 - 1.0).abs() < 1e-5);
    assert!(clip(-2.0, 0.5).1 > 0.0, "+Y in view space is up on screen");
}
