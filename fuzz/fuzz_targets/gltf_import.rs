//! glTF import: any bytes (JSON glTF or GLB) through parsing, the accessor and index
//! pre-checks, buffer loading (data URIs, the GLB chunk), mesh/material/texture import,
//! spawning the node hierarchy into a world, resolving its transforms and bounds.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = engine::scene::Scene::from_gltf_bytes(std::path::Path::new("fuzz-empty/input.gltf"), data);
});
