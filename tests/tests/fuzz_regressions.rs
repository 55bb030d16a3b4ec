//! Inputs kept from fuzzing (tests/data/fuzz/; see docs/testing.md, "Fuzzing"): each goes
//! through the same entry point as its fuzz target and must come back as a value or an
//! error naming the file, never a panic, a hang or an allocation failure.

use engine::scene::Scene;
use scene_tests::fixture;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

fn inputs(dir: &str) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(fixture(dir))
        .unwrap_or_else(|e| panic!("{dir}: {e}"))
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file() && p.extension().is_none_or(|x| x != "md"))
        .collect();
    files.sort();
    files
}

fn replay(dir: &str, entry: impl Fn(&Path, &[u8]) -> Result<Scene, engine::EngineError>) {
    let files = inputs(dir);
    assert!(!files.is_empty(), "{dir} holds no inputs");
    for file in files {
        let bytes = std::fs::read(&file).unwrap();
        let start = Instant::now();
        // Named like the fuzz targets' inputs, so relative asset paths resolve nowhere.
        let name = Path::new("fuzz-empty").join(file.file_name().unwrap());
        let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| entry(&name, &bytes).map(|_| ())));
        let elapsed = start.elapsed();
        match result {
            Ok(Ok(())) => eprintln!("{}: loads", file.display()),
            Ok(Err(e)) => {
                let message = e.to_string();
                assert!(
                    message.contains("fuzz-empty"),
                    "{}: error does not name the file: {message}",
                    file.display()
                );
                eprintln!("{}: {message}", file.display());
            }
            Err(_) => panic!("{}: panicked", file.display()),
        }
        assert!(
            elapsed < Duration::from_secs(10),
            "{}: took {elapsed:?}",
            file.display()
        );
    }
}

#[test]
fn scene_inputs_found_by_fuzzing_are_handled() {
    replay("tests/data/fuzz/scene", Scene::from_bytes);
}

#[test]
fn gltf_inputs_found_by_fuzzing_are_handled() {
    replay("tests/data/fuzz/gltf", Scene::from_gltf_bytes);
}
