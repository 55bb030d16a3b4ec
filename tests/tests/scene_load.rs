//! Scene files: the shipped scenes load with the right counts; errors name the file,
//! line and column (syntax) or the entity (meaning); settings overrides parse strictly.

use engine::components::*;
use engine::glam::Vec3;
use engine::scene::{parse_scene, Scene};
use engine::settings::{RenderSettings, Tonemap};
use scene_tests::fixture;
use std::path::{Path, PathBuf};

/// What the scene holds, counted from its world and assets (`game inspect` prints the
/// same; its test is in `game/tests/cli.rs`).
fn summary(scene: &Scene) -> std::collections::HashMap<&'static str, usize> {
    let w = &scene.world;
    let mesh_entities: Vec<MeshHandle> = w.query::<&MeshHandle>().iter().copied().collect();
    [
        ("lights", w.query::<&Light>().iter().count()),
        ("cameras", w.query::<&Camera>().iter().count()),
        (
            "dynamic",
            w.query::<&Mobility>()
                .iter()
                .filter(|m| **m == Mobility::Dynamic)
                .count(),
        ),
        ("textures", scene.assets.textures.len()),
        ("meshes", scene.assets.meshes.len()),
        ("primitives", mesh_entities.len()),
        (
            "triangles",
            mesh_entities
                .iter()
                .map(|m| scene.assets.mesh(*m).triangle_count())
                .sum(),
        ),
        ("probes", w.query::<&ReflectionProbe>().iter().count()),
        ("planar_reflectors", w.query::<&PlanarReflector>().iter().count()),
    ]
    .into_iter()
    .collect()
}

#[test]
fn gallery_scene_loads() {
    let scene = Scene::load(&fixture("assets/scenes/gallery.ron")).unwrap();
    let s = summary(&scene);
    assert_eq!(s["lights"], 2);
    assert_eq!(s["cameras"], 2);
    assert_eq!(s["dynamic"], 1);
    assert_eq!(s["textures"], 3);
    assert!(s["triangles"] > 1000);
    assert!(scene.camera(Some("main")).is_some() && scene.camera(Some("top")).is_some());
}

/// The demo level holds what its issue asks for: two blending probes plus the ice
/// sculpture's own, a planar floor and the alcove's mirror, a refractive object pinned to its probe, a tinted
/// pane, static interior casters, dynamic movers, six collectible crystals, a sun on a
/// day cycle and a scripted path.
#[test]
fn demo_level_has_every_ingredient() {
    let scene = Scene::load(&engine::scene::default_scene_path().unwrap()).unwrap();
    let s = summary(&scene);
    assert_eq!(s["probes"], 3);
    assert_eq!(s["planar_reflectors"], 2);
    let w = &scene.world;
    assert_eq!(w.query::<&Collectible>().iter().count(), 6);
    assert_eq!(w.query::<&PathFollow>().iter().count(), 3);
    assert_eq!(w.query::<(&DayCycle, &Light)>().iter().count(), 1);
    let refractive: Vec<bool> = w
        .query::<(&Material, Option<&PinnedProbe>)>()
        .iter()
        .filter(|(m, _)| m.transmission > 0.5 && m.ior > 1.0)
        .map(|(_, pin)| pin.is_some())
        .collect();
    assert!(refractive.len() >= 2, "ice sculpture and the tinted pane");
    let tinted = w
        .query::<&Material>()
        .iter()
        .filter(|m| m.transmission > 0.0 && m.base_color[1] < 0.6)
        .count();
    assert_eq!(tinted, 1, "the rose pane");
    assert!(
        refractive.iter().all(|pinned| *pinned),
        "every refractive object is pinned to its probe"
    );
    let interior_static = w
        .query::<(&MeshHandle, &Mobility, &ShadowRole)>()
        .iter()
        .filter(|(_, m, r)| **m == Mobility::Static && **r == ShadowRole::Interior)
        .count();
    assert!(interior_static >= 6, "{interior_static}");
    let paths: Vec<&str> = scene.camera_paths.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(paths, ["tour"]);
    // Two probes blend across the archway: both influences cover its middle.
    let arch = Vec3::new(8.2, 1.5, 0.0);
    let covering = w
        .query::<&ReflectionProbe>()
        .iter()
        .filter(|p| p.influence.contains(arch))
        .count();
    assert_eq!(covering, 2);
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
    assert!(
        msg.contains("entity `n`: translation [NaN, 0.0, 0.0] has NaN, outside [-100000, 100000]"),
        "{msg}"
    );
    let msg = load_err(
        "scale.ron",
        "(entities: [(name: \"z\", transform: (scale: (1.0, 0.0, 1.0)))])",
    );
    assert!(
        msg.contains("entity `z`: scale [1.0, 0.0, 1.0] has 0.0, outside [0.0001, 10000]"),
        "{msg}"
    );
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
        (s.shadows.pcf, s.shadows.map_size, s.shadows.lc_on(), s.lc.correction),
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

#[test]
fn animation_gameplay_and_path_errors_name_the_entity() {
    let cases = [
        (
            "static_path.ron",
            r#"(entities: [(name: "crate", path: Some((points: [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0)], speed: 1.0)))])"#,
            "entity `crate`: `path` moves the entity, so it must be `mobility: Dynamic`",
        ),
        (
            "short_path.ron",
            r#"(entities: [(name: "crate", mobility: Dynamic, path: Some((points: [(0.0, 0.0, 0.0)], speed: 1.0)))])"#,
            "entity `crate`: a path needs two or more distinct points",
        ),
        (
            "bad_bob.ron",
            r#"(entities: [(name: "gem", mobility: Dynamic, bob: Some((height: 0.1, period_s: 0.0)))])"#,
            "entity `gem`: bob period_s 0.0 is outside (0, 1000000]",
        ),
        (
            "day_without_sun.ron",
            r#"(entities: [(name: "sun", day_cycle: Some((hour: 9.0, seconds_per_hour: 1.0, noon_elevation_deg: 40.0)))])"#,
            "entity `sun`: day_cycle needs a Directional light",
        ),
        (
            "bad_day.ron",
            r#"(entities: [(name: "sun", light: Some((kind: Directional, intensity: 1.0)), day_cycle: Some((hour: 9.0, seconds_per_hour: 1.0, noon_elevation_deg: 40.0, sunrise: 19.0)))])"#,
            "0 <= sunrise < sunset <= 24",
        ),
        (
            "bad_collectible.ron",
            r#"(entities: [(name: "gem", collectible: Some((radius: -1.0)))])"#,
            "entity `gem`: collectible radius -1.0 is outside (0, 200000]",
        ),
        (
            "bad_world_uv.ron",
            r#"(entities: [(name: "wall", mesh: Some(Primitive(Cube)), material: Some((world_uv: Some(0.0))))])"#,
            "entity `wall`: material world_uv 0.0 is outside (0, 10000]",
        ),
        (
            "one_key_path.ron",
            r#"(camera_paths: [(name: "tour", keys: [(time: 0.0, position: (0.0, 1.0, 0.0), look_at: (0.0, 1.0, -1.0))])])"#,
            "camera path `tour` needs at least two keys",
        ),
        (
            "backwards_path.ron",
            r#"(camera_paths: [(name: "tour", keys: [(time: 1.0, position: (0.0, 1.0, 0.0), look_at: (0.0, 1.0, -1.0)), (time: 0.5, position: (1.0, 1.0, 0.0), look_at: (0.0, 1.0, -1.0))])])"#,
            "camera path `tour`: key 1 time 0.5 is not after key 0 time 1",
        ),
    ];
    for (name, text, expected) in cases {
        let msg = load_err(name, text);
        assert!(msg.contains(expected), "{name}: {msg}");
    }
}

/// The level's models and textures, and the generated benchmark scenes, are what their
/// generators write (nobody edited a generated file by hand, and each generator still
/// reproduces its files byte for byte).
#[test]
fn generated_level_assets_are_current() {
    for generator in ["make_level.py", "make_bench_probes.py", "make_bench_world.py"] {
        let script = fixture(&format!("assets/tools/{generator}"));
        let output = match std::process::Command::new("python3")
            .arg(&script)
            .arg("--check")
            .output()
        {
            Ok(o) => o,
            Err(e) => {
                assert!(!scene_tests::in_ci(), "CI=true but python3 cannot run: {e}");
                eprintln!("\n!!!!!!!! SKIPPING: python3 not found ({e}) !!!!!!!!\n");
                return;
            }
        };
        assert!(
            output.status.success(),
            "{generator}: {}{}",
            String::from_utf8_lossy(&output.stdout),
            String::from_utf8_lossy(&output.stderr)
        );
    }
}

/// The probe benchmark's premise: eight probes, and no draw overlaps more than two of
/// their influence boxes, so per-draw selection keeps every fragment to two probes.
#[test]
fn the_probe_bench_has_eight_probes_and_no_draw_overlaps_more_than_two() {
    use engine::render::probes::reach::{draw_probes, ProbeChoice, ProbeInfluence};
    let scene = Scene::load(&fixture("assets/scenes/bench_probes.ron")).unwrap();
    let probes: Vec<ProbeInfluence> = engine::components::scene_probes(&scene.world)
        .iter()
        .enumerate()
        .map(|(slot, (entity, probe))| ProbeInfluence::new(*entity, slot as u32, &probe.influence))
        .collect();
    assert_eq!(probes.len(), 8);
    let counts: Vec<u32> = scene
        .world
        .query::<(&MeshHandle, &GlobalTransform)>()
        .iter()
        .map(|(mesh, global)| {
            let bounds = scene.assets.mesh(*mesh).bounds.transformed(&global.0);
            draw_probes(&bounds, None, ProbeChoice::Overlapping(&probes)).probe_count
        })
        .collect();
    assert!(counts.iter().all(|c| (1..=2).contains(c)), "{counts:?}");
    assert!(
        counts.iter().filter(|c| **c == 2).count() > counts.len() / 2,
        "most tiles should blend two probes: {counts:?}"
    );
}

/// A switchable static entity: named states with transforms and a hidden one, starting in
/// `initial`. Its state is part of what the bakes see (the bake key), a hidden state
/// leaves it out of the draws' world, and switching back restores the key exactly.
#[test]
fn switchables_start_in_their_initial_state_and_their_state_moves_the_bake_hash() {
    use engine::render::probes::{key::BakeJudge, seen::SeenDistances};
    let text = r#"(entities: [
        (name: "room_probe", transform: (translation: (0.0, 1.5, 0.0), scale: (6.0, 3.0, 6.0)), probe: Some((resolution: 32))),
        (name: "floor", transform: (scale: (6.0, 1.0, 6.0)), mesh: Some(Primitive(Plane))),
        (name: "shutter", transform: (translation: (0.0, 1.5, -3.0), scale: (2.0, 2.0, 0.1)), mesh: Some(Primitive(Cube)),
         switch: Some((states: [(name: "closed"), (name: "half", transform: Some((translation: (0.0, 2.5, -3.0), scale: (2.0, 2.0, 0.1)))), (name: "open", hidden: true)], initial: "open"))),
    ])"#;
    let file = parse_scene(Path::new("switch.ron"), text).unwrap();
    let mut scene = Scene::from_file(Path::new("switch.ron"), &file).unwrap();
    let shutter = scene_tests::entity_named(&scene, "shutter");
    let sw: Switchable = (*scene.world.get::<&Switchable>(shutter).unwrap()).clone();
    assert_eq!(
        sw.states.iter().map(|s| s.name.as_str()).collect::<Vec<_>>(),
        ["closed", "half", "open"]
    );
    assert_eq!(sw.current, 2, "starts open");
    assert!(
        scene.world.get::<&Hidden>(shutter).is_ok(),
        "the open state hides the shutter"
    );
    let probe = engine::components::scene_probes(&scene.world)[0].1.clone();
    // Judged against a bake that saw everything around it.
    let seen = SeenDistances::unobstructed(probe.resolution);
    let hash = |scene: &Scene| {
        let mut rooms = engine::render::rooms::KeptRoomGraph::default();
        let rooms = rooms.for_bakes(scene.by_ref());
        BakeJudge::new(scene.by_ref(), rooms).key(&probe, &seen)
    };
    let open = hash(&scene);

    let switch = |scene: &mut Scene, state: &str| {
        let index = (*scene.world.get::<&Switchable>(shutter).unwrap())
            .state(state)
            .unwrap();
        let changed = engine::systems::set_switch(&mut scene.world, shutter, index);
        engine::systems::propagate_transforms(&mut scene.world);
        changed
    };
    assert!(switch(&mut scene, "closed"));
    assert!(scene.world.get::<&Hidden>(shutter).is_err());
    let closed = hash(&scene);
    assert_ne!(open, closed, "closing the shutter changes what the probe bakes");
    assert!(!switch(&mut scene, "closed"), "already closed: no change");
    assert!(switch(&mut scene, "half"));
    let half = hash(&scene);
    assert!(half != closed && half != open);
    let g = scene.world.get::<&GlobalTransform>(shutter).unwrap().translation();
    assert!((g.y - 2.5).abs() < 1e-5, "{g:?}");
    assert!(switch(&mut scene, "open"));
    assert_eq!(
        hash(&scene),
        open,
        "back to open: the same hash, so the old bake is current again"
    );
}

/// Path events: one meaning everywhere, so the loader takes them in time order and
/// within the path only; the errors name the path and the event.
#[test]
fn path_events_out_of_order_or_past_the_end_are_errors() {
    let scene = |events: &str| {
        format!(
            r#"(entities: [(name: "door", switch: Some((states: [(name: "shut"), (name: "open")], initial: "shut")))],
              camera_paths: [(name: "walk", keys: [(time: 0.0, position: (0.0, 1.6, 0.0), look_at: (0.0, 1.6, -1.0)), (time: 4.0, position: (1.0, 1.6, 0.0), look_at: (1.0, 1.6, -1.0))], events: [{events}])])"#
        )
    };
    let ok = scene(
        r#"(time: 1.0, switch: "door", state: "open"), (time: 1.0, switch: "door", state: "shut"), (time: 4.0, switch: "door", state: "open")"#,
    );
    let file = parse_scene(Path::new("events.ron"), &ok).unwrap();
    Scene::from_file(Path::new("events.ron"), &file).unwrap_or_else(|e| panic!("{e}"));
    let msg = load_err(
        "events.ron",
        &scene(r#"(time: 3.0, switch: "door", state: "open"), (time: 1.0, switch: "door", state: "shut")"#),
    );
    assert!(
        msg.contains("events.ron")
            && msg.contains(
                "camera path `walk`, event 1 (`door` to `shut`): time 1 comes before the previous event's 3 s"
            )
            && msg.contains("time order"),
        "{msg}"
    );
    let msg = load_err("events.ron", &scene(r#"(time: 12.0, switch: "door", state: "open")"#));
    assert!(
        msg.contains("camera path `walk`, event 0 (`door` to `open`): time 12 is outside [0, 4]")
            && msg.contains("never fire"),
        "{msg}"
    );
}

#[test]
fn switch_errors_name_the_entity() {
    for (text, needle) in [
        (
            r#"(entities: [(name: "door", mobility: Dynamic, switch: Some((states: [(name: "a"), (name: "b")], initial: "a")))])"#,
            "static entity",
        ),
        (
            r#"(entities: [(name: "door", switch: Some((states: [(name: "a")], initial: "a")))])"#,
            "two or more states",
        ),
        (
            r#"(entities: [(name: "door", switch: Some((states: [(name: "a"), (name: "a")], initial: "a")))])"#,
            "named twice",
        ),
        (
            r#"(entities: [(name: "door", switch: Some((states: [(name: "a"), (name: "b")], initial: "c")))])"#,
            "initial `c`",
        ),
    ] {
        let msg = load_err("door.ron", text);
        assert!(
            msg.contains("door.ron") && msg.contains("`door`") && msg.contains(needle),
            "{msg}"
        );
    }
}

/// Every number a scene takes is range-checked (`engine::scene::ranges`), and each
/// error names the file, the entity (and state or event) and the field with its range.
#[test]
fn scene_values_out_of_range_are_errors_naming_entity_state_and_field() {
    let door = |states: &str| {
        format!(
            r#"(entities: [(name: "door", mesh: Some(Primitive(Cube)), switch: Some((states: [{states}], initial: "shut")))])"#
        )
    };
    let cases = [
        (
            door(r#"(name: "shut"), (name: "open", transform: Some((translation: (1e30, 0.0, 0.0))))"#),
            "entity `door`, switch state `open`: translation [1e30, 0.0, 0.0] has 1e30, outside [-100000, 100000]",
        ),
        (
            door(r#"(name: "shut"), (name: "open", transform: Some((scale: (1.0, 1e30, 1.0))))"#),
            "entity `door`, switch state `open`: scale [1.0, 1e30, 1.0] has 1e30, outside [0.0001, 10000]",
        ),
        (
            door(r#"(name: "shut"), (name: "open", transform: Some((rotation_deg: (0.0, NaN, 0.0))))"#),
            "entity `door`, switch state `open`: rotation_deg [0.0, NaN, 0.0] has NaN, outside [-360, 360]",
        ),
        (
            door(r#"(name: "shut"), (name: "")"#),
            "entity `door`: switch state 1 has an empty name",
        ),
        (
            door(r#"(name: "shut", hidden: true), (name: "open", hidden: true)"#),
            "entity `door`: every switch state is hidden",
        ),
        (
            r#"(entities: [(name: "wall", mesh: Some(Primitive(Cube)), material: Some((base_color: Some((-1e30, 0.5, 0.5, 1.0)))))])"#.to_string(),
            "entity `wall`: material base_color [-1e30, 0.5, 0.5, 1.0] has -1e30, outside [0, 1]",
        ),
        (
            r#"(entities: [(name: "glow", mesh: Some(Primitive(Cube)), material: Some((emissive: Some((1e20, 0.0, 0.0)))))])"#.to_string(),
            "entity `glow`: material emissive [1e20, 0.0, 0.0] has 1e20, outside [0, 1000]",
        ),
        (
            r#"(entities: [(name: "lamp", light: Some((kind: Point(range: 5.0), intensity: 1e30)))])"#.to_string(),
            "entity `lamp`: light intensity 1e30 is outside [0, 100000]",
        ),
        (
            r#"(entities: [(name: "lamp", light: Some((kind: Point(range: 5.0), color: (2.0, 1.0, 1.0), intensity: 1.0)))])"#.to_string(),
            "entity `lamp`: light color [2.0, 1.0, 1.0] has 2.0, outside [0, 1]",
        ),
        (
            r#"(entities: [(name: "room", probe: Some((influence: Some((center: (0.0, 0.0, 0.0), size: (4.0, 1e30, 4.0))))))])"#.to_string(),
            "entity `room`: influence size [4.0, 1e30, 4.0] has 1e30, outside (0, 200000]",
        ),
        (
            r#"(entities: [(name: "eye", transform: (look_at: Some((0.0, 0.0, 0.0))))])"#.to_string(),
            "entity `eye`: look_at [0.0, 0.0, 0.0] is the entity's own position",
        ),
        (
            r#"(entities: [(name: "cam", camera: Some((near: 1.0, far: 1e30)))])"#.to_string(),
            "entity `cam`: camera far 1e30 is outside (0, 1000000]",
        ),
        (
            r#"(entities: [(name: "", mesh: Some(Primitive(Cube)))])"#.to_string(),
            "an entity's name is empty",
        ),
        (
            r#"(camera_paths: [(name: "tour", keys: [(time: -1.0, position: (0.0, 1.0, 0.0), look_at: (0.0, 1.0, -1.0)), (time: 1.0, position: (1.0, 1.0, 0.0), look_at: (0.0, 1.0, -1.0))])])"#.to_string(),
            "camera path `tour`: key 0 time -1 is outside [0, 1000000]",
        ),
        (
            r#"(settings: (exposure: -5.0))"#.to_string(),
            "settings: `exposure` -5 must be >",
        ),
        (
            r#"(settings: (ambient: (sky: (NaN, 0.0, 0.0))))"#.to_string(),
            "settings: `ambient.sky` [NaN, 0.0, 0.0] must have each component in [0, 1000]",
        ),
    ];
    for (text, expected) in cases {
        let msg = load_err("values.ron", &text);
        assert!(msg.contains("values.ron") && msg.contains(expected), "{text}\n{msg}");
    }
}

/// A mesh or texture a scene names lies inside its project (the folder above the
/// scene's own); `..` out of it and absolute paths are errors naming the entity.
#[test]
fn paths_a_scene_names_stay_inside_its_project() {
    let dir = scene_tests::repo_root().join("target/test-scenes/project/scenes");
    std::fs::create_dir_all(&dir).unwrap();
    let cube = scene_tests::repo_root().join("tests/data/gltf/BoxTextured.gltf");
    for (name, mesh, expected) in [
        ("absolute.ron", cube.display().to_string(), "is absolute"),
        ("climbs.ron", "../../x.gltf".to_string(), "leaves the project"),
    ] {
        let path = dir.join(name);
        std::fs::write(
            &path,
            format!(r#"(entities: [(name: "box", mesh: Some(Gltf("{mesh}")))])"#),
        )
        .unwrap();
        let msg = Scene::load(&path).err().expect("refused").to_string();
        assert!(
            msg.contains(name) && msg.contains("entity `box`: mesh Gltf") && msg.contains(expected),
            "{msg}"
        );
    }
    let path = dir.join("texture.ron");
    std::fs::write(
        &path,
        r#"(entities: [(name: "wall", mesh: Some(Primitive(Cube)), material: Some((base_color_texture: Some("../../../x.png"))))])"#,
    )
    .unwrap();
    let msg = Scene::load(&path).err().expect("refused").to_string();
    assert!(
        msg.contains("entity `wall`: material base_color_texture") && msg.contains("leaves the project"),
        "{msg}"
    );
}

/// The scene manual's table of scene values is the one the loader checks.
#[test]
fn the_scene_manual_lists_the_ranges_the_loader_checks() {
    let manual = std::fs::read_to_string(fixture("docs/scenes.md")).unwrap();
    let table = engine::scene::ranges::markdown_table();
    assert!(
        manual.contains(&table),
        "docs/scenes.md should hold this table (from engine/src/ranges.rs):\n{table}"
    );
}

#[test]
fn a_planar_reflector_is_a_flat_surface_with_area_and_its_budget_is_in_range() {
    let msg = load_err(
        "mirror_cube.ron",
        "(entities: [(name: \"box\", mesh: Primitive(Cube), planar_reflector: ())])",
    );
    assert!(
        msg.contains(
            "entity `box`: planar_reflector: its mesh is not flat in its local XZ plane (it spans y -0.500 to 0.500)"
        ),
        "{msg}"
    );
    let msg = load_err(
        "mirror_nomesh.ron",
        "(entities: [(name: \"glass\", planar_reflector: ())])",
    );
    assert!(
        msg.contains("entity `glass`: planar_reflector: the entity has no mesh of its own"),
        "{msg}"
    );
    let msg = load_err(
        "mirror_tiny.ron",
        "(entities: [(name: \"speck\", mesh: Primitive(Plane), planar_reflector: (), transform: (scale: (0.0001, 1.0, 0.0001)))])",
    );
    assert!(
        msg.contains("entity `speck`: planar_reflector: its surface has no area"),
        "{msg}"
    );
    for bad in ["0", "5"] {
        let msg = load_err(
            "mirror_budget.ron",
            &format!("(settings: (reflections: (planar_views: {bad})), entities: [])"),
        );
        assert!(msg.contains("`reflections.planar_views`"), "{msg}");
    }
    // The same mirror as a plane loads.
    let path = write_scene(
        "mirror_plane.ron",
        "(entities: [(name: \"glass\", mesh: Primitive(Plane), planar_reflector: ())])",
    );
    Scene::load(&path).unwrap();
}
