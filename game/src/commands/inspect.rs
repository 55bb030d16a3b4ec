//! `game inspect FILE`: counts of what a scene or glTF file holds. For glTF, every
//! finding of the whole-file check too, then `errors: N, warnings: M`; errors exit 2 (bad input).

use crate::app::bad_input::BadInput;
use crate::InspectArgs;
use anyhow::Result;
use engine::assets::gltf_check::Severity;
use engine::components::{Camera, Light, Material, MeshHandle, Mobility, PlanarReflector, ReflectionProbe, Switchable};
use engine::render::probes::atlas::ProbeFormats;
use engine::scene::Scene;

pub fn run(args: InspectArgs) -> Result<()> {
    let ext = args
        .file
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    let lines: Vec<(&str, usize)> = match ext.as_str() {
        "ron" => scene_summary(&Scene::load(&args.file)?),
        "gltf" | "glb" => {
            let bytes = engine::files::read_asset_file(&args.file)?;
            let mut assets = engine::assets::Assets::default();
            let import = engine::assets::gltf_import::import_gltf(&args.file, &bytes, &mut assets);
            if let Some(gltf) = &import.scene {
                let s = &gltf.stats;
                for (name, count) in [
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
                ] {
                    println!("{name}: {count}");
                }
            }
            let findings = &import.findings;
            for finding in &findings.0 {
                let severity = match finding.severity {
                    Severity::Error => "error",
                    Severity::Warning => "warning",
                };
                println!("{severity}: {}: {finding}", args.file.display());
            }
            let errors = findings.errors().count();
            println!("errors: {errors}, warnings: {}", findings.warnings().count());
            if errors > 0 {
                return Err(BadInput(format!("{}: {errors} glTF error(s)", args.file.display())).into());
            }
            return Ok(());
        }
        _ => {
            return Err(BadInput(format!(
                "{}: unknown file type (expected .ron, .gltf or .glb)",
                args.file.display()
            ))
            .into())
        }
    };
    for (name, count) in lines {
        println!("{name}: {count}");
    }
    if ext == "ron" {
        for line in probe_costs(&Scene::load(&args.file)?, &args.file) {
            println!("{line}");
        }
    }
    Ok(())
}

/// What the scene's probes cost: per probe its GPU bytes (radiance, transmittance) in
/// each set of formats `bake.format` can stand for (`auto`: BC6H where the adapter
/// decodes BC in hardware, else packed; this command opens no adapter), and its bake
/// files' bytes on disk, then the atlas.
fn probe_costs(scene: &Scene, path: &std::path::Path) -> Vec<String> {
    let dir = engine::render::probes::cache::bake_dir(path);
    let candidates = ProbeFormats::candidates(scene.settings.bake.format);
    let costs: Vec<_> = candidates
        .iter()
        .map(|formats| engine::render::probes::cache::probe_costs(scene, &dir, *formats))
        .collect();
    let Some((first, _)) = costs.first().filter(|(probes, _)| !probes.is_empty()) else {
        return Vec::new();
    };
    let gpu_bytes = |i: usize| {
        candidates
            .iter()
            .zip(&costs)
            .map(|(formats, (c, _))| {
                format!(
                    "radiance {} ({:?}), transmittance {} ({:?}), surface {}",
                    c[i].radiance_bytes,
                    formats.radiance,
                    c[i].transmittance_bytes,
                    formats.transmittance,
                    c[i].surface_bytes
                )
            })
            .collect::<Vec<_>>()
            .join(" or ")
    };
    let mut lines: Vec<String> = first
        .iter()
        .enumerate()
        .map(|(i, c)| {
            format!(
                "probe {}: {}² x {} mips, GPU bytes: {}; file bytes: {}",
                c.name,
                c.resolution,
                c.mips,
                gpu_bytes(i),
                match (c.file_bytes, c.surface_file_bytes) {
                    (Some(all), Some(surface)) => format!("{all} (surface {surface})"),
                    _ => "not baked".to_string(),
                }
            )
        })
        .collect();
    let atlas: Vec<String> = costs.iter().map(|(_, atlas)| atlas.to_string()).collect();
    lines.push(format!(
        "probe atlas: {} slots, GPU bytes {}",
        first.len() + 1,
        atlas.join(" or ")
    ));
    if candidates.len() > 1 {
        lines.push(format!(
            "(bake.format={}: the first formats where the adapter decodes BC in hardware, the second elsewhere)",
            engine::settings::Named::name(scene.settings.bake.format)
        ));
    }
    lines
}

/// What a scene holds, in print order.
fn scene_summary(scene: &Scene) -> Vec<(&'static str, usize)> {
    let w = &scene.world;
    let mesh_entities: Vec<MeshHandle> = w.query::<&MeshHandle>().iter().copied().collect();
    let triangles: usize = mesh_entities
        .iter()
        .map(|m| scene.assets.mesh(*m).triangle_count())
        .sum();
    let mut materials: Vec<Material> = Vec::new();
    for m in w.query::<&Material>().iter() {
        if !materials.contains(m) {
            materials.push(m.clone());
        }
    }
    let gltf_meshes: usize = scene.gltf_stats.iter().map(|(_, s)| s.meshes).sum();
    let primitive_sources = {
        let mut distinct: Vec<MeshHandle> = mesh_entities.clone();
        distinct.sort();
        distinct.dedup();
        distinct.len()
            - scene
                .gltf_stats
                .iter()
                .map(|(_, s)| s.primitives)
                .sum::<usize>()
                .min(distinct.len())
    };
    let mobility = |m: Mobility| w.query::<&Mobility>().iter().filter(|x| **x == m).count();
    vec![
        ("entities", w.len() as usize),
        ("meshes", gltf_meshes + primitive_sources),
        ("primitives", mesh_entities.len()),
        ("triangles", triangles),
        ("materials", materials.len()),
        ("textures", scene.assets.textures.len()),
        ("lights", w.query::<&Light>().iter().count()),
        ("cameras", w.query::<&Camera>().iter().count()),
        ("static", mobility(Mobility::Static)),
        ("dynamic", mobility(Mobility::Dynamic)),
        ("probes", w.query::<&ReflectionProbe>().iter().count()),
        ("planar_reflectors", w.query::<&PlanarReflector>().iter().count()),
        ("switchable", w.query::<&Switchable>().iter().count()),
    ]
}
