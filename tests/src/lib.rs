//! Scene-test harness: a headless GPU, rendering a scene to an RGBA8 image, golden-image
//! comparison with FLIP, and CPU references (a ray caster over the scene's triangles and
//! the BRDF the shaders use) that GPU results are checked against.

pub mod golden;
pub mod layers;
pub mod raycast;
pub mod rooms;
pub mod shading;

use anyhow::{anyhow, Result};
use engine::gpu::Gpu;
use engine::render::target::OffscreenTarget;
use engine::render::{CameraView, Renderer};
use engine::scene::Scene;
use std::path::PathBuf;

/// The repository root (tests run with the test crate as working directory).
pub fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// A scene fixture under `tests/scenes/` or `assets/scenes/`, by path from the root.
pub fn fixture(path: &str) -> PathBuf {
    repo_root().join(path)
}

/// The headless GPU, or `None` (with a loud message) when there is none outside CI.
/// Under `CI=true` a missing adapter fails the test: CI must never pass by skipping.
pub fn gpu() -> Option<Gpu> {
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        // Mesa logs a harmless error per process without it.
        let dir = std::env::temp_dir().join(format!("xdg-runtime-{}", std::process::id()));
        let _ = std::fs::create_dir_all(&dir);
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let _ = std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700));
        }
        // SAFETY: set before any thread of this test reads the environment for it.
        unsafe { std::env::set_var("XDG_RUNTIME_DIR", &dir) };
    }
    match Gpu::headless() {
        Ok(gpu) => Some(gpu),
        Err(e) => {
            if in_ci() {
                panic!("CI=true but no GPU adapter is available: {e}");
            }
            eprintln!("\n!!!!!!!! SKIPPING GPU TEST: {e} !!!!!!!!\n");
            None
        }
    }
}

/// Whether the tests run under CI (`CI` set to anything but empty, `0` or `false`), where
/// a missing GPU, browser or tool fails a test instead of skipping it: the one test of it.
pub fn in_ci() -> bool {
    std::env::var("CI").is_ok_and(|v| !v.is_empty() && v != "0" && v != "false")
}

/// Gets the GPU or returns from the test (failing under CI, see [`gpu`]).
#[macro_export]
macro_rules! require_gpu {
    () => {
        match $crate::gpu() {
            Some(gpu) => gpu,
            None => return,
        }
    };
}

/// Renders `scene` from camera `camera` (or its first) at `size`, and reads it back.
pub fn render(gpu: &Gpu, scene: &Scene, camera: Option<&str>, size: (u32, u32)) -> Result<image::RgbaImage> {
    let view = camera_view(scene, camera, size)?;
    render_view(gpu, scene, &view, size)
}

pub fn camera_view(scene: &Scene, camera: Option<&str>, size: (u32, u32)) -> Result<CameraView> {
    let entity = scene.camera(camera).ok_or_else(|| anyhow!("no camera {camera:?}"))?;
    CameraView::of_entity(&scene.world, entity, size.0 as f32 / size.1 as f32)
        .ok_or_else(|| anyhow!("camera without transform"))
}

pub fn render_view(gpu: &Gpu, scene: &Scene, view: &CameraView, size: (u32, u32)) -> Result<image::RgbaImage> {
    let mut renderer = Renderer::new(gpu, OffscreenTarget::FORMAT, &scene.settings)?;
    renderer.bake_probes(gpu, scene.by_ref(), |_, _, _| {})?;
    Ok(renderer.render_image(gpu, scene.by_ref(), view, size)?)
}

/// Where tests write images for inspection (ignored by git).
pub fn out_dir() -> PathBuf {
    let dir = repo_root().join("target/test-images");
    let _ = std::fs::create_dir_all(&dir);
    dir
}

/// The mean linear radiance of the (2 `radius` + 1)² pixels of `image` around where
/// `view` projects the world point `point`. Linear: a blend is linear in radiance (sRGB
/// would stretch the steps near black).
pub fn mean_linear_around(
    image: &image::RgbaImage,
    view: &CameraView,
    point: engine::glam::Vec3,
    radius: u32,
) -> [f32; 3] {
    let clip = view.view_proj() * point.extend(1.0);
    let (w, h) = image.dimensions();
    let (px, py) = (
        ((clip.x / clip.w * 0.5 + 0.5) * w as f32) as u32,
        ((0.5 - clip.y / clip.w * 0.5) * h as f32) as u32,
    );
    let side = 2 * radius + 1;
    let mut sum = [0.0f32; 3];
    for dy in 0..side {
        for dx in 0..side {
            let p = image.get_pixel(
                (px + dx).saturating_sub(radius).min(w - 1),
                (py + dy).saturating_sub(radius).min(h - 1),
            );
            for c in 0..3 {
                sum[c] += srgb_to_linear(p[c]) / (side * side) as f32;
            }
        }
    }
    sum
}

/// The largest change of any channel between neighbours of a sweep of colours: how far
/// a blend jumps at its worst step.
pub fn max_step(colours: &[[f32; 3]]) -> f32 {
    colours
        .windows(2)
        .map(|w| (0..3).map(|c| (w[1][c] - w[0][c]).abs()).fold(0.0, f32::max))
        .fold(0.0, f32::max)
}

pub fn srgb_to_linear(c: u8) -> f32 {
    let c = c as f32 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

pub fn linear_to_srgb(c: f32) -> f32 {
    let c = c.clamp(0.0, 1.0);
    if c <= 0.0031308 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// The entity named `name` in `scene` (panics if there is none: a fixture error).
pub fn entity_named(scene: &Scene, name: &str) -> engine::hecs::Entity {
    scene
        .world
        .query::<(engine::hecs::Entity, &engine::components::Name)>()
        .iter()
        .find(|(_, n)| n.0 == name)
        .map(|(e, _)| e)
        .unwrap_or_else(|| panic!("no entity named `{name}`"))
}

/// A fixture's parsed scene file, for tests that edit it before building the world.
pub fn scene_file(path: &str) -> engine::scene::SceneFile {
    let path = fixture(path);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    engine::scene::parse_scene(&path, &text).unwrap_or_else(|e| panic!("{e}"))
}

/// Builds a (possibly edited) fixture file, relative paths resolved from `path`.
pub fn build_scene(path: &str, file: &engine::scene::SceneFile) -> Scene {
    Scene::from_file(&fixture(path), file).unwrap_or_else(|e| panic!("{e}"))
}

/// A renderer for `scene` with every probe baked (panics on failure: tests only).
pub fn baked_renderer(gpu: &Gpu, scene: &Scene) -> Renderer {
    let mut renderer = Renderer::new(gpu, OffscreenTarget::FORMAT, &scene.settings).unwrap();
    renderer.bake_probes(gpu, scene.by_ref(), |_, _, _| {}).unwrap();
    renderer
}

/// One frame of `scene` with `settings` from `camera` at `size`, through `renderer` (which
/// keeps what carries between frames): the image and the frame's figures.
pub fn render_frame(
    gpu: &Gpu,
    renderer: &mut Renderer,
    scene: &Scene,
    settings: &engine::settings::RenderSettings,
    camera: &CameraView,
    size: (u32, u32),
) -> Result<(image::RgbaImage, engine::render::FrameCpuTimes)> {
    let target = OffscreenTarget::new(&gpu.device, size);
    let output = engine::render::FrameOutput {
        view: &target.view,
        format: target.format,
        size,
    };
    let times = renderer.render(gpu, scene.by_ref().with_settings(settings), camera, output)?;
    Ok((target.read_rgba8(&gpu.device, &gpu.queue)?, times))
}
