//! Golden images (FLIP) of the shipped scenes (the demo level and the calibration
//! gallery) and a shared glTF sample. The
//! geometry and shading are proven by render_geometry.rs; these catch everything else
//! that changes a picture (materials, textures, tone mapping, lights).

use engine::scene::Scene;
use scene_tests::golden::{check, flip, Thresholds};
use scene_tests::{fixture, render, require_gpu};

#[test]
fn level_overview_camera() {
    let gpu = require_gpu!();
    let scene = Scene::load(&engine::scene::default_scene_path().unwrap()).unwrap();
    let image = render(&gpu, &scene, Some("overview"), (320, 180)).unwrap();
    check("level_overview", &image, Thresholds::default()).unwrap();
}

#[test]
fn gallery_scene_main_camera() {
    let gpu = require_gpu!();
    let scene = Scene::load(&fixture("assets/scenes/gallery.ron")).unwrap();
    let image = render(&gpu, &scene, Some("main"), (256, 192)).unwrap();
    check("gallery_main", &image, Thresholds::default()).unwrap();

    // The comparison is not blind: the image mirrored left-right, or rendered with the
    // other camera, is far outside the same thresholds.
    let mirrored = image::imageops::flip_horizontal(&image);
    let (stats, _) = flip(&image, &mirrored, 0.99);
    assert!(
        stats.mean > 10.0 * Thresholds::default().mean,
        "mirrored mean {}",
        stats.mean
    );
}

#[test]
fn box_textured_sample() {
    let gpu = require_gpu!();
    let scene = Scene::from_gltf(&fixture("tests/data/gltf/BoxTextured.gltf")).unwrap();
    let image = render(&gpu, &scene, None, (128, 128)).unwrap();
    check("box_textured", &image, Thresholds::default()).unwrap();
}
