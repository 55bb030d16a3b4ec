//! Parts (`instance: "part.ron"`): a part's entities load as if written in place below
//! the instance (names, parents, probes' `hide` and `probe_pin`, named materials, paths
//! rebased), and the mistakes (a part containing itself, too deep, an instance carrying
//! components, a path out of the project, a part with settings or camera paths, a
//! missing file or material) are errors naming the file and the entity. Frost Hall's
//! pillars are a part; `bake_key.rs` bakes them against the pillars written in place.

use anyhow::{bail, Result};
use engine::components::*;
use engine::scene::Scene;
use std::path::{Path, PathBuf};

/// A fresh project folder under the tests' output: `scenes/`, `parts/`, `textures/`.
fn project(name: &str) -> PathBuf {
    let dir = scene_tests::out_dir().join("parts").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    for sub in ["scenes", "parts", "textures"] {
        std::fs::create_dir_all(dir.join(sub)).unwrap();
    }
    image::RgbaImage::from_pixel(2, 2, image::Rgba([200, 150, 100, 255]))
        .save(dir.join("textures/wood.png"))
        .unwrap();
    // A part's own texture beside it: the scene names it `../parts/pane.png`.
    image::RgbaImage::from_pixel(2, 2, image::Rgba([150, 200, 250, 128]))
        .save(dir.join("parts/pane.png"))
        .unwrap();
    dir
}

fn write(dir: &Path, file: &str, text: &str) -> PathBuf {
    let path = dir.join(file);
    std::fs::write(&path, text).unwrap();
    path
}

/// Every entity of `scene` as a line: its name, its parent's name, where it is in the
/// world, what it draws with, what it is to the bakes.
fn placed(scene: &Scene) -> Vec<String> {
    let world = &scene.world;
    let name = |e: engine::hecs::Entity| world.get::<&Name>(e).map(|n| n.0.clone()).unwrap_or_default();
    let mut rows: Vec<String> = world
        .query::<(
            engine::hecs::Entity,
            &Name,
            Option<&Parent>,
            Option<&GlobalTransform>,
            Option<&Material>,
            Option<&Mobility>,
            Option<&ShadowRole>,
            Option<&ReflectionProbe>,
            Option<&PinnedProbe>,
            Option<&Switchable>,
        )>()
        .iter()
        .map(|(_, n, parent, global, material, mobility, role, probe, pin, switch)| {
            let probe = probe.map(|p| {
                let hidden: Vec<String> = p.hidden.iter().map(|h| name(*h)).collect();
                (p.proxy, p.influence, p.bake_position, hidden)
            });
            format!(
                "{} parent {:?} at {:?} material {:?} {mobility:?} {role:?} probe {probe:?} pin {:?} switch {:?}",
                n.0,
                parent.map(|p| name(p.0)),
                global.map(|g| g.0),
                material.map(|m| (
                    m.base_color,
                    m.roughness,
                    // The texels themselves: a texture not found loads a stand-in.
                    m.base_color_texture.map(|t| scene.assets.texture(t).rgba8.clone())
                )),
                pin.map(|p| name(p.0)),
                switch.map(|s| (s.current, s.states.len())),
            )
        })
        .collect();
    rows.sort();
    rows
}

/// A window part: a frame, a shutter that switches, a probe that hides the shutter,
/// a pane pinned to it with a texture beside the part, a named material with a texture
/// in the project's folder; placed twice, once below a
/// parent that is itself moved.
const WINDOW: &str = r#"(
    materials: { "wood": (base_color_texture: "../textures/wood.png", roughness: 0.7) },
    entities: [
        (name: "frame", transform: (scale: (2.0, 2.0, 0.2)), mesh: Primitive(Cube), material: "wood"),
        (name: "shutter", parent: "frame", transform: (translation: (0.0, 0.0, 1.0), scale: (0.9, 0.9, 0.5)),
         mesh: Primitive(Cube), material: (of: "wood", roughness: 0.3),
         switch: (states: [(name: "open"), (name: "shut", hidden: true)], initial: "open")),
        (name: "probe", transform: (translation: (0.0, 0.0, -2.0), scale: (3.0, 3.0, 3.0)),
         probe: (resolution: 16, hide: ["shutter"])),
        (name: "pane", transform: (translation: (0.0, 0.0, -0.5)), mesh: Primitive(Plane), probe_pin: "probe",
         material: (base_color_texture: "pane.png")),
    ],
)"#;

#[test]
fn a_part_loads_as_if_written_in_place() -> Result<()> {
    let dir = project("in_place");
    write(&dir, "parts/window.ron", WINDOW);
    let instanced = Scene::load(&write(
        &dir,
        "scenes/level.ron",
        r#"(entities: [
            (name: "wall", transform: (translation: (0.0, 0.0, -5.0)), mesh: Primitive(Cube)),
            (name: "west", transform: (translation: (-4.0, 1.0, 0.0), rotation_deg: (0.0, 90.0, 0.0)),
             instance: "../parts/window.ron"),
            (name: "wing", transform: (translation: (3.0, 0.0, 0.0), scale: (1.0, 1.5, 1.0))),
            (name: "east", parent: "wing", transform: (translation: (1.0, 1.0, 0.0)),
             instance: "../parts/window.ron"),
        ])"#,
    ))?;
    // The same scene by hand: each part entity named under its instance, the part's
    // top entities children of it, its names and its material qualified.
    let by_hand = |instance: &str| {
        format!(
            r#"
            (name: "{instance}/frame", parent: "{instance}", transform: (scale: (2.0, 2.0, 0.2)), mesh: Primitive(Cube),
             material: "../parts/window.ron#wood"),
            (name: "{instance}/shutter", parent: "{instance}/frame", transform: (translation: (0.0, 0.0, 1.0), scale: (0.9, 0.9, 0.5)),
             mesh: Primitive(Cube), material: (of: "../parts/window.ron#wood", roughness: 0.3),
             switch: (states: [(name: "open"), (name: "shut", hidden: true)], initial: "open")),
            (name: "{instance}/probe", parent: "{instance}", transform: (translation: (0.0, 0.0, -2.0), scale: (3.0, 3.0, 3.0)),
             probe: (resolution: 16, hide: ["{instance}/shutter"])),
            (name: "{instance}/pane", parent: "{instance}", transform: (translation: (0.0, 0.0, -0.5)), mesh: Primitive(Plane),
             probe_pin: "{instance}/probe", material: (base_color_texture: "../parts/pane.png")),"#
        )
    };
    let written = Scene::load(&write(
        &dir,
        "scenes/by_hand.ron",
        &format!(
            r#"(
            materials: {{ "../parts/window.ron#wood": (base_color_texture: "../textures/wood.png", roughness: 0.7) }},
            entities: [
            (name: "wall", transform: (translation: (0.0, 0.0, -5.0)), mesh: Primitive(Cube)),
            (name: "west", transform: (translation: (-4.0, 1.0, 0.0), rotation_deg: (0.0, 90.0, 0.0))),
            {}
            (name: "wing", transform: (translation: (3.0, 0.0, 0.0), scale: (1.0, 1.5, 1.0))),
            (name: "east", parent: "wing", transform: (translation: (1.0, 1.0, 0.0))),
            {}
        ])"#,
            by_hand("west"),
            by_hand("east")
        ),
    ))?;
    let (a, b) = (placed(&instanced), placed(&written));
    assert_eq!(a.len(), 12, "{a:#?}");
    assert_eq!(a, b, "instanced and written in place differ");
    // What the comparison looks at: the east shutter below its instance, below `wing`.
    let shutter = scene_tests::entity_named(&instanced, "east/shutter");
    let global = instanced.world.get::<&GlobalTransform>(shutter).unwrap().0;
    let expected = glam::Vec3::new(3.0 + 1.0, 1.5 * 1.0, 0.2 * 1.0);
    assert!(global.w_axis.truncate().distance(expected) < 1e-5, "{global:?}");
    // Two textures, each loaded once for both instances' materials.
    assert_eq!(instanced.assets.textures.len(), 2);
    Ok(())
}

/// The message of loading `scene` (in a project that has `parts`), which must fail.
fn error(name: &str, parts: &[(&str, &str)], scene: &str) -> Result<String> {
    let dir = project(name);
    for (file, text) in parts {
        write(&dir, file, text);
    }
    match Scene::load(&write(&dir, "scenes/level.ron", scene)) {
        Ok(_) => bail!("loads: {scene}"),
        Err(e) => Ok(e.to_string()),
    }
}

const CUBE: &str = r#"(entities: [(name: "cube", mesh: Primitive(Cube))])"#;

#[test]
fn mistakes_with_parts_are_named() -> Result<()> {
    let place = |part: &str| format!(r#"(entities: [(name: "it", instance: "{part}")])"#);
    /// A mistake: its name, the part files it writes, the scene, what its error says.
    type Case<'a> = (&'a str, Vec<(&'a str, String)>, String, Vec<&'a str>);
    let cases: Vec<Case> = vec![
        (
            "itself",
            vec![
                ("parts/a.ron", r#"(entities: [(name: "b", instance: "b.ron")])"#.into()),
                ("parts/b.ron", r#"(entities: [(name: "a", instance: "a.ron")])"#.into()),
            ],
            place("../parts/a.ron"),
            vec!["b.ron", "entity `a`", "cannot contain itself", "a.ron → "],
        ),
        (
            "components",
            vec![("parts/cube.ron", CUBE.into())],
            r#"(entities: [(name: "it", instance: "../parts/cube.ron", mesh: Primitive(Sphere))])"#.into(),
            vec![
                "level.ron",
                "entity `it`",
                "takes only `name`, `parent` and `transform`",
            ],
        ),
        (
            "outside",
            vec![],
            place("../../elsewhere/cube.ron"),
            vec!["level.ron", "entity `it`", "instance", "leaves the project"],
        ),
        ("missing", vec![], place("../parts/none.ron"), vec!["none.ron"]),
        (
            "settings",
            vec![(
                "parts/lit.ron",
                r#"(settings: (exposure: 2.0), entities: [(name: "a")])"#.into(),
            )],
            place("../parts/lit.ron"),
            vec!["lit.ron", "no `settings:`"],
        ),
        (
            "paths",
            vec![(
                "parts/tour.ron",
                r#"(entities: [(name: "a")], camera_paths: [(name: "p", keys: [])])"#.into(),
            )],
            place("../parts/tour.ron"),
            vec!["tour.ron", "no `camera_paths:`"],
        ),
        (
            "empty",
            vec![("parts/empty.ron", "()".into())],
            place("../parts/empty.ron"),
            vec!["empty.ron", "holds no entities"],
        ),
        (
            "material",
            vec![(
                "parts/stone.ron",
                r#"(entities: [(name: "c", mesh: Primitive(Cube), material: "stone")])"#.into(),
            )],
            r#"(materials: { "stone": () }, entities: [(name: "it", instance: "../parts/stone.ron")])"#.into(),
            vec!["stone.ron", "entity `c`", "`of: \"stone\"`", "this part's `materials:`"],
        ),
        (
            "texture",
            vec![(
                "parts/far.ron",
                r#"(entities: [(name: "c", mesh: Primitive(Cube), material: (base_color_texture: "../../x.png"))])"#
                    .into(),
            )],
            place("../parts/far.ron"),
            vec!["far.ron", "entity `c`", "leaves the project"],
        ),
        (
            "syntax",
            vec![(
                "parts/typo.ron",
                r#"(entities: [(name: "c", mesh: Primitive(Cone))])"#.into(),
            )],
            place("../parts/typo.ron"),
            vec!["typo.ron:1:", "entity \"c\" › mesh"],
        ),
        (
            "names",
            vec![("parts/cube.ron", CUBE.into())],
            r#"(entities: [(name: "it", instance: "../parts/cube.ron"), (name: "it/cube", mesh: Primitive(Cube))])"#
                .into(),
            vec!["`it/cube` is used twice"],
        ),
    ];
    for (name, parts, scene, needles) in cases {
        let parts: Vec<(&str, &str)> = parts.iter().map(|(f, t)| (*f, t.as_str())).collect();
        let e = error(name, &parts, &scene)?;
        for needle in needles {
            if !e.contains(needle) {
                bail!("{name}: `{needle}` is not in the error: {e}");
            }
        }
    }
    Ok(())
}

/// Parts nested within parts load to `MAX_INSTANCE_DEPTH` and no deeper.
#[test]
fn parts_nest_to_a_limit() -> Result<()> {
    let dir = project("nested");
    let depth = engine::scene::MAX_INSTANCE_DEPTH;
    let nest = |levels: usize| -> engine::error::Result<Scene> {
        for i in 0..levels {
            let text = match i + 1 == levels {
                true => CUBE.to_string(),
                false => format!(r#"(entities: [(name: "n", instance: "level_{}.ron")])"#, i + 1),
            };
            write(&dir, &format!("parts/level_{i}.ron"), &text);
        }
        Scene::load(&write(
            &dir,
            "scenes/level.ron",
            r#"(entities: [(name: "top", instance: "../parts/level_0.ron")])"#,
        ))
    };
    let deepest = nest(depth)?;
    let name = format!("top/{}cube", "n/".repeat(depth - 1));
    scene_tests::entity_named(&deepest, &name);
    match nest(depth + 1) {
        Ok(_) => bail!("{} nested parts loaded", depth + 1),
        Err(e) if e.to_string().contains(&format!("deeper than {depth}")) => Ok(()),
        Err(e) => bail!("the wrong error: {e}"),
    }
}

/// Frost Hall places its pillars as a part: one part file, four instances, each a
/// `pillar_N/shaft` drawing the pillar's mesh where the file placed it.
#[test]
fn frost_halls_pillars_are_one_part() {
    let file = scene_tests::scene_file(scene_tests::rooms::FROST_HALL);
    let instances: Vec<&str> = file
        .entities
        .iter()
        .filter(|e| e.instance.as_deref() == Some("../parts/pillar.ron"))
        .map(|e| e.name.as_str())
        .collect();
    assert_eq!(instances, ["pillar_1", "pillar_2", "pillar_3", "pillar_4"]);
    let scene = scene_tests::rooms::frost_hall();
    for name in instances {
        let shaft = scene_tests::entity_named(&scene, &format!("{name}/shaft"));
        assert_eq!(*scene.world.get::<&ShadowRole>(shaft).unwrap(), ShadowRole::Interior);
        let drawn = engine::scene::with_descendants(&scene.world, shaft)
            .into_iter()
            .filter(|e| scene.world.get::<&MeshHandle>(*e).is_ok())
            .count();
        assert!(drawn > 0, "{name}/shaft draws the pillar's mesh");
    }
}
