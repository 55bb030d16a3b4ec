//! CPU-only shader checks: every WGSL entry shader composes and passes naga's validator,
//! every file under `shaders/` is registered, and every uniform struct's Rust twin has
//! the size naga computes for the WGSL struct.

use engine::render::uniforms::LAYOUTS;
use engine::shaders::{compose, ENTRY_SHADERS, FILES};
use engine::wgpu::naga;

fn parse_and_validate(name: &str) -> naga::Module {
    let source = compose(name).unwrap_or_else(|e| panic!("{name}: {e}"));
    let module = naga::front::wgsl::parse_str(&source)
        .unwrap_or_else(|e| panic!("{}", e.emit_to_string_with_path(&source, name)));
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::default(),
    )
    .validate(&module)
    .unwrap_or_else(|e| panic!("{}", e.emit_to_string_with_path(&source, name)));
    module
}

#[test]
fn every_entry_shader_validates() {
    for name in ENTRY_SHADERS {
        let module = parse_and_validate(name);
        assert!(!module.entry_points.is_empty(), "{name} has no entry point");
    }
}

#[test]
fn every_shader_file_is_registered() {
    let root = scene_tests::repo_root().join("shaders");
    let mut on_disk = Vec::new();
    for dir in [root.clone(), root.join("common")] {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "wgsl") {
                on_disk.push(path.strip_prefix(&root).unwrap().to_string_lossy().replace('\\', "/"));
            }
        }
    }
    on_disk.sort();
    let mut registered: Vec<String> = FILES.iter().map(|(n, _)| n.to_string()).collect();
    registered.sort();
    assert_eq!(on_disk, registered, "shaders/ and engine::shaders::FILES disagree");
    for (name, source) in FILES {
        let disk = std::fs::read_to_string(root.join(name)).unwrap();
        assert_eq!(&disk, source, "{name}: embedded copy is stale (rebuild)");
    }
}

#[test]
fn uniform_structs_match_their_rust_twins() {
    for (struct_name, shader, rust_size) in LAYOUTS {
        let module = parse_and_validate(shader);
        let ty = module
            .types
            .iter()
            .find(|(_, t)| t.name.as_deref() == Some(*struct_name))
            .unwrap_or_else(|| panic!("{shader} has no struct {struct_name}"))
            .1;
        let naga::TypeInner::Struct { span, .. } = ty.inner else {
            panic!("{struct_name} is not a struct");
        };
        assert_eq!(
            span as usize, *rust_size,
            "{struct_name}: WGSL {span} bytes, Rust {rust_size} bytes"
        );
    }
}

#[test]
fn a_broken_include_is_an_error_naming_the_shader() {
    // compose() only knows registered files; an unknown one is a clear error.
    let err = compose("no_such_shader.wgsl").unwrap_err().to_string();
    assert!(err.contains("no_such_shader.wgsl"), "{err}");
}
