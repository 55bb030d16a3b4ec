//! LC soft shadows and shadow maps against a CPU ray cast of the same triangles to the
//! light (docs/techniques.md): the sunlit patch of a window on the floor, its penumbra
//! growing with the distance from the opening, a dynamic box's shadow-map shadow, and a
//! moving sun that needs no bake.

use engine::components::{GlobalTransform, Light, Transform};
use engine::glam::{Vec3, Vec4};
use engine::hecs::Entity;
use engine::render::target::OffscreenTarget;
use engine::render::{ProbeTexture, Renderer};
use engine::scene::{parse_scene, Scene, SceneFile};
use scene_tests::raycast::{Pinhole, Ray, RayCaster};
use scene_tests::{out_dir, require_gpu};

const SIZE: (u32, u32) = (256, 256);

fn window_file() -> SceneFile {
    scene_tests::scene_file("tests/scenes/window_room.ron")
}

fn build(file: &SceneFile) -> Scene {
    scene_tests::build_scene("tests/scenes/window_room.ron", file)
}

fn entity(scene: &Scene, name: &str) -> Entity {
    scene_tests::entity_named(scene, name)
}

fn set_softness(file: &mut SceneFile, k: f32) {
    let sun = file.entities.iter_mut().find(|e| e.name == "sun").unwrap();
    sun.light.as_mut().unwrap().softness = k;
}

/// A renderer with the scene's probes baked.
fn setup(gpu: &engine::gpu::Gpu, scene: &Scene) -> Renderer {
    let mut renderer = Renderer::new(gpu, OffscreenTarget::FORMAT, &scene.settings).unwrap();
    renderer.bake_probes(gpu, scene.by_ref(), |_, _, _| {}).unwrap();
    renderer
}

fn draw(gpu: &engine::gpu::Gpu, scene: &Scene, renderer: &mut Renderer) -> image::RgbaImage {
    let view = scene_tests::camera_view(scene, None, SIZE).unwrap();
    renderer.render_image(gpu, scene.by_ref(), &view, SIZE).unwrap()
}

fn sun_direction(scene: &Scene) -> Vec3 {
    let mut q = scene.world.query::<(&Light, &GlobalTransform)>();
    q.iter().next().unwrap().1.forward()
}

/// Per pixel: None off the floor, else whether the floor point sees the sun (a CPU ray
/// cast toward the light through the scene's triangles).
fn cpu_lit(scene: &Scene, light_dir: Vec3) -> Vec<Option<bool>> {
    let caster = RayCaster::new(scene);
    let camera = Pinhole::new(scene, scene.camera(None).unwrap(), SIZE);
    let floor = entity(scene, "floor");
    (0..SIZE.1)
        .flat_map(|y| (0..SIZE.0).map(move |x| (x, y)))
        .map(|(x, y)| {
            let hit = caster.cast(&camera.ray(x, y, SIZE))?;
            if hit.entity != floor {
                return None;
            }
            let to_light = Ray {
                origin: hit.position + hit.normal * 1e-3,
                dir: -light_dir,
            };
            Some(caster.cast(&to_light).is_none())
        })
        .collect()
}

/// Agreement between the GPU's lit/unlit floor pixels (brighter than half the lit level)
/// and `reference`, over pixels at least two pixels away from any reference edge.
fn agreement(image: &image::RgbaImage, reference: &[Option<bool>]) -> (f32, usize) {
    agreement_at(image, reference, lit_level(image, reference))
}

/// The brightest floor pixel of `image` where `reference` says the sun reaches.
fn lit_level(image: &image::RgbaImage, reference: &[Option<bool>]) -> f32 {
    let (w, h) = (SIZE.0 as i32, SIZE.1 as i32);
    (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .filter(|(x, y)| reference[(y * w + x) as usize] == Some(true))
        .map(|(x, y)| image.get_pixel(x as u32, y as u32)[0] as f32)
        .fold(0.0, f32::max)
}

/// [`agreement`] with the lit level given (a reference with no lit pixel has none).
fn agreement_at(image: &image::RgbaImage, reference: &[Option<bool>], lit_level: f32) -> (f32, usize) {
    let (w, h) = (SIZE.0 as i32, SIZE.1 as i32);
    let lum = |x: i32, y: i32| image.get_pixel(x as u32, y as u32)[0] as f32;
    let (mut agree, mut n) = (0, 0);
    for y in 2..h - 2 {
        for x in 2..w - 2 {
            let Some(r) = reference[(y * w + x) as usize] else {
                continue;
            };
            let near_edge =
                (-2..=2).any(|dy| (-2..=2).any(|dx| reference[((y + dy) * w + x + dx) as usize] != Some(r)));
            if near_edge {
                continue;
            }
            n += 1;
            if (lum(x, y) > 0.5 * lit_level) == r {
                agree += 1;
            }
        }
    }
    (agree as f32 / n.max(1) as f32, n)
}

#[test]
fn window_patch_matches_ray_casting_to_the_sun() {
    let gpu = require_gpu!();
    let scene = build(&window_file());
    let mut renderer = setup(&gpu, &scene);
    let image = draw(&gpu, &scene, &mut renderer);
    image.save(out_dir().join("window_patch.png")).unwrap();
    let dir = sun_direction(&scene);
    let reference = cpu_lit(&scene, dir);
    let lit_pixels = reference.iter().filter(|r| **r == Some(true)).count();
    assert!(
        lit_pixels > 2000,
        "the fixture's patch should be large: {lit_pixels} px"
    );
    let (agree, n) = agreement(&image, &reference);
    // The check can fail: the patch predicted for the sun mirrored in Z is elsewhere.
    let wrong = cpu_lit(&scene, Vec3::new(dir.x, dir.y, -dir.z));
    let (wrong_agree, _) = agreement(&image, &wrong);
    eprintln!(
        "window patch: {:.2}% of {n} floor pixels agree with the ray cast (mirrored sun: {:.2}%)",
        agree * 100.0,
        wrong_agree * 100.0
    );
    assert!(agree >= 0.99, "agreement {agree}");
    assert!(
        wrong_agree < 0.97,
        "a wrong sun direction should disagree: {wrong_agree}"
    );
}

/// 10%-90% transition width (pixels) of the floor's brightness across the patch's +Z
/// edge, in the image column of floor x = `px` (image rows run along +Z).
fn edge_width(image: &image::RgbaImage, view: &engine::render::CameraView, px: f32, edge_z: f32) -> f32 {
    let project = |p: Vec3| {
        let c = view.view_proj() * Vec4::new(p.x, p.y, p.z, 1.0);
        (
            ((c.x / c.w * 0.5 + 0.5) * SIZE.0 as f32),
            ((0.5 - c.y / c.w * 0.5) * SIZE.1 as f32),
        )
    };
    let (col, row) = project(Vec3::new(px, 0.0, edge_z));
    let col = col.round() as u32;
    let profile: Vec<f32> = (0..SIZE.1).map(|y| image.get_pixel(col, y)[0] as f32).collect();
    let centre = row.round() as i32;
    let lo = (centre - 40).max(0) as usize;
    let hi = (centre + 40).min(SIZE.1 as i32 - 1) as usize;
    let lit = profile[lo..centre as usize].iter().copied().fold(0.0, f32::max);
    let dark = profile[centre as usize..=hi].iter().copied().fold(f32::MAX, f32::min);
    let at = |frac: f32| {
        let level = dark + (lit - dark) * frac;
        (lo..hi)
            .find(|&y| profile[y] >= level && profile[y + 1] < level)
            .map(|y| {
                let t = (profile[y] - level) / (profile[y] - profile[y + 1]).max(1e-3);
                y as f32 + t
            })
    };
    match (at(0.9), at(0.1)) {
        (Some(a), Some(b)) => (b - a).abs(),
        _ => f32::NAN,
    }
}

fn penumbra_widths(gpu: &engine::gpu::Gpu, k: f32) -> [f32; 3] {
    let mut file = window_file();
    set_softness(&mut file, k);
    let scene = build(&file);
    let mut renderer = setup(gpu, &scene);
    let image = draw(gpu, &scene, &mut renderer);
    image.save(out_dir().join(format!("window_soft_{k}.png"))).unwrap();
    let view = scene_tests::camera_view(&scene, None, SIZE).unwrap();
    // The +Z edge of the patch at floor x: the ray to the sun leaves through the
    // window's z = 1 edge, so the edge lies (3 - x) * dz/dx further along +Z.
    let dir = sun_direction(&scene);
    let edge = |x: f32| 1.0 + (3.0 - x) * (dir.z / -dir.x);
    [1.6f32, 1.0, 0.4].map(|x| edge_width(&image, &view, x, edge(x)))
}

#[test]
fn penumbra_widens_with_distance_from_the_opening() {
    let gpu = require_gpu!();
    let soft = penumbra_widths(&gpu, 0.8);
    let hard = penumbra_widths(&gpu, 0.0);
    eprintln!(
        "penumbra width (px, 10-90%) at 1.8 / 2.6 / 3.4 m from the window: k=0.8: {:.1} / {:.1} / {:.1}; k=0: {:.1} / {:.1} / {:.1}",
        soft[0], soft[1], soft[2], hard[0], hard[1], hard[2]
    );
    assert!(
        soft.iter().all(|w| w.is_finite()) && hard.iter().all(|w| w.is_finite()),
        "edges not found"
    );
    assert!(soft[0] < soft[1] && soft[1] < soft[2], "monotone growth: {soft:?}");
    assert!(soft[2] > 1.5 * soft[0], "the far edge is clearly softer: {soft:?}");
    assert!(hard.iter().all(|w| *w <= 3.0), "k = 0 is near-hard: {hard:?}");
}

fn with_box(file: &mut SceneFile) {
    // A dynamic box in the sunbeam, between the window and the floor.
    let text = "(entities: [(name: \"box\", mobility: Dynamic, transform: (translation: (1.4, 0.7, 0.6), scale: (0.3, 0.3, 0.3)), mesh: Some(Primitive(Cube)), material: Some((base_color: Some((0.8, 0.2, 0.2, 1.0)))))])";
    file.entities
        .extend(parse_scene(std::path::Path::new("inline.ron"), text).unwrap().entities);
}

#[test]
fn a_dynamic_box_casts_a_shadow_map_shadow_and_stays_out_of_the_bake() {
    let gpu = require_gpu!();
    let mut file = window_file();
    with_box(&mut file);
    let scene = build(&file);
    let mut renderer = setup(&gpu, &scene);
    let image = draw(&gpu, &scene, &mut renderer);
    image.save(out_dir().join("window_box.png")).unwrap();
    // The reference casts through every triangle, the box's included.
    let reference = cpu_lit(&scene, sun_direction(&scene));
    let (agree, n) = agreement(&image, &reference);
    let box_shadow = {
        let without = cpu_lit(&build(&window_file()), sun_direction(&scene));
        reference
            .iter()
            .zip(&without)
            .filter(|(a, b)| **a == Some(false) && **b == Some(true))
            .count()
    };
    // Without shadow maps the box's shadow is missing: the check fails.
    let mut no_maps = build(&file);
    let lc = no_maps.settings.shadows.lc_on();
    no_maps.settings.shadows.mode = engine::settings::ShadowMode::with_parts(lc, false);
    let image_no_maps = draw(&gpu, &no_maps, &mut renderer);
    let (agree_no_maps, _) = agreement(&image_no_maps, &reference);
    eprintln!(
        "dynamic box: shadow of {box_shadow} px; {:.2}% of {n} floor pixels agree with the ray cast ({:.2}% without shadow maps)",
        agree * 100.0,
        agree_no_maps * 100.0
    );
    assert!(box_shadow > 150, "the box should shade part of the patch: {box_shadow}");
    assert!(agree >= 0.99, "agreement {agree}");
    assert!(
        agree_no_maps < agree - 0.005,
        "without shadow maps the box shadow is missing"
    );

    // The box is not in the LC bake: the transmittance equals the bake without it.
    let plain = setup(&gpu, &build(&window_file()));
    for which in [ProbeTexture::Transmittance, ProbeTexture::Radiance] {
        assert_eq!(
            renderer.probe_atlas().download(&gpu, 0, which).unwrap(),
            plain.probe_atlas().download(&gpu, 0, which).unwrap(),
            "{which:?} bake changed by a dynamic box"
        );
    }
}

#[test]
fn a_moving_sun_moves_the_shadow_without_a_bake() {
    let gpu = require_gpu!();
    let mut scene = build(&window_file());
    let mut renderer = setup(&gpu, &scene);
    assert_eq!(renderer.bakes_done(), 1);
    let before = draw(&gpu, &scene, &mut renderer);
    let sun = entity(&scene, "sun");
    *scene.world.get::<&mut Transform>(sun).unwrap() =
        Transform::looking_at(Vec3::new(4.0, 3.6, 0.5), Vec3::new(0.0, 0.0, -0.6), Vec3::Y);
    engine::systems::propagate_transforms(&mut scene.world);
    let after = draw(&gpu, &scene, &mut renderer);
    after.save(out_dir().join("window_moved_sun.png")).unwrap();
    let reference = cpu_lit(&scene, sun_direction(&scene));
    let (agree, n) = agreement(&after, &reference);
    let changed = before
        .pixels()
        .zip(after.pixels())
        .filter(|(a, b)| (a[0] as i32 - b[0] as i32).abs() > 40)
        .count();
    eprintln!(
        "moved sun: {changed} px changed, {:.2}% of {n} floor pixels agree with the new ray cast, bakes: {}",
        agree * 100.0,
        renderer.bakes_done()
    );
    assert!(changed > 1000, "the patch should move");
    assert!(agree >= 0.99, "agreement {agree}");
    assert_eq!(renderer.bakes_done(), 1, "moving the light must not bake");
}

#[test]
fn stained_glass_tints_the_lc_shadow() {
    let gpu = require_gpu!();
    let tint = [1.0f32, 0.45, 0.2];
    let mut file = window_file();
    let text = format!(
        "(entities: [(name: \"glass\", transform: (translation: (3.0, 1.6, 0.0), scale: (0.02, 1.2, 2.0)), mesh: Some(Primitive(Cube)), material: Some((base_color: Some(({}, {}, {}, 1.0)), transmission: Some(1.0), roughness: Some(0.05))))])",
        tint[0], tint[1], tint[2]
    );
    file.entities
        .extend(parse_scene(std::path::Path::new("inline.ron"), &text).unwrap().entities);
    let clear = build(&window_file());
    let stained = build(&file);
    let mean_patch_colour = |scene: &Scene| {
        let mut renderer = setup(&gpu, scene);
        let image = draw(&gpu, scene, &mut renderer);
        // The patch as the clear window lights it (ray cast), away from its edges.
        let reference = cpu_lit(&clear, sun_direction(&clear));
        let mut sum = Vec3::ZERO;
        let mut n = 0;
        for y in 2..SIZE.1 - 2 {
            for x in 2..SIZE.0 - 2 {
                let inside = (-2i32..=2).all(|dy| {
                    (-2i32..=2).all(|dx| {
                        reference[((y as i32 + dy) as u32 * SIZE.0 + (x as i32 + dx) as u32) as usize] == Some(true)
                    })
                });
                if inside {
                    let p = image.get_pixel(x, y);
                    sum += Vec3::new(
                        scene_tests::srgb_to_linear(p[0]),
                        scene_tests::srgb_to_linear(p[1]),
                        scene_tests::srgb_to_linear(p[2]),
                    );
                    n += 1;
                }
            }
        }
        (sum / n.max(1) as f32, image)
    };
    let (white, _) = mean_patch_colour(&clear);
    let (tinted, image) = mean_patch_colour(&stained);
    image.save(out_dir().join("window_stained.png")).unwrap();
    let ratio = tinted / white;
    eprintln!(
        "stained glass: patch colour / clear patch colour = ({:.3}, {:.3}, {:.3}), glass tint {tint:?}",
        ratio.x, ratio.y, ratio.z
    );
    for c in 0..3 {
        assert!(
            (ratio[c] - tint[c]).abs() < 0.06,
            "channel {c}: {} vs tint {}",
            ratio[c],
            tint[c]
        );
    }
}

/// A shutter over half the window closes during play: while the background re-bake runs,
/// every frame's floor shows the old LC shadow exactly (the old bake stays bound); once
/// it swaps in, the sunlit patch agrees with a CPU ray cast of the new geometry, shutter
/// included, and the old patch does not.
#[test]
fn a_closed_shutter_rebakes_and_the_patch_matches_the_new_ray_cast() {
    use engine::components::Switchable;
    use engine::render::probes::rebake::Rebaker;
    let gpu = require_gpu!();
    let mut file = window_file();
    let shutter = r#"(entities: [(
        name: "shutter",
        transform: (translation: (2.99, 1.6, 0.5), rotation_deg: (0.0, 0.0, 90.0), scale: (1.2, 1.0, 1.0)),
        mesh: Some(Primitive(Plane)),
        material: Some((base_color: Some((0.5, 0.4, 0.3, 1.0)), roughness: Some(1.0))),
        switch: Some((states: [(name: "open", hidden: true), (name: "closed")], initial: "open")),
    )])"#;
    file.entities.extend(
        parse_scene(std::path::Path::new("shutter.ron"), shutter)
            .unwrap()
            .entities,
    );
    let mut scene = build(&file);
    let mut renderer = setup(&gpu, &scene);
    let open_image = draw(&gpu, &scene, &mut renderer);
    let dir = sun_direction(&scene);
    let open_reference = cpu_lit(&scene, dir);

    let e = entity(&scene, "shutter");
    let closed = (*scene.world.get::<&Switchable>(e).unwrap()).state("closed").unwrap();
    let mut rebaker = Rebaker::new(&mut renderer, scene.by_ref());
    engine::systems::set_switch(&mut scene.world, e, closed);
    engine::systems::propagate_transforms(&mut scene.world);
    rebaker.changed();
    let closed_reference = cpu_lit(&scene, dir);
    // Floor pixels in both states (the shutter hides none from this camera, or a few).
    let floor: Vec<usize> = (0..open_reference.len())
        .filter(|&i| open_reference[i].is_some() && closed_reference[i].is_some())
        .collect();
    let mut frames = 0;
    while rebaker.rebakes_done == 0 {
        rebaker.run(&mut renderer, &gpu, scene.by_ref(), 0.0).unwrap();
        frames += 1;
        assert!(frames < 100, "the re-bake never ends");
        if rebaker.rebakes_done == 0 {
            let image = draw(&gpu, &scene, &mut renderer);
            let same = floor
                .iter()
                .all(|&i| image.as_raw()[i * 4..i * 4 + 4] == open_image.as_raw()[i * 4..i * 4 + 4]);
            assert!(same, "frame {frames} during the re-bake shows a mixed LC shadow");
        }
    }
    let closed_image = draw(&gpu, &scene, &mut renderer);
    closed_image
        .save(out_dir().join("window_patch_shutter_closed.png"))
        .unwrap();
    let (agree, n) = agreement(&closed_image, &closed_reference);
    let (old_agree, _) = agreement(&open_image, &closed_reference);
    let lit = |r: &[Option<bool>]| r.iter().filter(|x| **x == Some(true)).count();
    eprintln!(
        "shutter closed after {frames} frames of re-bake: {:.2}% of {n} floor pixels agree with the new ray cast (the old patch: {:.2}%); lit pixels {} -> {}",
        agree * 100.0,
        old_agree * 100.0,
        lit(&open_reference),
        lit(&closed_reference)
    );
    assert!(
        lit(&closed_reference) < lit(&open_reference) * 3 / 4,
        "the shutter shades a good part of the patch"
    );
    assert!(agree >= 0.99, "agreement {agree}");
    assert!(
        old_agree < 0.97,
        "the old patch must disagree with the new geometry: {old_agree}"
    );
}

/// Switches `name` to `state` through play's background re-baker and runs it to the end.
/// Returns the number of probes it re-baked.
fn switch_in_play(gpu: &engine::gpu::Gpu, scene: &mut Scene, renderer: &mut Renderer, name: &str, state: &str) -> u32 {
    use engine::components::Switchable;
    use engine::render::probes::rebake::Rebaker;
    let e = entity(scene, name);
    let to = (*scene.world.get::<&Switchable>(e).unwrap()).state(state).unwrap();
    let mut rebaker = Rebaker::new(renderer, scene.by_ref());
    assert!(rebaker.switch(&mut scene.world, e, to));
    let mut frames = 0;
    while rebaker.busy(renderer, scene.by_ref()) {
        rebaker.run(renderer, gpu, scene.by_ref(), 0.0).unwrap();
        frames += 1;
        assert!(frames < 200, "the re-bake never ends");
    }
    rebaker.rebakes_done
}

/// Both cubes of every probe, bound to `renderer`'s atlas, in probe order.
fn atlas_bytes(gpu: &engine::gpu::Gpu, scene: &Scene, renderer: &Renderer) -> Vec<Vec<u8>> {
    engine::components::scene_probes(&scene.world)
        .iter()
        .map(|(e, _)| {
            let slot = renderer.probe_atlas().slot(*e).unwrap();
            ProbeTexture::ALL
                .iter()
                .flat_map(|w| renderer.probe_atlas().download(gpu, slot, *w).unwrap().levels.concat())
                .collect()
        })
        .collect()
}

/// A switchable far outside every box of the probe, seen only through an opening, closes
/// during play: the background re-bake picks the probe up (the bake point sees the
/// entity's new state), its bake then equals a full bake of the new state texel for
/// texel, and the floor's LC shadow agrees with a ray cast of the new geometry.
fn far_switch_rebakes_and_matches(fixture: &str, switch: &str, image_name: &str) {
    let gpu = require_gpu!();
    let file = scene_tests::scene_file(fixture);
    let mut scene = scene_tests::build_scene(fixture, &file);
    let mut renderer = setup(&gpu, &scene);
    let open_image = draw(&gpu, &scene, &mut renderer);
    let dir = sun_direction(&scene);
    let open_reference = cpu_lit(&scene, dir);

    open_image
        .save(out_dir().join(format!("{image_name}_open.png")))
        .unwrap();
    let (open_agree, _) = agreement(&open_image, &open_reference);
    // The patch's level in the open image judges lit and unlit in both.
    let level = lit_level(&open_image, &open_reference);

    let rebaked = switch_in_play(&gpu, &mut scene, &mut renderer, switch, "closed");
    let closed_image = draw(&gpu, &scene, &mut renderer);
    closed_image
        .save(out_dir().join(format!("{image_name}_closed.png")))
        .unwrap();
    let full = setup(&gpu, &scene);
    let identical = atlas_bytes(&gpu, &scene, &renderer) == atlas_bytes(&gpu, &scene, &full);
    let closed_reference = cpu_lit(&scene, dir);
    let (agree, n) = agreement_at(&closed_image, &closed_reference, level);
    let (old_agree, _) = agreement_at(&open_image, &closed_reference, level);
    let lit = |r: &[Option<bool>]| r.iter().filter(|x| **x == Some(true)).count();
    eprintln!(
        "{fixture}: open, {:.2}% of floor pixels agree with the ray cast (patch level {level}); `{switch}` closed: {rebaked} probe(s) re-baked, bake identical to a full bake: {identical}; {:.2}% of {n} floor pixels agree with the new ray cast (the stale patch: {:.2}%); lit pixels {} -> {}",
        open_agree * 100.0,
        agree * 100.0,
        old_agree * 100.0,
        lit(&open_reference),
        lit(&closed_reference)
    );
    assert_eq!(rebaked, 1, "the probe sees `{switch}` through the opening");
    assert!(identical, "the re-bake must equal a full bake of the new state");
    assert!(lit(&open_reference) > 2000, "open, the sun lights a patch");
    assert!(
        open_agree >= 0.99 && level > 100.0,
        "open, the image shows it: {open_agree}, level {level}"
    );
    assert!(
        lit(&closed_reference) < lit(&open_reference) / 10,
        "closed, it puts the patch out"
    );
    assert!(agree >= 0.99, "agreement {agree}");
    assert!(
        old_agree < 0.95,
        "the stale patch must disagree with the new geometry: {old_agree}"
    );
}

#[test]
fn a_cover_high_above_a_skylight_rebakes_the_probe_that_sees_it() {
    far_switch_rebakes_and_matches("tests/scenes/skylight_room.ron", "cover", "skylight_cover");
}

#[test]
fn a_panel_across_the_courtyard_rebakes_the_probe_that_sees_it() {
    far_switch_rebakes_and_matches("tests/scenes/courtyard_room.ron", "panel", "courtyard_panel");
}

/// A shutter half a metre behind a wall, inside the old 1 m reach of the probe's boxes,
/// that no bake point sees: switching it re-bakes nothing, and a full bake of the
/// switched scene is the bound bake, texel for texel.
#[test]
fn a_switch_no_bake_point_sees_rebakes_nothing() {
    let gpu = require_gpu!();
    let fixture = "tests/scenes/courtyard_room.ron";
    let mut scene = scene_tests::build_scene(fixture, &scene_tests::scene_file(fixture));
    let mut renderer = setup(&gpu, &scene);
    let rebaked = switch_in_play(&gpu, &mut scene, &mut renderer, "hidden_shutter", "closed");
    let full = setup(&gpu, &scene);
    assert_eq!(rebaked, 0, "nothing sees the shutter");
    assert!(
        atlas_bytes(&gpu, &scene, &renderer) == atlas_bytes(&gpu, &scene, &full),
        "and baking again would change nothing"
    );
}

/// The LC-visibility debug view shows what LC shadows see (issue 44): a lamp without LC
/// shadows weighed in as fully visible, so adding one brightened the view's shadowed
/// floor. Now the view with the lamp equals the view without it, pixel for pixel, and the
/// view still shows the window's patch (lit and shadowed pixels both).
#[test]
fn the_lc_visibility_view_ignores_lights_without_lc_shadows() {
    let gpu = require_gpu!();
    let view_of = |file: &SceneFile| {
        let mut scene = build(file);
        scene.settings.debug_view = engine::settings::DebugView::LcVisibility;
        let mut renderer = setup(&gpu, &scene);
        draw(&gpu, &scene, &mut renderer)
    };
    let file = window_file();
    let without = view_of(&file);
    let mut with_lamp = file.clone();
    let text = "(entities: [(name: \"lamp\", transform: (translation: (0.0, 2.0, 0.0)), light: Some((kind: Point(range: 6.0), intensity: 4.0, lc_shadows: false)))])";
    with_lamp
        .entities
        .extend(parse_scene(std::path::Path::new("inline.ron"), text).unwrap().entities);
    let with = view_of(&with_lamp);
    without.save(out_dir().join("lc_visibility_without_lamp.png")).unwrap();
    with.save(out_dir().join("lc_visibility_with_lamp.png")).unwrap();
    let greys: Vec<u8> = without.pixels().map(|p| p.0[1]).collect();
    assert!(
        greys.iter().any(|g| *g > 200) && greys.iter().any(|g| *g < 40),
        "the view shows no lit patch and shadow"
    );
    let differ = without.pixels().zip(with.pixels()).filter(|(a, b)| a != b).count();
    assert_eq!(differ, 0, "{differ} pixels changed with a lamp that LC does not shadow");
}
