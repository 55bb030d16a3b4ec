//! Passes hand over what they produce: the shadow pass its maps, the planar pass its view,
//! and the forward pass binds what they handed over this frame. A renderer that went
//! through other shadow-map sizes, other view sizes (the planar target's) and frames
//! without shadow maps or planar reflection must draw exactly what a fresh renderer draws,
//! which it cannot if the forward pass kept sampling a target the pass has since replaced.

use engine::render::target::OffscreenTarget;
use engine::render::Renderer;
use engine::scene::Scene;
use scene_tests::{camera_view, out_dir, require_gpu};

const SCENE: &str = "assets/scenes/default.ron";

/// Frost Hall with `overrides` (the sun casts a shadow map, the ice floor is a planar
/// reflector with a dynamic crystal over it).
fn frost_hall(overrides: &[&str]) -> Scene {
    let mut file = scene_tests::scene_file(SCENE);
    file.settings.apply_overrides(overrides).unwrap();
    scene_tests::build_scene(SCENE, &file)
}

fn frame(gpu: &engine::gpu::Gpu, renderer: &mut Renderer, scene: &Scene, size: (u32, u32)) -> image::RgbaImage {
    let view = camera_view(scene, None, size).unwrap();
    renderer.render_image(gpu, scene.by_ref(), &view, size).unwrap()
}

#[test]
fn a_renderer_draws_what_its_passes_handed_over_this_frame() {
    let gpu = require_gpu!();
    // Each step reallocates something a later pass samples: the shadow maps (map size),
    // the planar target (view size), or drops a pass's output altogether.
    let steps: [(&[&str], (u32, u32)); 5] = [
        (&["shadows.map_size=512"], (240, 136)),
        (&["shadows.map_size=2048"], (240, 136)),
        (&["shadows.map_size=2048"], (320, 180)),
        (&["shadows.mode=lc", "reflections.planar=off"], (320, 180)),
        (&["shadows.map_size=1024"], (240, 136)),
    ];
    let first = frost_hall(steps[0].0);
    let mut reused = Renderer::new(&gpu, OffscreenTarget::FORMAT, &first.settings).unwrap();
    reused.bake_probes(&gpu, first.by_ref(), |_, _, _| {}).unwrap();
    for (i, (overrides, size)) in steps.iter().enumerate() {
        let scene = frost_hall(overrides);
        let drawn = frame(&gpu, &mut reused, &scene, *size);
        let mut fresh = Renderer::new(&gpu, OffscreenTarget::FORMAT, &scene.settings).unwrap();
        fresh.bake_probes(&gpu, scene.by_ref(), |_, _, _| {}).unwrap();
        let expected = frame(&gpu, &mut fresh, &scene, *size);
        let differing = drawn.pixels().zip(expected.pixels()).filter(|(a, b)| a != b).count();
        if differing > 0 {
            drawn
                .save(out_dir().join(format!("pass_outputs_{i}_reused.png")))
                .unwrap();
            expected
                .save(out_dir().join(format!("pass_outputs_{i}_fresh.png")))
                .unwrap();
        }
        assert_eq!(
            differing, 0,
            "step {i} ({overrides:?} at {size:?}): {differing} pixels differ from a fresh renderer's"
        );
    }
}
