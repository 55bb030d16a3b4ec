//! Named materials: a scene's `materials:` written once, taken by entities with
//! `material: (of: "name", …)`, any field beside `of` overriding that one field; every
//! named material checked at load, used or not; mistakes named. Frost Hall is written
//! with them (its bake and images are those of the file with each material written in
//! place: `game check`'s BakesCurrent and the goldens hold, and
//! `tests/tests/bake_key.rs` re-bakes through one).

use anyhow::{bail, Result};
use engine::components::Material;
use engine::scene::Scene;

fn load(text: &str) -> engine::error::Result<Scene> {
    Scene::from_bytes(
        &scene_tests::repo_root().join("assets/scenes/named.ron"),
        text.as_bytes(),
    )
}

fn material_of(scene: &Scene, name: &str) -> Material {
    let e = scene_tests::entity_named(scene, name);
    let m = scene.world.get::<&Material>(e).unwrap();
    (*m).clone()
}

#[test]
fn an_entity_takes_a_named_material_and_overrides_single_fields() -> Result<()> {
    let scene = load(
        r#"(
        materials: { "stone": (base_color: (0.5, 0.4, 0.3, 1.0), metallic: 0.2, roughness: 0.8) },
        entities: [
            (name: "plain", mesh: Primitive(Cube), material: (of: "stone")),
            (name: "polished", mesh: Primitive(Cube), material: (of: "stone", roughness: 0.3)),
            (name: "inline", mesh: Primitive(Cube), material: (roughness: 0.3)),
        ],
    )"#,
    )?;
    let (plain, polished, inline) = (
        material_of(&scene, "plain"),
        material_of(&scene, "polished"),
        material_of(&scene, "inline"),
    );
    assert_eq!(
        (plain.base_color, plain.metallic, plain.roughness),
        ([0.5, 0.4, 0.3, 1.0], 0.2, 0.8)
    );
    assert_eq!(
        (polished.base_color, polished.metallic, polished.roughness),
        ([0.5, 0.4, 0.3, 1.0], 0.2, 0.3)
    );
    // Without `of`, the primitive's own material under the overrides.
    let primitive = engine::scene::primitive_material();
    assert_eq!(
        (inline.base_color, inline.metallic),
        (primitive.base_color, primitive.metallic)
    );
    assert_eq!(inline.roughness, 0.3);
    Ok(())
}

/// The error `text` gives at load.
fn error(text: &str) -> Result<String> {
    match load(text) {
        Ok(_) => bail!("loads: {text}"),
        Err(e) => Ok(e.to_string()),
    }
}

#[test]
fn mistakes_with_named_materials_are_named() -> Result<()> {
    let e = error(
        r#"(materials: { "stone": (roughness: 0.8), "wood": () },
            entities: [(name: "wall", mesh: Primitive(Cube), material: (of: "stnoe"))])"#,
    )?;
    assert!(
        e.contains("entity `wall`") && e.contains("stnoe") && e.contains("stone, wood"),
        "{e}"
    );
    // Checked though no entity takes it.
    let e = error(r#"(materials: { "glass": (ior: 9.0) }, entities: [(name: "a")])"#)?;
    assert!(
        e.contains("named material `glass`") && e.contains("ior") && e.contains("9.0"),
        "{e}"
    );
    let e = error(r#"(materials: { "a": (), "b": (of: "a") }, entities: [(name: "x")])"#)?;
    assert!(e.contains("named material `b`") && e.contains("stands alone"), "{e}");
    let e = error(r#"(materials: { "t": (base_color_texture: "../../../outside.png") }, entities: [(name: "x")])"#)?;
    eprintln!("{e}");
    assert!(e.contains("named material `t`") && e.contains("outside.png"), "{e}");
    Ok(())
}

#[test]
fn frost_hall_is_written_with_named_materials() -> Result<()> {
    let file = scene_tests::scene_file("assets/scenes/default.ron");
    let taking = file
        .entities
        .iter()
        .filter(|e| e.material.as_ref().is_some_and(|m| m.of.is_some()))
        .count();
    if file.materials.len() < 4 || taking < 30 {
        bail!("{} named materials, {taking} entities taking one", file.materials.len());
    }
    // Each entity that takes one gets exactly the named material under its overrides.
    let scene = Scene::load(&scene_tests::fixture("assets/scenes/default.ron"))?;
    let pedestal = material_of(&scene, "pedestal");
    let wall = material_of(&scene, "wall_north");
    assert_eq!((wall.roughness, wall.world_uv_tile), (0.8, 3.0));
    assert_eq!((pedestal.roughness, pedestal.world_uv_tile), (0.7, 1.0));
    assert_eq!(
        pedestal.base_color_texture, wall.base_color_texture,
        "the same texture, loaded once"
    );
    Ok(())
}
