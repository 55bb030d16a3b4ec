//! Local cubemaps against a CPU ray tracer of the same triangles (docs/techniques.md): in
//! a box room that is its own proxy, the corrected reflection in a mirror floor must match
//! the traced reflection, and the uncorrected ("infinite") lookup must not — centred,
//! off-centre and in a rotated (oriented) room. Plus the cube-face convention, the bake
//! seeing static entities only, blending, and a scene of many probes.

use engine::components::{Material, ReflectionProbe};
use engine::glam::{Vec3, Vec4};
use engine::hecs::Entity;
use engine::render::target::{read_layer_linear, OffscreenTarget};
use engine::render::Renderer;
use engine::scene::{parse_scene, Scene, SceneFile};
use scene_tests::raycast::{sample_texture, Pinhole, Ray, RayCaster};
use scene_tests::{linear_to_srgb, out_dir, require_gpu};

const SIZE: (u32, u32) = (192, 128);

fn room_file() -> SceneFile {
    scene_tests::scene_file("tests/scenes/lc_room.ron")
}

fn build(file: &SceneFile) -> Scene {
    scene_tests::build_scene("tests/scenes/lc_room.ron", file)
}

fn entity(scene: &Scene, name: &str) -> Entity {
    scene_tests::entity_named(scene, name)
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
/// and its mean is carried by the one-texel seams at checker edges (128² faces, bilinear):
/// 0.021-0.026 here. A shading normal tilted by 1/255 (what a material without a normal map
/// used to get) gives 0.045-0.047, over the limit.
const MEDIAN_LIMIT: f32 = 3.0 / 255.0;
const MEAN_LIMIT: f32 = 0.035;

#[test]
fn corrected_reflection_matches_ray_tracing_centred() {
    assert_correction_matters(room_file(), "lc_centred");
}

/// The same limits with the probe stored as BC6H (`bake.format=bc6h`): checker walls in
/// a perfect mirror are BC6H's worst case (hard edges inside its 4x4 blocks).
#[test]
fn corrected_reflection_matches_ray_tracing_with_bc6h_probes() {
    let gpu = require_gpu!();
    if !gpu.device.features().contains(wgpu::Features::TEXTURE_COMPRESSION_BC) {
        assert!(!scene_tests::in_ci(), "CI's lavapipe samples BC formats");
        eprintln!("skipping: the adapter has no BC texture compression");
        return;
    }
    let mut file = room_file();
    file.settings.bake.format = engine::settings::ProbeStorage::Bc6h;
    assert_correction_matters(file, "lc_centred_bc6h");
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
                read_layer_linear(&gpu.device, &gpu.queue, &renderer.probe_atlas().radiance, face, 0).unwrap();
            (w, texels)
        })
        .collect()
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
    let renderer = scene_tests::baked_renderer(&gpu, &scene);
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
    let a = read_faces(&gpu, &scene_tests::baked_renderer(&gpu, &base));
    let b = read_faces(&gpu, &scene_tests::baked_renderer(&gpu, &dynamic_scene));
    assert_eq!(a, b, "a dynamic entity changed the bake");

    // And the comparison can fail: the same ball made static shows up in the bake.
    let mut with_static = room_file();
    let mut ball = extra.entities[0].clone();
    ball.mobility = engine::components::Mobility::Static;
    with_static.entities.push(ball);
    let c = read_faces(&gpu, &scene_tests::baked_renderer(&gpu, &build(&with_static)));
    assert_ne!(a, c, "a static ball should appear in the bake");
}

// ---- refraction -------------------------------------------------------------------

/// GLSL/WGSL `refract`: `None` on total internal reflection.
fn refract(i: Vec3, n: Vec3, eta: f32) -> Option<Vec3> {
    let d = n.dot(i);
    let k = 1.0 - eta * eta * (1.0 - d * d);
    (k >= 0.0).then(|| eta * i - (eta * d + k.sqrt()) * n)
}

/// The room with a transmissive object (`object` entity text) added, hidden from the probe,
/// which is baked from `bake_point` and to which the object is pinned.
fn room_with(object: &str, bake_point: [f32; 3]) -> SceneFile {
    let mut file = room_file();
    let extra = parse_scene(std::path::Path::new("inline.ron"), &format!("(entities: [{object}])")).unwrap();
    let name = extra.entities[0].name.clone();
    let mut entity = extra.entities[0].clone();
    entity.probe_pin = Some("probe".into());
    file.entities.push(entity);
    let probe = file.entities.iter_mut().find(|e| e.name == "probe").unwrap();
    let p = probe.probe.as_mut().unwrap();
    p.bake_point = Some(bake_point);
    p.hide = vec![name];
    file
}

/// Compares every pixel of `object` with the CPU model of the forward shader's
/// transmission (roughness 0, metallic 0, transmission 1, white): the Fresnel mix of the
/// traced reflection and the traced refraction, refracted once at the surface with
/// `eta(front_facing)` (n1/n2), TIR falling back to the reflection.
fn compare_refraction(
    gpu: &engine::gpu::Gpu,
    scene: &Scene,
    object: &str,
    eta: impl Fn(bool) -> f32,
    name: &str,
) -> (Comparison, usize) {
    let image = scene_tests::render(gpu, scene, None, SIZE).unwrap();
    image.save(out_dir().join(format!("{name}.png"))).unwrap();
    let caster = RayCaster::new(scene);
    let camera = Pinhole::new(scene, scene.camera(None).unwrap(), SIZE);
    let target = entity(scene, object);
    let skip = [target];
    let (mut errors, mut tir) = (Vec::new(), 0);
    for y in 0..SIZE.1 {
        for x in 0..SIZE.0 {
            let ray = camera.ray(x, y, SIZE);
            let Some(hit) = caster.cast(&ray) else { continue };
            if hit.entity != target {
                continue;
            }
            let front = hit.face_normal.dot(ray.dir) < 0.0;
            let n = if front { hit.normal } else { -hit.normal };
            let n_dot_v = n.dot(-ray.dir).max(1e-4);
            let f = 0.04 + 0.96 * (1.0 - n_dot_v).powi(5);
            let origin = hit.position;
            let view = caster_skip(&caster, &skip);
            let see = |dir: Vec3| traced_skip(scene, &view, &Ray { origin, dir });
            let Some(reflection) = see(ray.dir - 2.0 * ray.dir.dot(n) * n) else {
                continue;
            };
            let transmitted = match refract(ray.dir, n, eta(front)) {
                Some(t) => match see(t) {
                    Some(c) => c,
                    None => continue,
                },
                None => {
                    tir += 1;
                    reflection
                }
            };
            let expected = ((1.0 - f) * transmitted + f * reflection)
                .to_array()
                .map(linear_to_srgb);
            let px = image.get_pixel(x, y);
            errors.push((0..3).map(|c| (px[c] as f32 / 255.0 - expected[c]).abs()).sum::<f32>() / 3.0);
        }
    }
    let n = errors.len();
    let mean = errors.iter().sum::<f32>() / n.max(1) as f32;
    errors.sort_by(f32::total_cmp);
    let median = errors.get(n / 2).copied().unwrap_or(1.0);
    (
        Comparison {
            mean,
            median,
            pixels: n,
        },
        tir,
    )
}

/// A caster view that skips `skip` (the transmissive object is not in the probe).
fn caster_skip<'a>(caster: &'a RayCaster, skip: &'a [Entity]) -> SkipCaster<'a> {
    SkipCaster { caster, skip }
}

struct SkipCaster<'a> {
    caster: &'a RayCaster,
    skip: &'a [Entity],
}

fn traced_skip(scene: &Scene, c: &SkipCaster, ray: &Ray) -> Option<Vec3> {
    let hit = c.caster.cast_excluding(ray, c.skip)?;
    let m = &hit.material;
    let tex = m
        .emissive_texture
        .map(|t| sample_texture(scene.assets.texture(t), hit.uv))
        .unwrap_or(Vec4::ONE);
    Some(Vec3::from(m.emissive) * tex.truncate())
}

const GLASS: &str =
    "base_color: Some((1.0, 1.0, 1.0, 1.0)), metallic: Some(0.0), roughness: Some(0.0), transmission: Some(1.0)";

fn assert_refraction(file: SceneFile, object: &str, ior: f32, name: &str) {
    let gpu = require_gpu!();
    let scene = build(&file);
    let (right, _) = compare_refraction(&gpu, &scene, object, |front| if front { 1.0 / ior } else { ior }, name);
    // The same pixels against an unbent ray (eta = 1): what a missing refraction gives.
    let (straight, _) = compare_refraction(&gpu, &scene, object, |_| 1.0, &format!("{name}-straight"));
    eprintln!(
        "{name}: {} pixels, Snell model error median {:.1}/255 mean {:.1}/255; unbent-ray model median {:.1}/255 mean {:.1}/255",
        right.pixels,
        right.median * 255.0,
        right.mean * 255.0,
        straight.median * 255.0,
        straight.mean * 255.0
    );
    assert!(right.pixels > 1500, "{name}: the object should cover the view");
    assert!(
        right.median < MEDIAN_LIMIT && right.mean < MEAN_LIMIT,
        "{name}: median {} mean {}",
        right.median,
        right.mean
    );
    assert!(
        straight.mean > 2.0 * right.mean.max(MEDIAN_LIMIT),
        "{name}: an unbent ray should not match: {}",
        straight.mean
    );
}

#[test]
fn refraction_through_a_flat_pane_follows_snell() {
    let pane = format!(
        "(name: \"pane\", transform: (translation: (0.0, 1.4, 0.5), rotation_deg: (90.0, 0.0, 0.0), scale: (4.0, 1.0, 2.4)), mesh: Some(Primitive(Plane)), material: Some(({GLASS}, ior: Some(1.5))))"
    );
    assert_refraction(room_with(&pane, [0.0, 1.4, 0.5]), "pane", 1.5, "refraction_pane");
}

#[test]
fn refraction_through_a_sphere_follows_snell() {
    let sphere = format!(
        "(name: \"ball\", transform: (translation: (0.2, 1.3, 0.8), scale: (1.6, 1.6, 1.6)), mesh: Some(Primitive(Sphere)), material: Some(({GLASS}, ior: Some(1.33))))"
    );
    // A sphere magnifies what lies behind it (it acts as a lens), so it needs more probe
    // texels than a flat pane for the same error: 256² faces instead of 128².
    let mut file = room_with(&sphere, [0.2, 1.3, 0.8]);
    let probe = file.entities.iter_mut().find(|e| e.name == "probe").unwrap();
    probe.probe.as_mut().unwrap().resolution = 256;
    assert_refraction(file, "ball", 1.33, "refraction_sphere");
}

#[test]
fn total_internal_reflection_falls_back_to_the_reflection() {
    let gpu = require_gpu!();
    // A double-sided water surface seen from below (from inside the water): past the
    // critical angle (48.8° for 1.33) refraction is impossible and the surface mirrors.
    let water = format!(
        "(name: \"water\", transform: (translation: (0.0, 2.2, 0.0), scale: (6.0, 1.0, 8.0)), mesh: Some(Primitive(Plane)), material: Some(({GLASS}, ior: Some(1.33), double_sided: Some(true))))"
    );
    let mut file = room_with(&water, [0.0, 1.5, 0.0]);
    let camera = file.entities.iter_mut().find(|e| e.name == "camera").unwrap();
    camera.transform.translation = [0.3, 0.5, 1.2];
    camera.transform.look_at = Some([0.0, 2.2, -0.6]);
    let scene = build(&file);
    let ior = 1.33;
    let (right, tir) = compare_refraction(
        &gpu,
        &scene,
        "water",
        |front| if front { 1.0 / ior } else { ior },
        "tir",
    );
    eprintln!(
        "TIR: {} water pixels, {tir} past the critical angle; error median {:.1}/255 mean {:.1}/255",
        right.pixels,
        right.median * 255.0,
        right.mean * 255.0
    );
    assert!(
        tir > 500 && tir < right.pixels - 500,
        "the view should show both refraction and TIR ({tir} of {})",
        right.pixels
    );
    assert!(
        right.median < MEDIAN_LIMIT && right.mean < MEAN_LIMIT,
        "median {} mean {}",
        right.median,
        right.mean
    );
}

// ---- blending ---------------------------------------------------------------------

/// Colour at the centre of a small dynamic mirror moved in steps along +X across two
/// overlapping probes whose bakes differ (probe B does not see the +Z wall the mirror
/// reflects).
fn sweep(gpu: &engine::gpu::Gpu, margin: f32) -> Vec<[f32; 3]> {
    let mut file = room_file();
    file.entities.retain(|e| e.name != "probe");
    let text = format!(
        "(entities: [
            (name: \"probe_a\", parent: Some(\"room\"), transform: (translation: (0.0, 1.5, 0.0), scale: (6.0, 3.0, 8.0)),
             probe: Some((resolution: 64, blend_margin: {margin}, bake_point: Some((-1.5, 1.5, 0.0)),
                          influence: Some((center: (-1.5, 1.5, 0.0), size: (4.0, 5.0, 10.0)))))),
            (name: \"probe_b\", parent: Some(\"room\"), transform: (translation: (0.0, 1.5, 0.0), scale: (6.0, 3.0, 8.0)),
             probe: Some((resolution: 64, blend_margin: {margin}, bake_point: Some((1.5, 1.5, 0.0)), hide: [\"wall_pos_z\"],
                          influence: Some((center: (1.5, 1.5, 0.0), size: (4.0, 5.0, 10.0)))))),
            (name: \"ball\", mobility: Dynamic, transform: (translation: (-2.0, 1.5, 0.0), rotation_deg: (90.0, 0.0, 0.0), scale: (0.6, 1.0, 0.6)),
             mesh: Some(Primitive(Plane)), material: Some((metallic: Some(1.0), roughness: Some(0.0), base_color: Some((1.0, 1.0, 1.0, 1.0))))),
        ])"
    );
    file.entities
        .extend(parse_scene(std::path::Path::new("inline.ron"), &text).unwrap().entities);
    let camera = file.entities.iter_mut().find(|e| e.name == "camera").unwrap();
    camera.transform.translation = [0.0, 1.5, 3.0];
    camera.transform.look_at = None;
    camera.camera.as_mut().unwrap().fov_y_deg = 80.0;
    // The wall the sphere's centre reflects is flat-coloured, so the measured colour moves
    // only with the probe weights, not with the checker sliding across the mirror.
    let wall = file.entities.iter_mut().find(|e| e.name == "wall_pos_z").unwrap();
    wall.material.as_mut().unwrap().emissive_texture = None;
    let mut scene = build(&file);
    let size = (128, 128);
    let mut renderer = Renderer::new(gpu, OffscreenTarget::FORMAT, &scene.settings).unwrap();
    // Baked once: moving a dynamic object never needs a bake.
    renderer.bake_probes(gpu, scene.by_ref(), |_, _, _| {}).unwrap();
    let ball = entity(&scene, "ball");
    let camera = entity(&scene, "camera");
    let mut colours = Vec::new();
    for step in 0..=40 {
        // The camera moves with the mirror, so the mirror always reflects straight back
        // towards the +Z wall and only the probe weights change along the way.
        let x = -2.0 + 0.1 * step as f32;
        scene
            .world
            .get::<&mut engine::components::Transform>(ball)
            .unwrap()
            .translation
            .x = x;
        scene
            .world
            .get::<&mut engine::components::Transform>(camera)
            .unwrap()
            .translation
            .x = x;
        engine::systems::propagate_transforms(&mut scene.world);
        let view = scene_tests::camera_view(&scene, None, size).unwrap();
        let image = renderer.render_image(gpu, scene.by_ref(), &view, size).unwrap();
        let sum = scene_tests::mean_linear_around(&image, &view, Vec3::new(x, 1.5, 0.0), 2);
        colours.push(sum);
    }
    colours
}

#[test]
fn blending_across_overlapping_probes_is_continuous() {
    let gpu = require_gpu!();
    let blended = sweep(&gpu, 1.0);
    let hard = sweep(&gpu, 0.01);
    let total = (0..3)
        .map(|c| (blended[40][c] - blended[0][c]).abs())
        .fold(0.0, f32::max);
    eprintln!(
        "probe blend over 41 positions 0.1 m apart: total change {:.3}, largest step {:.3} with a 1 m margin, {:.3} with a 1 cm margin",
        total,
        scene_tests::max_step(&blended),
        scene_tests::max_step(&hard)
    );
    assert!(total > 0.3, "the two probes should differ clearly at the ends: {total}");
    // 0.1 m steps across 1 m margins change the weights by 0.1 a step: no step may exceed
    // 15% of the total change (in linear radiance).
    assert!(
        scene_tests::max_step(&blended) < 0.15 * total,
        "blend jumps: {:?}",
        blended
    );
    // The bound can fail: a near-hard switch between the probes breaks it.
    assert!(
        scene_tests::max_step(&hard) > 0.2 * total,
        "a 1 cm margin should jump: {:?}",
        hard
    );
}

/// The room with `extra` more probes far outside it, named to sort first, so the room's
/// own probe takes the last atlas slot.
fn room_with_far_probes(extra: usize) -> SceneFile {
    let mut file = room_file();
    let probes: Vec<String> = (0..extra)
        .map(|i| {
            let x = 100.0 + 10.0 * i as f32;
            format!(
                "(name: \"a_far_probe_{i:02}\", transform: (translation: ({x}, 1.5, 0.0), scale: (4.0, 3.0, 4.0)), probe: Some((resolution: 128)))"
            )
        })
        .collect();
    let text = format!("(entities: [{}])", probes.join(",\n"));
    file.entities
        .extend(parse_scene(std::path::Path::new("inline.ron"), &text).unwrap().entities);
    file
}

/// A scene may hold many probes (here 41, the most: the atlas takes 42 with its spare) and each draw blends only
/// those that reach it: with 40 probes far away and the room's own probe in the last
/// slot, the mirror floor still matches the ray-traced reflection, and the image is the
/// one without the far probes. (When the shader looped over the first 8 probes of the
/// scene, the room's probe was dropped and the floor showed black.)
#[test]
fn many_probes_each_draw_blends_its_own() {
    let gpu = require_gpu!();
    let scene = build(&room_with_far_probes(40));
    let atlas_slot = {
        let mut renderer = Renderer::new(&gpu, OffscreenTarget::FORMAT, &scene.settings).unwrap();
        renderer.configure_probes(&gpu, &scene.world, &scene.settings);
        renderer.probe_atlas().slot(entity(&scene, "probe")).unwrap()
    };
    assert_eq!(atlas_slot, 40, "the room's probe should take the last slot");
    let many = compare_reflection(&gpu, &scene, "many-probes-corrected");
    eprintln!(
        "41 probes: mirror floor vs ray trace over {} pixels: median {:.1}/255, mean {:.1}/255",
        many.pixels,
        many.median * 255.0,
        many.mean * 255.0
    );
    assert!(many.pixels > (SIZE.0 * SIZE.1 / 5) as usize);
    assert!(
        many.median < MEDIAN_LIMIT && many.mean < MEAN_LIMIT,
        "median {} / mean {}",
        many.median,
        many.mean
    );
    let with_far = scene_tests::render(&gpu, &scene, None, SIZE).unwrap();
    let alone = scene_tests::render(&gpu, &build(&room_file()), None, SIZE).unwrap();
    assert!(
        with_far.pixels().zip(alone.pixels()).all(|(a, b)| a == b),
        "probes that reach no draw changed the image"
    );
}

/// The atlas holds 42 cubes and keeps one spare for staged re-bakes: a scene of 42
/// probes is refused, naming the 42nd.
#[test]
fn a_scene_with_more_probes_than_the_atlas_holds_is_an_error() {
    let file = room_with_far_probes(engine::render::uniforms::MAX_SCENE_PROBES);
    let err = engine::scene::Scene::from_file(&scene_tests::fixture("tests/scenes/lc_room.ron"), &file)
        .err()
        .expect("42 probes should not load")
        .to_string();
    assert!(
        err.contains("lc_room.ron") && err.contains("`a_far_probe_40`") && err.contains("at most 41 probes"),
        "{err}"
    );
}
