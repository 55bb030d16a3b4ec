//! Scene files: any bytes through the RON parser and, when they parse, through the scene
//! builder (its meaning checks, primitives, probes, paths, limits). Relative mesh and
//! texture paths resolve in a folder that does not exist, so inputs pull in no assets.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = engine::scene::Scene::from_bytes(std::path::Path::new("fuzz-empty/input.ron"), data);
});
