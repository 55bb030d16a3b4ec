//! Scene files: the shipped scenes load with the right counts; errors name the file,
//! line and column (syntax) or the entity (meaning); settings overrides parse strictly.

use engine::components::*;
use engine::glam::Vec3;
use engine::scene::{parse_scene, Scene};
use engine::settings::{RenderSettings, Tonemap};
use scene_tests::fixture;
use std::path::{Path, PathBuf};

fn summary(scene: &Scene) -> std::collections::HashMap<&'static str, usize> {
    scene.summary().into_iter().collect()
}

#[test]
fn default_scene_loads() {
    let scene = Scene::load(&engine::scene::default_scene_path()).unwrap();
    let s = summary(&scene);
    assert_eq!(s["lights"], 2);
    assert_eq!(s["cameras"], 2);
    assert_eq!(s["dynamic"], 1);
    assert_eq!(s["textures"], 3);
    assert!(s["triangles"] > 1000);
    assert!(scene.camera(Some("main")).is_some() && scene.camera(Some("top")).is_some());
}

#[test]
fn gltf_instances_with_hierarchy_and_overrides() {
    let scene = Scene::load(&fixture("tests/scenes/gltf_instance.ron")).unwrap();
    let s = summary(&scene);
    assert_eq!(s["primitives"], 2);
    assert_eq!(s["triangles"], 24);
    assert_eq!(s["meshes"], 1, "the file is loaded once and instanced twice");
    assert_eq!(s["textures"], 1);
    // Both instances' primitives: the override changed roughness only, texture kept.
    let mut materials: Vec<(Material, Mobility, Vec3)> = scene
        .world
        .query::<(&Material, &Mobility, &GlobalTransform)>()
        .iter()
        .map(|(m, mob, g)| (m.clone(), *mob, g.translation()))
        .collect();
    materials.sort_by(|a, b| a.0.roughness.total_cmp(&b.0.roughness));
    let (overridden, dynamic, position) = &materials[0];
    assert_eq!(overridden.roughness, 0.25);
    assert!(overridden.base_color_texture.is_some());
    assert_eq!(*dynamic, Mobility::Dynamic);
    // box2 sits 2 m along the pivot's local +X; the pivot is yawed 90°, so that is -Z.
    assert!((*position - Vec3::new(0.0, 1.0, -2.0)).length() < 1e-5, "{position:?}");
    assert_eq!(materials[1].0.roughness, 1.0, "glTF roughness default");
}

fn write_scene(name: &str, text: &str) -> PathBuf {
    let dir = scene_tests::repo_root().join("target/test-scenes");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn load_err(name: &str, text: &str) -> String {
    let path = write_scene(name, text);
    match Scene::load(&path) {
        Ok(_) => panic!("{name} loaded without error"),
        Err(e) => {
            let msg = e.to_string();
            eprintln!("{name}: {msg}");
            assert!(msg.contains(name), "error does not name the file: {msg}");
            msg
        }
    }
}

#[test]
fn syntax_errors_report_line_and_column() {
    let msg = load_err(
        "syntax.ron",
        "(\n    entities: [\n        (name: \"a\",, ),\n    ],\n)\n",
    );
    assert!(msg.contains("syntax.ron:3:"), "{msg}");
}

#[test]
fn unknown_fields_and_wrong_types_are_errors() {
    let msg = load_err(
        "unknown.ron",
        "(\n  entities: [\n    (name: \"a\", colour: (1, 0, 0)),\n  ],\n)\n",
    );
    assert!(msg.contains("unknown.ron:3:") && msg.contains("colour"), "{msg}");
    let msg = load_err("wrongtype.ron", "(\n  settings: (exposure: \"bright\"),\n)\n");
    assert!(msg.contains("wrongtype.ron:2:"), "{msg}");
    let msg = load_err("unknownsetting.ron", "(\n  settings: (exposur: 1.0),\n)\n");
    assert!(msg.contains("exposur"), "{msg}");
}

#[test]
fn meaning_errors_name_the_entity() {
    let msg = load_err(
        "parent.ron",
        "(entities: [(name: \"child\", parent: Some(\"nobody\"))])",
    );
    assert!(msg.contains("child") && msg.contains("nobody"), "{msg}");
    let msg = load_err("dup.ron", "(entities: [(name: \"a\"), (name: \"a\")])");
    assert!(msg.contains("`a`") && msg.contains("twice"), "{msg}");
    let msg = load_err(
        "gltf.ron",
        "(entities: [(name: \"m\", mesh: Some(Gltf(\"missing.gltf\")))])",
    );
    assert!(msg.contains("`m`") && msg.contains("missing.gltf"), "{msg}");
    let msg = load_err(
        "nan.ron",
        "(entities: [(name: \"n\", transform: (translation: (NaN, 0.0, 0.0)))])",
    );
    assert!(msg.contains("`n`") && msg.contains("not finite"), "{msg}");
    let msg = load_err(
        "scale.ron",
        "(entities: [(name: \"z\", transform: (scale: (1.0, 0.0, 1.0)))])",
    );
    assert!(msg.contains("`z`") && msg.contains("zero"), "{msg}");
    let msg = load_err("spot.ron", "(entities: [(name: \"s\", light: Some((kind: Spot(range: 5.0, inner_deg: 40.0, outer_deg: 30.0), intensity: 1.0)))])");
    assert!(msg.contains("`s`") && msg.contains("inner_deg"), "{msg}");
    let msg = load_err(
        "rough.ron",
        "(entities: [(name: \"r\", mesh: Some(Primitive(Cube)), material: Some((roughness: Some(2.0))))])",
    );
    assert!(msg.contains("`r`") && msg.contains("roughness"), "{msg}");
    let msg = load_err("camera.ron", "(entities: [(name: \"c\", camera: Some((near: 0.0)))])");
    assert!(msg.contains("`c`") && msg.contains("near"), "{msg}");
}

#[test]
fn lights_say_whether_lc_shadows_apply() {
    let text = "(entities: [
        (name: \"sun\", light: Some((kind: Directional, intensity: 2.0, softness: 0.5))),
        (name: \"lamp\", light: Some((kind: Point(range: 5.0), intensity: 9.0, lc_shadows: false))),
    ])";
    let scene = Scene::from_file(
        Path::new("inline.ron"),
        &parse_scene(Path::new("inline.ron"), text).unwrap(),
    )
    .unwrap();
    let lights: Vec<(String, Light)> = scene
        .world
        .query::<(&Name, &Light)>()
        .iter()
        .map(|(n, l)| (n.0.clone(), *l))
        .collect();
    let get = |name: &str| lights.iter().find(|(n, _)| n == name).unwrap().1;
    assert!(get("sun").lc_shadows && get("sun").softness == 0.5);
    assert!(!get("lamp").lc_shadows);
}

#[test]
fn a_missing_texture_falls_back_with_a_warning() {
    let path = write_scene(
        "texture.ron",
        "(entities: [(name: \"t\", mesh: Some(Primitive(Plane)), material: Some((base_color_texture: Some(\"nope.png\"))))])",
    );
    let scene = Scene::load(&path).unwrap();
    assert_eq!(scene.assets.textures.len(), 1);
    assert_eq!(&scene.assets.textures[0].rgba8[..4], &[255, 0, 255, 255]);
}

#[test]
fn hierarchy_resolves_parent_times_local() {
    let text = "(entities: [
        (name: \"root\", transform: (translation: (1.0, 0.0, 0.0), scale: (2.0, 2.0, 2.0))),
        (name: \"mid\", parent: Some(\"root\"), transform: (translation: (0.0, 1.0, 0.0), rotation_deg: (0.0, 0.0, 90.0))),
        (name: \"leaf\", parent: Some(\"mid\"), transform: (translation: (1.0, 0.0, 0.0))),
    ])";
    let file = parse_scene(Path::new("inline.ron"), text).unwrap();
    let scene = Scene::from_file(Path::new("inline.ron"), &file).unwrap();
    let leaf = scene
        .world
        .query::<(&Name, &GlobalTransform)>()
        .iter()
        .find(|(n, _)| n.0 == "leaf")
        .map(|(_, g)| g.translation())
        .unwrap();
    // leaf: mid's local +X is rotated 90° about Z to +Y; root scales by 2 and shifts x by 1.
    assert!((leaf - Vec3::new(1.0, 4.0, 0.0)).length() < 1e-5, "{leaf:?}");
}

#[test]
fn settings_overrides() {
    let mut s = RenderSettings::default();
    s.apply_overrides(&[
        "exposure=2.5",
        "tonemap=clamp",
        "ambient.sky=0.1,0.2,0.3",
        "profiling=on",
    ])
    .unwrap();
    assert_eq!(s.exposure, 2.5);
    assert_eq!(s.tonemap, Tonemap::Clamp);
    assert_eq!(s.ambient.sky, [0.1, 0.2, 0.3]);
    assert!(s.profiling);
    for bad in [
        "exposure=-1",
        "exposure=abc",
        "tonemap=filmic",
        "ambient.sky=1,2",
        "nosuch=1",
        "exposure",
    ] {
        let err = s.apply_overrides(&[bad]).unwrap_err().to_string();
        eprintln!("{bad}: {err}");
        assert!(err.starts_with("setting `"), "{bad}: {err}");
    }
    s.apply_overrides(&[
        "shadows.mode=shadowmap",
        "shadows.pcf=5",
        "shadows.map_size=2048",
        "shadows.lc=off",
        "lc.correction=false",
    ])
    .unwrap();
    assert_eq!(s.shadows.mode, engine::settings::ShadowMode::Shadowmap);
    assert_eq!(
        (s.shadows.pcf, s.shadows.map_size, s.shadows.lc, s.lc.correction),
        (5, 2048, false, false)
    );
    for bad in ["shadows.pcf=4", "shadows.map_size=1000", "shadows.mode=raytraced"] {
        assert!(s.apply_overrides(&[bad]).is_err(), "{bad} accepted");
    }
    let err = s.apply_overrides(&["nosuch=1"]).unwrap_err().to_string();
    assert!(
        err.contains("exposure") && err.contains("tonemap"),
        "lists the known keys: {err}"
    );
}
