//! `game inspect FILE`: counts of what a scene or glTF file holds.

use crate::InspectArgs;
use anyhow::{bail, Result};
use engine::scene::Scene;

pub fn run(args: InspectArgs) -> Result<()> {
    let ext = args
        .file
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    let lines: Vec<(&str, usize)> = match ext.as_str() {
        "ron" => Scene::load(&args.file)?.summary(),
        "gltf" | "glb" => {
            let mut assets = engine::assets::Assets::default();
            let gltf = engine::assets::gltf_import::load_gltf(&args.file, &mut assets)?;
            let s = &gltf.stats;
            vec![
                ("nodes", s.nodes),
                ("meshes", s.meshes),
                ("primitives", s.primitives),
                ("triangles", s.triangles),
                ("materials", s.materials),
                ("textures", s.textures),
                ("images", s.images),
                ("lights", s.lights),
                ("cameras", s.cameras),
                ("skins", s.skins),
                ("animations", s.animations),
            ]
        }
        _ => bail!(
            "{}: unknown file type (expected .ron, .gltf or .glb)",
            args.file.display()
        ),
    };
    for (name, count) in lines {
        println!("{name}: {count}");
    }
    Ok(())
}
