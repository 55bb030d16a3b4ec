//! Planar reflections: a dynamic ball's reflection in a mirror floor lands where a CPU ray
//! trace of the mirrored ray says, nothing below the plane ever shows, the planar image
//! composes with the local-cubemap reflection of the room, and a golden of the result.
//! With several mirrors: each one in view reflects the ball where the ray trace says,
//! within the budget of views (the largest mirrors get them, the rest show the probes),
//! one out of view costs no view and changes nothing, and the choice holds steady along
//! a slow camera path.

use engine::glam::Vec3;
use engine::hecs::Entity;
use engine::render::CameraView;
use engine::scene::{Scene, SceneFile};
use scene_tests::golden::{check, Thresholds};
use scene_tests::raycast::{Pinhole, Ray, RayCaster};
use scene_tests::{baked_renderer, camera_view, entity_named, out_dir, render, render_frame, require_gpu};

const SIZE: (u32, u32) = (192, 128);
const FIXTURE: &str = "tests/scenes/planar_room.ron";
/// The planar room with a second mirror on its far wall and a third behind the camera.
const MIRRORS: &str = "tests/scenes/mirrors_room.ron";

fn file() -> SceneFile {
    scene_tests::scene_file(FIXTURE)
}

fn with(file: SceneFile, overrides: &[&str]) -> Scene {
    built(FIXTURE, file, overrides)
}

fn built(path: &str, mut file: SceneFile, overrides: &[&str]) -> Scene {
    file.settings.apply_overrides(overrides).unwrap();
    scene_tests::build_scene(path, &file)
}

/// Per pixel: whether the mirror floor shows the ball there (a CPU trace of the reflected
/// ray), or None off the floor.
fn cpu_ball_in_mirror(scene: &Scene) -> Vec<Option<bool>> {
    cpu_ball_in(scene, "floor")
}

/// Per pixel: whether the mirror `mirror` shows the ball there (a CPU trace of the
/// reflected ray), or None off that mirror.
fn cpu_ball_in(scene: &Scene, mirror: &str) -> Vec<Option<bool>> {
    let caster = RayCaster::new(scene);
    let camera = Pinhole::new(scene, scene.camera(None).unwrap(), SIZE);
    let (floor, ball) = (entity_named(scene, mirror), entity_named(scene, "ball"));
    (0..SIZE.1)
        .flat_map(|y| (0..SIZE.0).map(move |x| (x, y)))
        .map(|(x, y)| {
            let ray = camera.ray(x, y, SIZE);
            let hit = caster.cast(&ray)?;
            if hit.entity != floor {
                return None;
            }
            let dir = ray.dir - 2.0 * ray.dir.dot(hit.normal) * hit.normal;
            let seen = caster.cast(&Ray {
                origin: hit.position + hit.normal * 1e-4,
                dir,
            });
            Some(seen.is_some_and(|h| h.entity == ball))
        })
        .collect()
}

/// Floor pixels showing the (white, emissive) ball.
fn white(p: &image::Rgba<u8>) -> bool {
    p[0] > 200 && p[1] > 200 && p[2] > 200
}

fn bounds(mask: impl Iterator<Item = (u32, u32)>) -> Option<(u32, u32, u32, u32)> {
    mask.fold(None, |b, (x, y)| match b {
        None => Some((x, y, x, y)),
        Some((x0, y0, x1, y1)) => Some((x0.min(x), y0.min(y), x1.max(x), y1.max(y))),
    })
}

#[test]
fn the_ball_reflects_where_the_mirrored_ray_says() {
    let gpu = require_gpu!();
    let scene = with(file(), &[]);
    let image = render(&gpu, &scene, None, SIZE).unwrap();
    image.save(out_dir().join("planar_ball.png")).unwrap();
    assert_reflection(&image, &cpu_ball_in_mirror(&scene), "floor");
}

/// Asserts that `image` shows the ball in a mirror where `reference` (of
/// [`cpu_ball_in`]) says: the reflection's bounds within 2 px of the ray trace's, and
/// 99.5% of the mirror's pixels away from the reflection's edge agreeing.
fn assert_reflection(image: &image::RgbaImage, reference: &[Option<bool>], mirror: &str) {
    let at = |i: usize| ((i as u32) % SIZE.0, (i as u32) / SIZE.0);
    let expected = bounds(
        reference
            .iter()
            .enumerate()
            .filter(|(_, r)| **r == Some(true))
            .map(|(i, _)| at(i)),
    );
    // Mirror pixels away from the mirror's own silhouette edges: an anti-aliased pixel on
    // the real ball's outline is partly ball, white, though its centre sees the mirror.
    let inner_mirror = |i: usize| {
        let (x, y) = at(i);
        x > 0
            && y > 0
            && x + 1 < SIZE.0
            && y + 1 < SIZE.1
            && [(x - 1, y), (x + 1, y), (x, y - 1), (x, y + 1)]
                .iter()
                .all(|&(u, v)| reference[(v * SIZE.0 + u) as usize].is_some())
    };
    let got = bounds(
        reference
            .iter()
            .enumerate()
            .filter(|(i, r)| r.is_some() && inner_mirror(*i) && white(image.get_pixel(at(*i).0, at(*i).1)))
            .map(|(i, _)| at(i)),
    );
    eprintln!("{mirror}: ball reflection bounds (x0, y0, x1, y1): GPU {got:?}, ray trace {expected:?}");
    let (e, g) = (
        expected.unwrap_or_else(|| panic!("{mirror}: the fixture's ball is not in the mirror")),
        got.unwrap_or_else(|| panic!("{mirror}: no reflection of the ball")),
    );
    for (a, b) in [(e.0, g.0), (e.1, g.1), (e.2, g.2), (e.3, g.3)] {
        assert!(
            (a as i32 - b as i32).abs() <= 2,
            "{mirror}: bounds differ by more than 2 px: {e:?} vs {g:?}"
        );
    }
    // Pixel agreement inside the mirror, away from the reflection's edge.
    let (agree, n) = agreement(image, reference, white);
    eprintln!("{mirror}: {agree} of {n} mirror pixels agree with the ray trace");
    assert!(agree as f32 / n as f32 > 0.995, "{mirror}: {agree} of {n}");
}

/// Of the pixels of `reference`'s mirror away from the reflection's edge, how many
/// `shows_ball` judges as the ray trace does, and how many there are.
fn agreement(
    image: &image::RgbaImage,
    reference: &[Option<bool>],
    shows_ball: impl Fn(&image::Rgba<u8>) -> bool,
) -> (usize, usize) {
    let w = SIZE.0 as i32;
    let (mut agree, mut n) = (0, 0);
    for (i, r) in reference.iter().enumerate() {
        let Some(r) = *r else { continue };
        let (x, y) = (i as i32 % w, i as i32 / w);
        let edge = (-1..=1).any(|dy| {
            (-1..=1).any(|dx| {
                let j = (y + dy) * w + x + dx;
                j < 0 || j as usize >= reference.len() || reference[j as usize] != Some(r)
            })
        });
        if !edge {
            n += 1;
            agree += (shows_ball(image.get_pixel(x as u32, y as u32)) == r) as usize;
        }
    }
    (agree, n)
}

/// Floor pixels of the cyan colour of the box under the floor.
fn cyan_pixels(image: &image::RgbaImage) -> usize {
    image.pixels().filter(|p| p[1] > 160 && p[2] > 160 && p[0] < 90).count()
}

#[test]
fn nothing_below_the_plane_shows_in_the_mirror() {
    let gpu = require_gpu!();
    // Cyan-looking pixels appear where the green and blue walls meet; the count without
    // the box is the baseline the box must not add to.
    let mut without = file();
    without.entities.retain(|e| e.name != "below");
    for mode in ["reflections.planar=dynamic", "reflections.planar=all"] {
        let baseline = cyan_pixels(&render(&gpu, &with(without.clone(), &[mode]), None, SIZE).unwrap());
        let image = render(&gpu, &with(file(), &[mode]), None, SIZE).unwrap();
        assert_eq!(
            cyan_pixels(&image),
            baseline,
            "{mode}: the cyan box under the floor leaks into the reflection"
        );
    }
    // The check can fail: the same box above the floor is seen (directly and mirrored).
    let mut raised = file();
    raised
        .entities
        .iter_mut()
        .find(|e| e.name == "below")
        .unwrap()
        .transform
        .translation[1] = 0.6;
    let baseline = cyan_pixels(&render(&gpu, &with(without, &[]), None, SIZE).unwrap());
    let raised_cyan = cyan_pixels(&render(&gpu, &with(raised, &[]), None, SIZE).unwrap());
    eprintln!("cyan box: {baseline} cyan px without it or below the floor, {raised_cyan} px when above it");
    assert!(raised_cyan > baseline + 100);
}

#[test]
fn planar_and_lc_reflections_compose() {
    let gpu = require_gpu!();
    let both = render(&gpu, &with(file(), &[]), None, SIZE).unwrap();
    let no_planar = render(&gpu, &with(file(), &["reflections.planar=off"]), None, SIZE).unwrap();
    let no_lc = render(&gpu, &with(file(), &["reflections.lc=off"]), None, SIZE).unwrap();
    both.save(out_dir().join("planar_compose.png")).unwrap();
    let scene = with(file(), &[]);
    let reference = cpu_ball_in_mirror(&scene);
    let floor: Vec<(u32, u32, bool)> = reference
        .iter()
        .enumerate()
        .filter_map(|(i, r)| r.map(|r| ((i as u32) % SIZE.0, (i as u32) / SIZE.0, r)))
        .collect();
    let count = |img: &image::RgbaImage, ball: bool| {
        floor
            .iter()
            .filter(|(x, y, r)| *r == ball && white(img.get_pixel(*x, *y)))
            .count()
    };
    let ball_px = floor.iter().filter(|f| f.2).count();
    // Room in the mirror: floor pixels off the ball reflection, brightness of the LC
    // reflection (the walls are bright checkers; without LC the floor is black).
    let room_level = |img: &image::RgbaImage| {
        let v: Vec<f32> = floor
            .iter()
            .filter(|f| !f.2)
            .map(|(x, y, _)| img.get_pixel(*x, *y).0[..3].iter().map(|c| *c as f32).sum::<f32>())
            .collect();
        v.iter().sum::<f32>() / v.len() as f32
    };
    eprintln!(
        "composition: ball reflection {} / {} / {} px of {ball_px} (LC+planar / LC only / planar only); room in the mirror: mean {:.0} / {:.0} / {:.0}",
        count(&both, true),
        count(&no_planar, true),
        count(&no_lc, true),
        room_level(&both),
        room_level(&no_planar),
        room_level(&no_lc)
    );
    assert!(
        count(&both, true) as f32 > 0.9 * ball_px as f32,
        "LC + planar shows the ball"
    );
    assert_eq!(
        count(&no_planar, true),
        0,
        "planar off: the ball is missing from the reflection"
    );
    assert!(
        (room_level(&both) - room_level(&no_planar)).abs() < 2.0,
        "the room reflection is the same with and without planar"
    );
    assert!(room_level(&both) > 150.0, "the room is in the mirror (from the LC)");
    assert!(
        room_level(&no_lc) < 20.0,
        "without LC the mirror shows no room in dynamic mode"
    );
}

#[test]
fn golden_lc_plus_planar() {
    let gpu = require_gpu!();
    let image = render(&gpu, &with(file(), &[]), None, (256, 192)).unwrap();
    check("planar_room", &image, Thresholds::default()).unwrap();
}

/// The mirrors room with `overrides`, a baked renderer for it, and its camera.
fn mirrors_room(
    gpu: &engine::gpu::Gpu,
    file: SceneFile,
    overrides: &[&str],
) -> (Scene, engine::render::Renderer, CameraView) {
    let scene = built(MIRRORS, file, overrides);
    let renderer = baked_renderer(gpu, &scene);
    let camera = camera_view(&scene, None, SIZE).unwrap();
    (scene, renderer, camera)
}

fn sorted(mut e: Vec<Entity>) -> Vec<Entity> {
    e.sort();
    e
}

#[test]
fn every_mirror_in_view_reflects_the_ball_where_the_mirrored_ray_says() {
    let gpu = require_gpu!();
    let (scene, mut renderer, camera) = mirrors_room(&gpu, scene_tests::scene_file(MIRRORS), &[]);
    let (image, times) = render_frame(&gpu, &mut renderer, &scene, &scene.settings, &camera, SIZE).unwrap();
    image.save(out_dir().join("planar_two_mirrors.png")).unwrap();
    for mirror in ["floor", "wall_mirror"] {
        assert_reflection(&image, &cpu_ball_in(&scene, mirror), mirror);
    }
    let viewed = times.planar_views.iter().map(|v| v.reflector).collect();
    assert_eq!(
        sorted(viewed),
        sorted(vec![entity_named(&scene, "floor"), entity_named(&scene, "wall_mirror")]),
        "the two mirrors in view have views, the one behind the camera none"
    );
    for v in &times.planar_views {
        eprintln!(
            "view in layer {}: {}x{} texels, {} draws ({} culled)",
            v.layer, v.texels.0, v.texels.1, v.draws.submitted, v.draws.culled
        );
        assert_eq!(v.weight, 1.0, "the first frame shows its views whole");
    }
    // Each view renders only its mirror's rect: the wall mirror's is a fraction of the
    // view (at scale 1, the view is 192 x 128).
    let wall = entity_named(&scene, "wall_mirror");
    let wall_view = times.planar_views.iter().find(|v| v.reflector == wall).unwrap();
    assert!(
        wall_view.texels.0 * wall_view.texels.1 < SIZE.0 * SIZE.1 / 4,
        "{:?}",
        wall_view.texels
    );
}

#[test]
fn over_the_budget_the_largest_mirror_has_the_view_and_the_other_shows_the_probes() {
    let gpu = require_gpu!();
    let file = scene_tests::scene_file(MIRRORS);
    let (scene, mut renderer, camera) = mirrors_room(&gpu, file.clone(), &["reflections.planar_views=1"]);
    let (image, times) = render_frame(&gpu, &mut renderer, &scene, &scene.settings, &camera, SIZE).unwrap();
    image.save(out_dir().join("planar_budget_1.png")).unwrap();
    let viewed: Vec<Entity> = times.planar_views.iter().map(|v| v.reflector).collect();
    assert_eq!(viewed, vec![entity_named(&scene, "floor")], "the floor covers the most");
    assert_reflection(&image, &cpu_ball_in(&scene, "floor"), "floor");
    // The wall mirror shows what it shows without planar reflections: the probes.
    let (off, mut off_renderer, _) = mirrors_room(&gpu, file, &["reflections.planar=off"]);
    let (probes_only, _) = render_frame(&gpu, &mut off_renderer, &off, &off.settings, &camera, SIZE).unwrap();
    let wall = cpu_ball_in(&scene, "wall_mirror");
    let mut differ = 0;
    let mut pixels = 0;
    for (i, r) in wall.iter().enumerate() {
        if r.is_some() {
            let (x, y) = (i as u32 % SIZE.0, i as u32 / SIZE.0);
            let (a, b) = (image.get_pixel(x, y), probes_only.get_pixel(x, y));
            pixels += 1;
            differ += usize::from((0..3).any(|c| a[c].abs_diff(b[c]) > 1));
        }
    }
    eprintln!("wall mirror without a view: {differ} of {pixels} pixels differ from planar off");
    assert!(
        pixels > 500 && wall.contains(&Some(true)),
        "the fixture's wall mirror shows the ball"
    );
    assert_eq!(differ, 0, "the wall mirror shows the probes' reflection alone");
}

#[test]
fn a_mirror_out_of_view_renders_no_view_and_changes_nothing() {
    let gpu = require_gpu!();
    let file = scene_tests::scene_file(MIRRORS);
    let mut plain = file.clone();
    plain
        .entities
        .iter_mut()
        .find(|e| e.name == "back_mirror")
        .unwrap()
        .planar_reflector = None;
    let budget = ["reflections.planar_views=4"];
    let (scene, mut renderer, camera) = mirrors_room(&gpu, file, &budget);
    let (image, times) = render_frame(&gpu, &mut renderer, &scene, &scene.settings, &camera, SIZE).unwrap();
    let (without, mut plain_renderer, _) = mirrors_room(&gpu, plain, &budget);
    let (reference, plain_times) =
        render_frame(&gpu, &mut plain_renderer, &without, &without.settings, &camera, SIZE).unwrap();
    let back = entity_named(&scene, "back_mirror");
    assert_eq!(times.planar_views.len(), 2, "the back mirror got a view");
    assert!(times.planar_views.iter().all(|v| v.reflector != back));
    let draws =
        |t: &engine::render::FrameCpuTimes| t.draws.iter().find(|(p, _)| *p == "planar_reflection").map(|(_, d)| *d);
    assert_eq!(draws(&times), draws(&plain_times), "the same mirror draws");
    assert!(image == reference, "a mirror out of view changed the image");
    // The check can fail: turned round, the camera sees the back mirror, which gets a view.
    let turned = CameraView {
        view: engine::glam::camera::rh::view::look_at_mat4(
            Vec3::new(0.0, 1.6, -1.0),
            Vec3::new(0.0, 1.4, 4.0),
            Vec3::Y,
        ),
        ..camera
    };
    let (_, times) = render_frame(&gpu, &mut renderer, &scene, &scene.settings, &turned, SIZE).unwrap();
    assert!(
        times.planar_views.iter().any(|v| v.reflector == back),
        "turned round, the back mirror has no view"
    );
}

/// A camera walking slowly from the floor's middle towards the wall mirror, looking
/// from the floor up to the mirror with a head's sway: with one view, it passes from the
/// floor to the wall mirror once, fading, and never back and forth.
#[test]
fn the_choice_holds_steady_as_the_camera_moves_slowly() {
    let gpu = require_gpu!();
    let (scene, mut renderer, _) =
        mirrors_room(&gpu, scene_tests::scene_file(MIRRORS), &["reflections.planar_views=1"]);
    let small = (96, 64);
    let frames = 90;
    let (mut holders, mut changes, mut last) = (Vec::new(), 0, None);
    for f in 0..frames {
        let t = f as f32 / (frames - 1) as f32;
        let sway = 0.08 * (f as f32 * 0.9).sin();
        let eye = Vec3::new(sway, 1.6, 1.5 - 3.0 * t);
        let target = Vec3::new(0.0, 0.2 + 1.3 * t + sway, -4.0);
        let view = CameraView {
            view: engine::glam::camera::rh::view::look_at_mat4(eye, target, Vec3::Y),
            proj: engine::glam::camera::rh::proj::directx::perspective(1.0, 1.5, 0.05, 30.0),
            position: eye,
        };
        let (_, times) = render_frame(&gpu, &mut renderer, &scene, &scene.settings, &view, small).unwrap();
        assert!(times.planar_views.len() <= 1, "frame {f}: over the budget");
        let whole = times.planar_views.iter().find(|v| v.weight >= 1.0).map(|v| v.reflector);
        holders.push(times.planar_views.first().map(|v| (v.reflector, v.weight)));
        if whole.is_some() && whole != last {
            changes += 1;
            last = whole;
        }
    }
    // Frame by frame, shown as runs: (view's reflector and weight, frames).
    let mut runs: Vec<(Option<(Entity, f32)>, usize)> = Vec::new();
    for h in &holders {
        match runs.last_mut() {
            Some((last, n)) if last == h => *n += 1,
            _ => runs.push((*h, 1)),
        }
    }
    eprintln!("views frame by frame (view, frames): {runs:?}");
    let (floor, wall) = (entity_named(&scene, "floor"), entity_named(&scene, "wall_mirror"));
    assert_eq!(holders.first().copied().flatten().map(|h| h.0), Some(floor));
    assert_eq!(holders.last().copied().flatten().map(|h| h.0), Some(wall));
    assert_eq!(changes, 2, "the floor's view, then the wall mirror's, once");
}
