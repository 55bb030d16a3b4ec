//! CPU-only shader checks: every WGSL entry shader composes and passes naga's validator,
//! every WGSL file (under `shaders/` and beside the passes) is registered, and every uniform struct's Rust twin has
//! the size naga computes for the WGSL struct.

use engine::render::uniforms::LAYOUTS;
use engine::shaders::{compose, source_path, ENTRY_SHADERS, FILES};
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

/// Every `.wgsl` file under `shaders/` and `engine/src` (paths from the repository root).
fn wgsl_files_on_disk() -> Vec<String> {
    fn walk(dir: &std::path::Path, root: &std::path::Path, out: &mut Vec<String>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                walk(&path, root, out);
            } else if path.extension().is_some_and(|e| e == "wgsl") {
                out.push(path.strip_prefix(root).unwrap().to_string_lossy().replace('\\', "/"));
            }
        }
    }
    let root = scene_tests::repo_root();
    let mut out = Vec::new();
    for dir in ["shaders", "engine/src"] {
        walk(&root.join(dir), &root, &mut out);
    }
    out.sort();
    out
}

#[test]
fn every_shader_file_is_registered() {
    let root = scene_tests::repo_root();
    let mut registered: Vec<String> = FILES.iter().map(|(n, _)| source_path(n)).collect();
    registered.sort();
    assert_eq!(
        wgsl_files_on_disk(),
        registered,
        "the WGSL files on disk and engine::shaders::FILES disagree"
    );
    for (name, source) in FILES {
        let disk = std::fs::read_to_string(root.join(source_path(name))).unwrap();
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

/// Every variant of the scene shader that a shipped scene can use passes naga's
/// validation once its constants are substituted, as a pipeline creation does: each
/// shipped scene's material features, with every combination of frame features, PCF
/// kernel and debug view, for both fragment entry points.
#[test]
fn every_variant_a_shipped_scene_can_use_validates() {
    use engine::render::variant::{world_material_features, FrameFeatures, FrameVariant, VariantKey};
    use engine::settings::DebugView;
    let module = parse_and_validate("forward.wgsl");
    let info = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::default(),
    )
    .validate(&module)
    .unwrap();
    let scenes = scene_tests::repo_root().join("assets/scenes");
    let mut keys: Vec<(&str, VariantKey)> = Vec::new();
    let mut scene_count = 0;
    for entry in std::fs::read_dir(&scenes).unwrap() {
        let path = entry.unwrap().path();
        // Scenes only: `*.checks.ron` are their checks (`game check`).
        let is_checks = path.to_str().is_some_and(|p| p.ends_with(".checks.ron"));
        if path.extension().is_none_or(|e| e != "ron") || is_checks {
            continue;
        }
        let scene = engine::scene::Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
        scene_count += 1;
        for material in world_material_features(&scene.world) {
            keys.push(("fs_transmittance", VariantKey::transmittance(material)));
            for bits in 0..=FrameFeatures::all().bits() {
                for pcf_radius in 0..=4 {
                    for debug_view in [
                        DebugView::None,
                        DebugView::LcVisibility,
                        DebugView::Reflection,
                        DebugView::ProxyError,
                    ] {
                        let frame = FrameVariant {
                            features: FrameFeatures::from_bits_truncate(bits),
                            pcf_radius,
                            debug_view,
                        };
                        keys.push(("fs_main", VariantKey::new(frame, material)));
                    }
                }
            }
        }
    }
    keys.sort();
    keys.dedup();
    assert!(
        scene_count >= 4,
        "found {scene_count} scenes under {}",
        scenes.display()
    );
    for (entry, key) in &keys {
        let constants: naga::back::PipelineConstants =
            key.constants().into_iter().map(|(n, v)| (n.to_string(), v)).collect();
        for (stage, name) in [
            (naga::ShaderStage::Vertex, "vs_main"),
            (naga::ShaderStage::Fragment, *entry),
        ] {
            naga::back::pipeline_constants::process_overrides(&module, &info, Some((stage, name)), &constants)
                .unwrap_or_else(|e| panic!("{name} [{}]: {e:?}", key.label()));
        }
    }
    println!("{} variants of forward.wgsl validated", keys.len());
    assert!(keys.len() > 100, "only {} variants", keys.len());
}

/// A WGSL constant that the Rust side does not set would silently keep its default;
/// a Rust constant the shader lacks fails pipeline creation. Both lists must agree.
#[test]
fn variant_constants_match_the_shader_overrides() {
    use engine::render::variant::{FrameVariant, MaterialFeatures, VariantKey};
    let module = parse_and_validate("forward.wgsl");
    let mut in_shader: Vec<String> = module.overrides.iter().filter_map(|(_, o)| o.name.clone()).collect();
    in_shader.sort();
    let mut in_rust: Vec<String> = VariantKey::new(FrameVariant::default(), MaterialFeatures::empty())
        .constants()
        .into_iter()
        .map(|(n, _)| n.to_string())
        .collect();
    in_rust.sort();
    assert_eq!(in_shader, in_rust);
}

/// A named `const` of the composed shaders and its value, as naga evaluated it.
fn shader_constants() -> std::collections::BTreeMap<String, f64> {
    use naga::{Expression, Literal};
    let mut out = std::collections::BTreeMap::new();
    for name in ENTRY_SHADERS {
        let module = parse_and_validate(name);
        for (_, constant) in module.constants.iter() {
            let Some(cname) = constant.name.clone() else { continue };
            let value = match module.global_expressions[constant.init] {
                Expression::Literal(Literal::U32(v)) => v as f64,
                Expression::Literal(Literal::I32(v)) => v as f64,
                Expression::Literal(Literal::F32(v)) => v as f64,
                Expression::Literal(Literal::AbstractInt(v)) => v as f64,
                Expression::Literal(Literal::AbstractFloat(v)) => v,
                _ => continue, // composite constants (vectors) are not mirrored
            };
            // Each file is composed into several entry shaders: one value everywhere.
            if let Some(previous) = out.insert(cname.clone(), value) {
                assert_eq!(previous, value, "{cname} differs between shaders");
            }
        }
    }
    out
}

/// The values Rust and WGSL both hold, by their shader name.
fn mirrored_values() -> Vec<(&'static str, f64)> {
    use engine::render::uniforms as u;
    use engine::settings as s;
    vec![
        ("LIGHT_DIRECTIONAL", u::LIGHT_DIRECTIONAL as f64),
        ("LIGHT_POINT", u::LIGHT_POINT as f64),
        ("LIGHT_SPOT", u::LIGHT_SPOT as f64),
        ("NO_SHADOW_MAP", u::NO_SHADOW_MAP as f64),
        ("MAX_LIGHTS", u::MAX_LIGHTS as f64),
        ("MAX_DRAW_PROBES", u::MAX_DRAW_PROBES as f64),
        ("MAX_PROBES", u::MAX_PROBES as f64),
        ("MAX_SHADOW_MAPS", u::MAX_SHADOW_MAPS as f64),
        ("POINT_SHADOW_LAYERS", u::POINT_SHADOW_LAYERS as f64),
        ("MAX_PLANAR_VIEWS", u::MAX_PLANAR_VIEWS as f64),
        ("DEBUG_VIEW_NONE", s::DEBUG_VIEW_NONE as f64),
        ("DEBUG_VIEW_LC_VISIBILITY", s::DEBUG_VIEW_LC_VISIBILITY as f64),
        ("DEBUG_VIEW_REFLECTION", s::DEBUG_VIEW_REFLECTION as f64),
        ("DEBUG_VIEW_PROXY_ERROR", s::DEBUG_VIEW_PROXY_ERROR as f64),
        ("TONE_CURVE_ACES", u::TONE_CURVE_ACES as f64),
        ("TONE_CURVE_REINHARD", u::TONE_CURVE_REINHARD as f64),
        ("TONE_CURVE_CLAMP", u::TONE_CURVE_CLAMP as f64),
    ]
}

/// Each mirrored value that the shaders hold differently, or not at all.
fn mismatches(shader: &std::collections::BTreeMap<String, f64>, rust: &[(&str, f64)]) -> Vec<String> {
    rust.iter()
        .filter_map(|(name, value)| match shader.get(*name) {
            Some(v) if v == value => None,
            Some(v) => Some(format!("{name}: Rust {value}, WGSL {v}")),
            None => Some(format!("{name}: Rust {value}, not a const of any shader")),
        })
        .collect()
}

/// Values mirrored between Rust and WGSL (light kinds, limits, the no-map sentinel, the
/// debug views, the tone curves) agree with naga's module constants; a changed value
/// on either side fails here instead of shading wrongly.
#[test]
fn values_mirrored_in_rust_and_wgsl_agree() {
    let shader = shader_constants();
    let rust = mirrored_values();
    assert_eq!(mismatches(&shader, &rust), Vec::<String>::new());
    // Every prefix family is mirrored whole: a new LIGHT_* or TONE_CURVE_* in WGSL
    // without its Rust twin fails too.
    for prefix in ["LIGHT_", "DEBUG_VIEW_", "TONE_CURVE_", "MAX_"] {
        for name in shader.keys().filter(|n| n.starts_with(prefix)) {
            assert!(
                rust.iter().any(|(r, _)| r == name),
                "{name} is a shader constant with no Rust twin in mirrored_values()"
            );
        }
    }
    // The comparison catches a wrong value and a missing constant.
    let mut wrong = rust.clone();
    wrong[0].1 += 1.0;
    wrong.push(("NO_SUCH_CONSTANT", 1.0));
    assert_eq!(mismatches(&shader, &wrong).len(), 2);
}
