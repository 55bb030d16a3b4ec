//! glTF import on the shared Khronos samples and on small files built here that exercise
//! index types, strips, sparse accessors, missing normals, lights, skins, and a corpus of
//! malformed files that must give errors (never panics).

use base64::Engine as _;
use engine::assets::gltf_import::{load_gltf, load_gltf_from_slice, spawn_gltf};
use engine::assets::{Assets, Filter, Wrap};
use engine::components::*;
use engine::glam::Vec3;
use engine::hecs::World;
use engine::systems::propagate_transforms;
use serde_json::{json, Value};
use std::path::Path;

fn sample(name: &str) -> std::path::PathBuf {
    scene_tests::repo_root().join("tests/data/gltf").join(name)
}

#[test]
fn box_sample_loads_with_its_hierarchy() {
    let mut assets = Assets::default();
    let scene = load_gltf(&sample("Box.gltf"), &mut assets).unwrap();
    let s = &scene.stats;
    assert_eq!(
        (s.nodes, s.meshes, s.primitives, s.triangles, s.materials, s.textures),
        (2, 1, 1, 12, 1, 0)
    );
    // The root's matrix turns the file's Z-up into Y-up: local +Y becomes world -Z.
    let mut world = World::new();
    let root = world.spawn((Transform::IDENTITY,));
    spawn_gltf(&mut world, &assets, &scene, root, Mobility::Static);
    propagate_transforms(&mut world);
    let mut q = world.query::<(&MeshHandle, &Material, &GlobalTransform)>();
    let (_, material, global) = q.iter().next().expect("one primitive entity");
    let y = global.0.transform_vector3(Vec3::Y);
    assert!((y - Vec3::NEG_Z).length() < 1e-5, "{y:?}");
    assert_eq!(material.base_color[0], 0.8);
    // metallicFactor is absent: the glTF default, 1.
    assert_eq!(material.metallic, 1.0);
}

#[test]
fn box_textured_sample_has_its_texture_and_sampler() {
    let mut assets = Assets::default();
    let scene = load_gltf(&sample("BoxTextured.gltf"), &mut assets).unwrap();
    assert_eq!((scene.stats.nodes, scene.stats.textures, scene.stats.images), (3, 1, 1));
    let (mesh, material) = &scene
        .nodes
        .iter()
        .find(|n| !n.primitives.is_empty())
        .unwrap()
        .primitives[0];
    let tex = assets.texture(material.base_color_texture.expect("base colour texture"));
    assert_eq!((tex.width, tex.height), (211, 211));
    assert!(tex.srgb);
    assert_eq!((tex.sampler.wrap_u, tex.sampler.wrap_v), (Wrap::Repeat, Wrap::Repeat));
    assert_eq!(
        (tex.sampler.mag, tex.sampler.min, tex.sampler.mipmap),
        (Filter::Linear, Filter::Nearest, Some(Filter::Linear))
    );
    let max_u = assets.mesh(*mesh).vertices.iter().map(|v| v.uv[0]).fold(0.0, f32::max);
    assert!(max_u > 5.9, "TEXCOORD_0 reaches 6 (needs REPEAT): {max_u}");
}

// ---- files built here -------------------------------------------------------------

/// A one-buffer glTF: `bytes` become a base64 data URI; the caller supplies views,
/// accessors and meshes.
fn doc(bytes: &[u8], extra: Value) -> Vec<u8> {
    let uri = format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(bytes)
    );
    let mut root = json!({
        "asset": {"version": "2.0"},
        "buffers": [{"byteLength": bytes.len(), "uri": uri}],
        "scenes": [{"nodes": [0]}],
        "scene": 0,
        "nodes": [{"mesh": 0}],
    });
    for (k, v) in extra.as_object().unwrap() {
        root[k] = v.clone();
    }
    serde_json::to_vec(&root).unwrap()
}

fn f32_bytes(values: &[f32]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_le_bytes()).collect()
}

/// A unit quad in XY: four corners, counter-clockwise seen from +Z.
const QUAD: [f32; 12] = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.0];

fn load(bytes: &[u8]) -> engine::Result<(Assets, engine::assets::gltf_import::GltfScene)> {
    let mut assets = Assets::default();
    let scene = load_gltf_from_slice(Path::new("built.gltf"), bytes, &mut assets)?;
    Ok((assets, scene))
}

fn position_accessor(view: usize, count: usize) -> Value {
    json!({"bufferView": view, "componentType": 5126, "count": count, "type": "VEC3",
           "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 0.0]})
}

fn indexed_quad(component_type: u32, index_bytes: Vec<u8>) -> Vec<u8> {
    let mut bytes = f32_bytes(&QUAD);
    let index_offset = bytes.len();
    bytes.extend_from_slice(&index_bytes);
    while !bytes.len().is_multiple_of(4) {
        bytes.push(0);
    }
    doc(
        &bytes,
        json!({
            "bufferViews": [
                {"buffer": 0, "byteOffset": 0, "byteLength": 48},
                {"buffer": 0, "byteOffset": index_offset, "byteLength": index_bytes.len()},
            ],
            "accessors": [position_accessor(0, 4), {"bufferView": 1, "componentType": component_type, "count": 6, "type": "SCALAR"}],
            "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        }),
    )
}

const QUAD_INDICES: [u32; 6] = [0, 1, 2, 0, 2, 3];

#[test]
fn every_index_type_loads() {
    let cases = [
        (5121, QUAD_INDICES.iter().map(|&i| i as u8).collect::<Vec<u8>>()),
        (
            5123,
            QUAD_INDICES.iter().flat_map(|&i| (i as u16).to_le_bytes()).collect(),
        ),
        (5125, QUAD_INDICES.iter().flat_map(|&i| i.to_le_bytes()).collect()),
    ];
    for (component_type, index_bytes) in cases {
        let (assets, scene) = load(&indexed_quad(component_type, index_bytes)).unwrap();
        assert_eq!(scene.stats.triangles, 2, "component type {component_type}");
        let mesh = assets.mesh(scene.nodes[0].primitives[0].0);
        // No NORMAL in the file: flat normals, one vertex per corner, facing +Z.
        assert_eq!(mesh.vertices.len(), 6);
        assert!(mesh.vertices.iter().all(|v| v.normal == [0.0, 0.0, 1.0]));
        // The default material applies when a primitive names none.
        assert_eq!(scene.nodes[0].primitives[0].1, Material::default());
    }
}

#[test]
fn non_indexed_and_strip_primitives_load_with_consistent_winding() {
    // Non-indexed list: two triangles from six corners.
    let list: Vec<f32> = [0, 1, 2, 0, 2, 3]
        .iter()
        .flat_map(|&i| QUAD[i * 3..i * 3 + 3].to_vec())
        .collect();
    let list_doc = doc(
        &f32_bytes(&list),
        json!({
            "bufferViews": [{"buffer": 0, "byteLength": 72}],
            "accessors": [position_accessor(0, 6)],
            "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        }),
    );
    let (_, scene) = load(&list_doc).unwrap();
    assert_eq!(scene.stats.triangles, 2);

    // Strip 0,1,3,2 covers the same quad; both triangles must face +Z.
    let strip: Vec<f32> = [0, 1, 3, 2]
        .iter()
        .flat_map(|&i| QUAD[i * 3..i * 3 + 3].to_vec())
        .collect();
    let strip_doc = doc(
        &f32_bytes(&strip),
        json!({
            "bufferViews": [{"buffer": 0, "byteLength": 48}],
            "accessors": [position_accessor(0, 4)],
            "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "mode": 5}]}],
        }),
    );
    let (assets, scene) = load(&strip_doc).unwrap();
    assert_eq!(scene.stats.triangles, 2);
    let mesh = assets.mesh(scene.nodes[0].primitives[0].0);
    for tri in mesh.world_triangles(&engine::glam::Mat4::IDENTITY) {
        let n = (tri[1] - tri[0]).cross(tri[2] - tri[0]);
        assert!(n.z > 0.0, "strip triangle flipped: {tri:?}");
    }
}

#[test]
fn sparse_accessors_substitute_their_values() {
    // Base positions: the quad. Sparse: vertex 2 moves to (2, 2, 0).
    let mut bytes = f32_bytes(&QUAD);
    bytes.extend_from_slice(&2u32.to_le_bytes()); // sparse index (offset 48)
    bytes.extend_from_slice(&f32_bytes(&[2.0, 2.0, 0.0])); // sparse value (offset 52)
    let sparse = |view: Option<usize>| {
        let mut a = json!({"componentType": 5126, "count": 4, "type": "VEC3", "min": [0.0, 0.0, 0.0], "max": [2.0, 2.0, 0.0],
            "sparse": {"count": 1, "indices": {"bufferView": 1, "componentType": 5125}, "values": {"bufferView": 2}}});
        if let Some(v) = view {
            a["bufferView"] = json!(v);
        }
        a
    };
    for base_view in [Some(0), None] {
        let d = doc(
            &bytes,
            json!({
                "bufferViews": [
                    {"buffer": 0, "byteOffset": 0, "byteLength": 48},
                    {"buffer": 0, "byteOffset": 48, "byteLength": 4},
                    {"buffer": 0, "byteOffset": 52, "byteLength": 12},
                ],
                "accessors": [sparse(base_view)],
                "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "mode": 6}]}],
            }),
        );
        let (assets, scene) = load(&d).unwrap();
        let mesh = assets.mesh(scene.nodes[0].primitives[0].0);
        // Fan of 4 vertices: 2 triangles, flat-shaded so corners are expanded.
        assert_eq!(mesh.triangle_count(), 2);
        let has_moved = mesh.vertices.iter().any(|v| v.position == [2.0, 2.0, 0.0]);
        assert!(has_moved, "sparse value not applied (base view {base_view:?})");
        if base_view.is_none() {
            // Without a base view the other elements are zero.
            assert!(mesh
                .vertices
                .iter()
                .all(|v| v.position == [2.0, 2.0, 0.0] || v.position == [0.0; 3]));
        }
    }
}

#[test]
fn punctual_lights_skins_and_animations() {
    let mut bytes = f32_bytes(&QUAD);
    bytes.extend_from_slice(&f32_bytes(&[0.0, 1.0]));
    let d = doc(
        &bytes,
        json!({
            "extensionsUsed": ["KHR_lights_punctual"],
            "extensions": {"KHR_lights_punctual": {"lights": [{"type": "spot", "color": [1.0, 0.5, 0.25], "intensity": 40.0,
                "range": 9.0, "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.5}}]}},
            "nodes": [{"mesh": 0, "skin": 0, "children": [1]}, {"extensions": {"KHR_lights_punctual": {"light": 0}}, "translation": [0.0, 3.0, 0.0]}],
            "skins": [{"joints": [1]}],
            "bufferViews": [{"buffer": 0, "byteLength": 48}, {"buffer": 0, "byteOffset": 48, "byteLength": 8}],
            "accessors": [position_accessor(0, 4), {"bufferView": 1, "componentType": 5126, "count": 2, "type": "SCALAR", "min": [0.0], "max": [1.0]}],
            "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "mode": 6}]}],
            "animations": [{"channels": [{"sampler": 0, "target": {"node": 1, "path": "translation"}}],
                            "samplers": [{"input": 1, "output": 1, "interpolation": "LINEAR"}]}],
        }),
    );
    // The animation's output accessor has the wrong type for translation; the importer
    // ignores animations entirely (rest pose), so the file still loads.
    let (_, scene) = match load(&d) {
        Ok(s) => s,
        Err(e) => panic!("{e}"),
    };
    assert_eq!(scene.stats.animations, 1);
    assert_eq!(scene.stats.skins, 1);
    assert_eq!(scene.stats.triangles, 2, "the rest-pose mesh is loaded");
    assert_eq!(scene.stats.lights, 1);
    let light = scene.nodes[1].light.expect("light on node 1");
    match light.kind {
        LightKind::Spot {
            range,
            inner_deg,
            outer_deg,
        } => {
            assert_eq!(range, 9.0);
            assert!((inner_deg - 0.2f32.to_degrees()).abs() < 1e-4 && (outer_deg - 0.5f32.to_degrees()).abs() < 1e-4);
        }
        other => panic!("expected a spot light, got {other:?}"),
    }
    assert_eq!(light.color, [1.0, 0.5, 0.25]);
}

#[test]
fn vertex_colours_load_normalised() {
    let mut bytes = f32_bytes(&QUAD);
    bytes.extend_from_slice(&[255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 255, 255, 255, 0]);
    let d = doc(
        &bytes,
        json!({
            "bufferViews": [{"buffer": 0, "byteLength": 48}, {"buffer": 0, "byteOffset": 48, "byteLength": 16}],
            "accessors": [position_accessor(0, 4), {"bufferView": 1, "componentType": 5121, "normalized": true, "count": 4, "type": "VEC4"}],
            "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "COLOR_0": 1}, "mode": 6}]}],
        }),
    );
    let (assets, scene) = load(&d).unwrap();
    let mesh = assets.mesh(scene.nodes[0].primitives[0].0);
    let colors: Vec<[f32; 4]> = mesh.vertices.iter().map(|v| v.color).collect();
    for expected in [
        [1.0, 0.0, 0.0, 1.0],
        [0.0, 1.0, 0.0, 1.0],
        [0.0, 0.0, 1.0, 1.0],
        [1.0, 1.0, 1.0, 0.0],
    ] {
        assert!(colors.contains(&expected), "{expected:?} not in {colors:?}");
    }
}

#[test]
fn a_missing_image_gets_the_fallback_texture() {
    let d = doc(
        &f32_bytes(&QUAD),
        json!({
            "bufferViews": [{"buffer": 0, "byteLength": 48}],
            "accessors": [position_accessor(0, 4)],
            "images": [{"uri": "does-not-exist.png"}],
            "textures": [{"source": 0}],
            "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}],
            "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "material": 0, "mode": 6}]}],
        }),
    );
    let (assets, scene) = load(&d).unwrap();
    let tex = assets.texture(scene.nodes[0].primitives[0].1.base_color_texture.unwrap());
    assert_eq!((tex.width, tex.height), (8, 8));
    assert_eq!(&tex.rgba8[..4], &[255, 0, 255, 255], "magenta/black checker");
}

/// Each malformed file must give an error whose text names the problem.
#[test]
fn malformed_files_are_errors_not_panics() {
    let good_views = json!([{"buffer": 0, "byteLength": 48}]);
    let mesh = json!([{"primitives": [{"attributes": {"POSITION": 0}}]}]);
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        ("truncated JSON", b"{\"asset\": {\"version\": \"2.0\"".to_vec(), ""),
        ("not JSON", b"\x00\x01garbage".to_vec(), ""),
        (
            "accessor past its view",
            doc(&f32_bytes(&QUAD), json!({"bufferViews": good_views, "accessors": [position_accessor(0, 5)], "meshes": mesh})),
            "/accessors/0: 5 elements",
        ),
        (
            "view past its buffer",
            doc(
                &f32_bytes(&QUAD),
                json!({"bufferViews": [{"buffer": 0, "byteOffset": 16, "byteLength": 48}], "accessors": [position_accessor(0, 4)], "meshes": mesh}),
            ),
            "/bufferViews/0/byteLength",
        ),
        (
            "stride smaller than the element",
            doc(
                &f32_bytes(&QUAD),
                json!({"bufferViews": [{"buffer": 0, "byteLength": 48, "byteStride": 4}], "accessors": [position_accessor(0, 4)], "meshes": mesh}),
            ),
            "[ACCESSOR_SMALL_BYTESTRIDE]",
        ),
        ("index out of range", indexed_quad(5121, vec![0, 1, 2, 0, 2, 9]), "/meshes/0/primitives/0/indices: primitive mesh0#0: index 9 is out of range (4 vertices) [ACCESSOR_INDEX_OOB]"),
        (
            // gltf-json's own validator indexes this without a check and panics.
            "attribute accessor out of range",
            serde_json::to_vec(&json!({"asset": {"version": "2.0"}, "meshes": [{"primitives": [{"attributes": {"POSITION": 7}}]}]})).unwrap(),
            "/meshes/0/primitives/0/attributes/POSITION: accessor 7 does not exist",
        ),
        (
            "missing external buffer",
            serde_json::to_vec(&json!({"asset": {"version": "2.0"}, "buffers": [{"byteLength": 48, "uri": "nowhere.bin"}]})).unwrap(),
            "/buffers/0/uri",
        ),
        (
            "bad base64",
            serde_json::to_vec(&json!({"asset": {"version": "2.0"}, "buffers": [{"byteLength": 48, "uri": "data:application/octet-stream;base64,@@@@"}]}))
                .unwrap(),
            "/buffers/0/uri: data URI: bad base64",
        ),
        (
            "unsupported required extension",
            doc(
                &f32_bytes(&QUAD),
                json!({"extensionsUsed": ["KHR_draco_mesh_compression"], "extensionsRequired": ["KHR_draco_mesh_compression"],
                    "bufferViews": good_views, "accessors": [position_accessor(0, 4)], "meshes": mesh}),
            ),
            "/extensionsRequired/0: requires extension `KHR_draco_mesh_compression`",
        ),
        (
            "node cycle",
            doc(
                &f32_bytes(&QUAD),
                json!({"nodes": [{"children": [1]}, {"children": [0], "mesh": 0}], "bufferViews": good_views,
                    "accessors": [position_accessor(0, 4)], "meshes": mesh}),
            ),
            "/nodes/0: node is part of a node loop [NODE_LOOP]",
        ),
        (
            "non-finite position",
            doc(
                &f32_bytes(&[0.0, 0.0, 0.0, f32::NAN, 0.0, 0.0, 1.0, 1.0, 0.0]),
                json!({"bufferViews": [{"buffer": 0, "byteLength": 36}], "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 0.0]}], "meshes": mesh}),
            ),
            "/accessors/0: primitive mesh0#0: non-finite vertex position [ACCESSOR_INVALID_FLOAT]",
        ),
    ];
    for (what, bytes, needle) in cases {
        match load(&bytes) {
            Ok(_) => panic!("{what}: loaded without error"),
            Err(e) => {
                let msg = e.to_string();
                eprintln!("{what}: {msg}");
                assert!(
                    msg.contains("built.gltf"),
                    "{what}: error does not name the file: {msg}"
                );
                assert!(
                    msg.contains(needle),
                    "{what}: error `{msg}` does not mention `{needle}`"
                );
            }
        }
    }
}

/// Zero-length and NaN normals would shade as NaN (black or garbage): they are replaced
/// by the faces' normal (+Z for the quad), the good ones are kept.
#[test]
fn degenerate_normals_are_replaced_by_face_normals() {
    let mut bytes = f32_bytes(&QUAD);
    bytes.extend(f32_bytes(&[
        0.0,
        0.0,
        0.0,
        f32::NAN,
        0.0,
        1.0,
        0.0,
        0.0,
        1.0,
        0.0,
        0.6,
        0.8,
    ]));
    let gltf = doc(
        &bytes,
        json!({
            "bufferViews": [{"buffer": 0, "byteLength": 48}, {"buffer": 0, "byteOffset": 48, "byteLength": 48}],
            "accessors": [position_accessor(0, 4), {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"}],
            "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}}]}],
        }),
    );
    let (assets, _) = load(&gltf).unwrap();
    let normals: Vec<[f32; 3]> = assets.meshes[0].vertices.iter().map(|v| v.normal).collect();
    assert_eq!(normals.len(), 4);
    assert_eq!(normals[0], [0.0, 0.0, 1.0]);
    assert_eq!(normals[1], [0.0, 0.0, 1.0]);
    assert_eq!(normals[2], [0.0, 0.0, 1.0]);
    assert_eq!(normals[3], [0.0, 0.6, 0.8]);
}

/// Each file of `tests/data/gltf/invalid/` (see its README) gives its finding: the code,
/// at the object's JSON pointer, with the severity the engine's code table gives it; a
/// file with only warnings loads. Checked without the validator, which
/// `tests/gltf_validator.rs` adds as the oracle.
#[test]
fn each_malformed_case_reports_its_code_at_its_pointer() {
    use engine::assets::gltf_check::Severity::{self, Error, Warning};
    use engine::assets::gltf_import::import_gltf;
    let cases: &[(&str, &str, &str, Severity)] = &[
        (
            "buffer_data_uri_wrong_mime_type",
            "BUFFER_DATA_URI_MIME_TYPE_INVALID",
            "/buffers/1/uri",
            Error,
        ),
        ("buffer_missing_file", "IO_ERROR", "/buffers/1/uri", Error),
        (
            "buffer_shorter_than_byte_length",
            "BUFFER_BYTE_LENGTH_MISMATCH",
            "/buffers/0",
            Error,
        ),
        ("buffer_uri_bad_host", "INVALID_URI", "/buffers/1/uri", Error),
        (
            "buffer_view_past_its_buffer",
            "BUFFER_VIEW_TOO_LONG",
            "/bufferViews/1/byteLength",
            Error,
        ),
        (
            "byte_stride_not_multiple_of_4",
            "VALUE_MULTIPLE_OF",
            "/bufferViews/0/byteStride",
            Error,
        ),
        (
            "byte_stride_out_of_range",
            "VALUE_NOT_IN_RANGE",
            "/bufferViews/1/byteStride",
            Error,
        ),
        (
            "byte_stride_over_byte_length",
            "BUFFER_VIEW_TOO_BIG_BYTE_STRIDE",
            "/bufferViews/1/byteStride",
            Error,
        ),
        ("image_file_missing", "IO_ERROR", "/images/0/uri", Warning),
        ("no_scene", "NO_SCENE", "", Warning),
        ("node_loop_unreached", "NODE_LOOP", "/nodes/2", Error),
        ("node_loop_without_scene", "NODE_LOOP", "/nodes/1", Error),
        (
            "node_with_two_parents",
            "NODE_PARENT_OVERRIDE",
            "/nodes/1/children/0",
            Error,
        ),
        (
            "required_extension_unsupported",
            "UNSUPPORTED_EXTENSION_REQUIRED",
            "/extensionsRequired/0",
            Error,
        ),
        ("rotation_non_unit", "ROTATION_NON_UNIT", "/nodes/0/rotation", Warning),
        (
            "scene_lists_a_child_node",
            "SCENE_NON_ROOT_NODE",
            "/scenes/1/nodes/0",
            Error,
        ),
        (
            "scene_unresolved_node",
            "UNRESOLVED_REFERENCE",
            "/scenes/1/nodes/0",
            Error,
        ),
        (
            "texture_unresolved_image_and_sampler",
            "UNRESOLVED_REFERENCE",
            "/textures/0/source",
            Error,
        ),
        (
            "unused_accessor_past_its_view",
            "ACCESSOR_TOO_LONG",
            "/accessors/1",
            Error,
        ),
        (
            "unused_buffer_data_uri_without_comma",
            "INVALID_URI",
            "/buffers/1/uri",
            Error,
        ),
        (
            "unused_buffer_malformed_data_uri",
            "INVALID_URI",
            "/buffers/1/uri",
            Error,
        ),
        (
            "unused_material_unresolved_texture",
            "UNRESOLVED_REFERENCE",
            "/materials/0/pbrMetallicRoughness/baseColorTexture/index",
            Error,
        ),
    ];
    let dir = scene_tests::repo_root().join("tests/data/gltf/invalid");
    let on_disk = std::fs::read_dir(&dir)
        .unwrap()
        .filter(|e| e.as_ref().unwrap().path().extension().is_some_and(|x| x == "gltf"))
        .count();
    // Every case but the valid one and the one within tolerance is listed.
    assert_eq!(
        on_disk,
        cases.len() + 2,
        "a file of {} has no expectation here",
        dir.display()
    );
    for &(file, code, pointer, severity) in cases {
        let path = dir.join(format!("{file}.gltf"));
        let mut assets = Assets::default();
        let import = import_gltf(&path, &std::fs::read(&path).unwrap(), &mut assets);
        let found = import
            .findings
            .0
            .iter()
            .find(|f| f.code == code && f.pointer == pointer);
        let Some(found) = found else {
            panic!("{file}: no {code} at `{pointer}`; found {:?}", import.findings.0)
        };
        assert_eq!(found.severity, severity, "{file}: {found}");
        assert_eq!(import.scene.is_some(), !import.findings.has_errors(), "{file}");
        if severity == Warning {
            assert!(import.scene.is_some(), "{file}: a warning alone must not stop the load");
        }
    }
    for file in ["valid_quad", "rotation_nearly_unit"] {
        let path = dir.join(format!("{file}.gltf"));
        let mut assets = Assets::default();
        let import = import_gltf(&path, &std::fs::read(&path).unwrap(), &mut assets);
        assert!(import.findings.0.is_empty(), "{file}: {:?}", import.findings.0);
        assert_eq!(import.scene.expect(file).stats.triangles, 2);
    }
}

/// A file without `scene` or `scenes` imports every root node (here a loop-free
/// forest of two roots), and says so.
#[test]
fn a_file_without_scenes_imports_every_root() {
    let d = doc(
        &f32_bytes(&QUAD),
        json!({
            "bufferViews": [{"buffer": 0, "byteLength": 48}],
            "accessors": [position_accessor(0, 4)],
            "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "mode": 6}]}],
            "nodes": [{"mesh": 0, "children": [2]}, {"mesh": 0}, {"mesh": 0}],
        }),
    );
    let mut root = serde_json::from_slice::<Value>(&d).unwrap();
    root.as_object_mut().unwrap().remove("scenes");
    root.as_object_mut().unwrap().remove("scene");
    let mut assets = Assets::default();
    let import = engine::assets::gltf_import::import_gltf(
        Path::new("built.gltf"),
        &serde_json::to_vec(&root).unwrap(),
        &mut assets,
    );
    let scene = import.scene.expect("loads");
    assert_eq!(scene.nodes.len(), 3, "roots 0 and 1, and 0's child");
    assert_eq!(scene.nodes.iter().filter(|n| n.parent.is_none()).count(), 2);
    assert!(
        import.findings.0.iter().any(|f| f.code == "NO_SCENE"),
        "{:?}",
        import.findings.0
    );
}
