//! Planar reflections: a dynamic ball's reflection in a mirror floor lands where a CPU ray
//! trace of the mirrored ray says, nothing below the plane ever shows, the planar image
//! composes with the local-cubemap reflection of the room, and a golden of the result.

use engine::scene::{Scene, SceneFile};
use scene_tests::golden::{check, Thresholds};
use scene_tests::raycast::{Pinhole, Ray, RayCaster};
use scene_tests::{entity_named, out_dir, render, require_gpu};

const SIZE: (u32, u32) = (192, 128);
const FIXTURE: &str = "tests/scenes/planar_room.ron";

fn file() -> SceneFile {
    scene_tests::scene_file(FIXTURE)
}

fn with(mut file: SceneFile, overrides: &[&str]) -> Scene {
    file.settings.apply_overrides(overrides).unwrap();
    scene_tests::build_scene(FIXTURE, &file)
}

/// Per pixel: whether the mirror floor shows the ball there (a CPU trace of the reflected
/// ray), or None off the floor.
fn cpu_ball_in_mirror(scene: &Scene) -> Vec<Option<bool>> {
    let caster = RayCaster::new(scene);
    let camera = Pinhole::new(scene, scene.camera(None).unwrap(), SIZE);
    let (floor, ball) = (entity_named(scene, "floor"), entity_named(scene, "ball"));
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
    let reference = cpu_ball_in_mirror(&scene);
    let at = |i: usize| ((i as u32) % SIZE.0, (i as u32) / SIZE.0);
    let expected = bounds(
        reference
            .iter()
            .enumerate()
            .filter(|(_, r)| **r == Some(true))
            .map(|(i, _)| at(i)),
    );
    // Floor pixels away from the floor's own silhouette edges: an anti-aliased pixel on
    // the real ball's outline is partly ball, white, though its centre sees the floor.
    let inner_floor = |i: usize| {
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
            .filter(|(i, r)| r.is_some() && inner_floor(*i) && white(image.get_pixel(at(*i).0, at(*i).1)))
            .map(|(i, _)| at(i)),
    );
    eprintln!("ball reflection bounds (x0, y0, x1, y1): GPU {got:?}, ray trace {expected:?}");
    let (e, g) = (
        expected.expect("the fixture's ball is in the mirror"),
        got.expect("no reflection of the ball"),
    );
    for (a, b) in [(e.0, g.0), (e.1, g.1), (e.2, g.2), (e.3, g.3)] {
        assert!(
            (a as i32 - b as i32).abs() <= 2,
            "bounds differ by more than 2 px: {e:?} vs {g:?}"
        );
    }
    // Pixel agreement inside the floor, away from the reflection's edge.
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
            agree += (white(image.get_pixel(x as u32, y as u32)) == r) as usize;
        }
    }
    eprintln!("ball reflection: {agree} of {n} floor pixels agree with the ray trace");
    assert!(agree as f32 / n as f32 > 0.995);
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
