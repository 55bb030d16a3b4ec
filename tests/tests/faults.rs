//! GPU and file-system faults: a lost device stops rendering and baking with a clear
//! error (no panic, no silent black frames); paths that name no regular file (a folder,
//! a device such as /dev/zero) are refused before anything is read.

use engine::error::EngineError;
use engine::render::Renderer;
use engine::scene::Scene;
use scene_tests::{camera_view, fixture, require_gpu};

#[test]
fn a_lost_device_stops_frames_and_bakes_with_a_clear_error() {
    let gpu = require_gpu!();
    let scene = Scene::load(&fixture("tests/scenes/sphere_lit.ron")).unwrap();
    let mut renderer = Renderer::new(&gpu, engine::render::target::OffscreenTarget::FORMAT, &scene.settings).unwrap();
    let view = camera_view(&scene, None, (64, 64)).unwrap();
    let frame = |r: &mut Renderer| r.render_image(&gpu, scene.by_ref(), &view, (64, 64));
    frame(&mut renderer).expect("a frame before the loss");
    gpu.check_lost().unwrap();

    // What a driver reset looks like to the application: the device goes away.
    gpu.device.destroy();
    gpu.wait_idle();
    let err = frame(&mut renderer).expect_err("a frame after the loss");
    assert!(matches!(err, EngineError::DeviceLost(_)), "{err}");
    let message = err.to_string();
    assert!(
        message.contains("GPU device was lost") && message.contains("Destroyed"),
        "{message}"
    );
    let bake = renderer.bake_probes(&gpu, scene.by_ref(), |_, _, _| {});
    assert!(matches!(bake, Err(EngineError::DeviceLost(_))), "{bake:?}");
}

#[test]
fn paths_that_are_no_regular_file_are_refused_before_reading() {
    for path in ["/dev/zero", "tests/scenes"] {
        let err = engine::files::read_asset_file(&fixture(path)).unwrap_err().to_string();
        assert!(err.contains("not a regular file"), "{path}: {err}");
        let err = Scene::load(&fixture(path)).err().expect("no scene").to_string();
        assert!(err.contains("not a regular file"), "{path}: {err}");
    }
    // A glTF whose buffer is /dev/zero: an error naming it, not an endless read.
    let dir = scene_tests::repo_root().join("target/test-scenes");
    std::fs::create_dir_all(&dir).unwrap();
    let gltf = dir.join("dev_zero_buffer.gltf");
    std::fs::write(
        &gltf,
        r#"{"asset":{"version":"2.0"},"buffers":[{"byteLength":12,"uri":"/dev/zero"}],
            "bufferViews":[{"buffer":0,"byteLength":12}],
            "accessors":[{"bufferView":0,"componentType":5126,"count":1,"type":"VEC3","min":[0,0,0],"max":[0,0,0]}],
            "meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],"nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}]}"#,
    )
    .unwrap();
    let mut assets = engine::assets::Assets::default();
    let Err(err) = engine::assets::gltf_import::load_gltf(&gltf, &mut assets) else {
        panic!("a /dev/zero buffer was accepted");
    };
    // Refused before any read: the URI leaves the glTF's project.
    let err = err.to_string();
    assert!(
        err.contains("`/dev/zero` is absolute") && err.contains("not read"),
        "{err}"
    );
}

/// A shader that does not compile, created through the engine's error scope, comes back
/// as an error naming the shader and what failed, not as a panic or a logged error.
#[test]
fn a_broken_shader_is_an_error_naming_it() {
    let gpu = require_gpu!();
    let device = &gpu.device;
    let err = engine::shaders::validated(device, "broken.wgsl", "module", || {
        device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("broken.wgsl"),
            source: wgpu::ShaderSource::Wgsl(
                "@fragment fn fs() -> @location(0) vec4<f32> { return undefined_name; }".into(),
            ),
        })
    })
    .map(|_| ())
    .unwrap_err();
    let message = err.to_string();
    assert!(
        matches!(err, EngineError::Shader { .. })
            && message.contains("broken.wgsl")
            && message.contains("undefined_name"),
        "{message}"
    );
    // The device is still usable: a valid module after the broken one is fine.
    engine::shaders::create_module(device, "tonemap.wgsl").expect("a good shader after a bad one");
}

/// A texture over the stated size limit is refused with its size, and a scene using it
/// gets the visible fallback instead of a failed GPU allocation.
#[test]
fn an_oversized_texture_falls_back_with_a_clear_warning() {
    use engine::assets::texture::MAX_TEXTURE_SIZE;
    use engine::assets::{SamplerDesc, TextureData};
    let dir = scene_tests::repo_root().join("target/test-scenes");
    std::fs::create_dir_all(&dir).unwrap();
    let png = dir.join("too_wide.png");
    image::RgbaImage::new(MAX_TEXTURE_SIZE + 1, 1).save(&png).unwrap();
    let Err(err) = TextureData::load(&png, true, SamplerDesc::GLTF_DEFAULT) else {
        panic!("an oversized texture was accepted");
    };
    let err = err.to_string();
    assert!(
        err.contains("too_wide.png") && err.contains("8193x1 is outside 1..=8192"),
        "{err}"
    );
    let fallback = TextureData::load_or_fallback(&png, true, SamplerDesc::GLTF_DEFAULT);
    assert_eq!((fallback.width, fallback.height), (8, 8), "the magenta checker");
}
