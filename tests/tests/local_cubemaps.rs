//! Local cubemaps against a CPU ray tracer of the same triangles (DESIGN.md §4): in a box
//! room that is its own proxy, the corrected reflection in a mirror floor must match the
//! traced reflection, and the uncorrected ("infinite") lookup must not — centred,
//! off-centre and in a rotated (oriented) room. Plus the cube-face convention and the bake
//! seeing static entities only.

use engine::components::{Material, Name, ReflectionProbe};
use engine::glam::{Vec3, Vec4};
use engine::hecs::Entity;
use engine::render::target::{read_layer_rgba16f, OffscreenTarget};
use engine::render::Renderer;
use engine::scene::{parse_scene, Scene, SceneFile};
use scene_tests::raycast::{sample_texture, Pinhole, Ray, RayCaster};
use scene_tests::{fixture, linear_to_srgb, out_dir, require_gpu};

const SIZE: (u32, u32) = (192, 128);

fn room_file() -> SceneFile {
    let path = fixture("tests/scenes/lc_room.ron");
    parse_scene(&path, &std::fs::read_to_string(&path).unwrap()).unwrap()
}

fn build(file: &SceneFile) -> Scene {
    Scene::from_file(&fixture("tests/scenes/lc_room.ron"), file).unwrap()
}

fn entity(scene: &Scene, name: &str) -> Entity {
    scene
        .world
        .query::<(Entity, &Name)>()
        .iter()
        .find(|(_, n)| n.0 == name)
        .map(|(e, _)| e)
        .unwrap()
}

/// What a ray sees in the room: the emissive checker of the wall it hits (walls have no
/// other light), in linear RGB. This is the same surface shading the bake evaluates.
fn traced(scene: &Scene, caster: &RayCaster, ray: &Ray) -> Option<Vec3> {
    let hit = caster.cast(ray)?;
    let m: &Material = &hit.material;
    let tex = m
        .emissive_texture
        .map(|t| sample_texture(scene.assets.texture(t), hit.uv))
        .unwrap_or(Vec4::ONE);
    Some(Vec3::from(m.emissive) * tex.truncate())
}

struct Comparison {
    mean: f32,
    median: f32,
    pixels: usize,
}

/// Renders the room and compares every mirror-floor pixel with the traced reflection.
fn compare_reflection(gpu: &engine::gpu::Gpu, scene: &Scene, name: &str) -> Comparison {
    let image = scene_tests::render(gpu, scene, None, SIZE).unwrap();
    image.save(out_dir().join(format!("{name}.png"))).unwrap();
    let caster = RayCaster::new(scene);
    let camera = Pinhole::new(scene, scene.camera(None).unwrap(), SIZE);
    let floor = entity(scene, "floor");
    let mut reference = image::RgbaImage::new(SIZE.0, SIZE.1);
    let mut error_image = image::RgbaImage::new(SIZE.0, SIZE.1);
    let mut errors = Vec::new();
    let (mut sum, mut n) = (0.0f32, 0usize);
    for y in 0..SIZE.1 {
        for x in 0..SIZE.0 {
            let ray = camera.ray(x, y, SIZE);
            let Some(hit) = caster.cast(&ray) else { continue };
            if hit.entity != floor {
                continue;
            }
            let dir = ray.dir - 2.0 * ray.dir.dot(hit.normal) * hit.normal;
            let Some(seen) = traced(
                scene,
                &caster,
                &Ray {
                    origin: hit.position + hit.normal * 1e-4,
                    dir,
                },
            ) else {
                continue;
            };
            let expected = [seen.x, seen.y, seen.z].map(linear_to_srgb);
            let px = image.get_pixel(x, y);
            let mut e = 0.0;
            for c in 0..3 {
                e += (px[c] as f32 / 255.0 - expected[c]).abs() / 3.0;
            }
            sum += 3.0 * e;
            errors.push(e);
            n += 1;
            let v = (e * 4.0 * 255.0).min(255.0) as u8;
            error_image.put_pixel(x, y, image::Rgba([v, v, v, 255]));
            reference.put_pixel(
                x,
                y,
                image::Rgba([0, 1, 2, 3].map(|c| {
                    if c == 3 {
                        255
                    } else {
                        (expected[c] * 255.0).round() as u8
                    }
                })),
            );
        }
    }
    reference.save(out_dir().join(format!("{name}-reference.png"))).unwrap();
    error_image.save(out_dir().join(format!("{name}-error.png"))).unwrap();
    errors.sort_by(f32::total_cmp);
    Comparison {
        mean: sum / (3 * n.max(1)) as f32,
        median: errors.get(errors.len() / 2).copied().unwrap_or(0.0),
        pixels: n,
    }
}

/// Corrected and uncorrected errors for one room variant; asserts both ways.
fn assert_correction_matters(file: SceneFile, name: &str) {
    let gpu = require_gpu!();
    let scene = build(&file);
    let corrected = compare_reflection(&gpu, &scene, &format!("{name}-corrected"));
    let mut uncorrected_scene = build(&file);
    uncorrected_scene.settings.lc.correction = false;
    let uncorrected = compare_reflection(&gpu, &uncorrected_scene, &format!("{name}-uncorrected"));
    eprintln!(
        "{name}: mean abs error over {} mirror pixels (sRGB, 0-1): corrected {:.4} ({:.1}/255, median {:.1}/255), uncorrected {:.4} ({:.1}/255, median {:.1}/255)",
        corrected.pixels,
        corrected.mean,
        corrected.mean * 255.0,
        corrected.median * 255.0,
        uncorrected.mean,
        uncorrected.mean * 255.0,
        uncorrected.median * 255.0
    );
    assert!(
        corrected.pixels > (SIZE.0 * SIZE.1 / 5) as usize,
        "the floor should fill a good part of the view"
    );
    assert!(
        corrected.median < MEDIAN_LIMIT && corrected.mean < MEAN_LIMIT,
        "{name}: corrected error median {} / mean {} over {MEDIAN_LIMIT} / {MEAN_LIMIT}",
        corrected.median,
        corrected.mean
    );
    assert!(
        uncorrected.median > 10.0 * MEDIAN_LIMIT && uncorrected.mean > 3.0 * MEAN_LIMIT,
        "{name}: the uncorrected lookup should fail clearly: median {}, mean {}",
        uncorrected.median,
        uncorrected.mean
    );
}

/// Per-pixel metric: absolute sRGB difference (0-1) averaged over RGB, on every mirror
/// pixel. A corrected lookup is right to texel resolution: its median error is near zero
/// and its mean is carried by the one-texel seams at checker edges (128² faces, bilinear).
const MEDIAN_LIMIT: f32 = 3.0 / 255.0;
const MEAN_LIMIT: f32 = 0.06;

#[test]
fn corrected_reflection_matches_ray_tracing_centred() {
    assert_correction_matters(room_file(), "lc_centred");
}

#[test]
fn corrected_reflection_matches_ray_tracing_off_centre() {
    let mut file = room_file();
    let probe = file.entities.iter_mut().find(|e| e.name == "probe").unwrap();
    // Relative to the room (the probe's parent) is irrelevant here: bake_point is world.
    probe.probe.as_mut().unwrap().bake_point = Some([1.6, 0.7, -2.2]);
    assert_correction_matters(file, "lc_offcentre");
}

#[test]
fn corrected_reflection_matches_ray_tracing_in_a_rotated_room() {
    let mut file = room_file();
    let room = file.entities.iter_mut().find(|e| e.name == "room").unwrap();
    room.transform.rotation_deg = [0.0, 33.0, 0.0];
    room.transform.translation = [1.0, 0.0, -0.5];
    // The bake point follows the room: its centre, rotated and moved.
    let scene = build(&file);
    let probe = scene.world.query::<&ReflectionProbe>().iter().next().unwrap().clone();
    assert!(
        probe.proxy.rotation.angle_between(engine::glam::Quat::IDENTITY) > 0.5,
        "the proxy box is oriented"
    );
    assert_correction_matters(file, "lc_rotated");
}

/// Reads back the six faces of probe slot 0 at mip 0.
fn read_faces(gpu: &engine::gpu::Gpu, renderer: &Renderer) -> Vec<(u32, Vec<[f32; 4]>)> {
    (0..6)
        .map(|face| {
            let (w, _, texels) =
                read_layer_rgba16f(&gpu.device, &gpu.queue, &renderer.probes.radiance, face, 0).unwrap();
            (w, texels)
        })
        .collect()
}

fn baked_renderer(gpu: &engine::gpu::Gpu, scene: &Scene) -> Renderer {
    let mut renderer = Renderer::new(gpu, OffscreenTarget::FORMAT, &scene.settings).unwrap();
    renderer
        .bake_probes(gpu, &scene.world, &scene.assets, &scene.settings, |_, _, _| {})
        .unwrap();
    renderer
}

#[test]
fn cube_faces_follow_the_webgpu_convention() {
    let gpu = require_gpu!();
    // Six walls, six colours: make the mirror floor emissive white so -Y has a colour too.
    let mut file = room_file();
    let floor = file.entities.iter_mut().find(|e| e.name == "floor").unwrap();
    floor.material = Some(engine::scene::MaterialDesc {
        base_color: Some([0.0, 0.0, 0.0, 1.0]),
        emissive: Some([0.9, 0.9, 0.9]),
        ..Default::default()
    });
    let scene = build(&file);
    let renderer = baked_renderer(&gpu, &scene);
    let faces = read_faces(&gpu, &renderer);
    // WebGPU face order: +X, -X, +Y, -Y, +Z, -Z. The probe sits at the room centre, so
    // each face's centre texel sees the middle of one wall.
    let expected = [
        ("+X", [0.1, 0.8, 0.2]),
        ("-X", [0.9, 0.15, 0.1]),
        ("+Y", [0.85, 0.2, 0.8]),
        ("-Y", [0.9, 0.9, 0.9]),
        ("+Z", [0.95, 0.85, 0.1]),
        ("-Z", [0.15, 0.3, 0.95]),
    ];
    for (face, (label, colour)) in expected.iter().enumerate() {
        let (w, texels) = &faces[face];
        // Average a 4x4 block at the centre (a checker square spans many texels, but
        // the centre may straddle two squares: compare hue, not brightness).
        let mut sum = [0.0f32; 3];
        for y in w / 2 - 2..w / 2 + 2 {
            for x in w / 2 - 2..w / 2 + 2 {
                let t = texels[(y * w + x) as usize];
                for c in 0..3 {
                    sum[c] += t[c];
                }
            }
        }
        let norm = |v: [f32; 3]| {
            let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt().max(1e-6);
            v.map(|c| c / l)
        };
        let (got, want) = (norm(sum), norm(*colour));
        let cos = got[0] * want[0] + got[1] * want[1] + got[2] * want[2];
        assert!(
            cos > 0.99,
            "face {label}: colour {sum:?} is not the {label} wall's {colour:?}"
        );
    }
    // Orientation within a face: on +Z (looking at the yellow wall, up +Y, right +X) the
    // top rows see the magenta ceiling and the bottom rows the floor, the left columns
    // the red -X wall and the right columns the green +X wall.
    let (w, texels) = &faces[4];
    let at = |x: u32, y: u32| texels[(y * w + x) as usize];
    let (top, bottom, left, right) = (at(w / 2, 1), at(w / 2, w - 2), at(1, w / 2), at(w - 2, w / 2));
    assert!(
        top[2] > top[1] && top[0] > top[1],
        "+Z face top should be ceiling (magenta): {top:?}"
    );
    assert!(
        bottom[0] > 0.3 && bottom[1] > 0.3 && bottom[2] > 0.3,
        "+Z face bottom should be the white floor: {bottom:?}"
    );
    assert!(
        left[0] > 2.0 * left[1],
        "+Z face left should be the red -X wall: {left:?}"
    );
    assert!(
        right[1] > 2.0 * right[0],
        "+Z face right should be the green +X wall: {right:?}"
    );
}

#[test]
fn the_bake_excludes_dynamic_entities() {
    let gpu = require_gpu!();
    let base = build(&room_file());
    let mut with_dynamic = room_file();
    let text = "(entities: [(name: \"ball\", mobility: Dynamic, transform: (translation: (0.5, 1.0, 0.5)), mesh: Some(Primitive(Sphere)), material: Some((emissive: Some((5.0, 5.0, 5.0)))))])";
    let extra = parse_scene(std::path::Path::new("inline.ron"), text).unwrap();
    with_dynamic.entities.extend(extra.entities.clone());
    let dynamic_scene = build(&with_dynamic);
    let a = read_faces(&gpu, &baked_renderer(&gpu, &base));
    let b = read_faces(&gpu, &baked_renderer(&gpu, &dynamic_scene));
    assert_eq!(a, b, "a dynamic entity changed the bake");

    // And the comparison can fail: the same ball made static shows up in the bake.
    let mut with_static = room_file();
    let mut ball = extra.entities[0].clone();
    ball.mobility = engine::components::Mobility::Static;
    with_static.entities.push(ball);
    let c = read_faces(&gpu, &baked_renderer(&gpu, &build(&with_static)));
    assert_ne!(a, c, "a static ball should appear in the bake");
}
