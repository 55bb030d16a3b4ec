//! glTF 2.0 import (the `gltf` crate): meshes (indexed or not, any index type, sparse
//! accessors, strips and fans converted to lists), the node hierarchy (TRS or matrix),
//! metallic-roughness materials with KHR_materials_transmission / _ior / _emissive_strength,
//! base-colour and normal textures with their samplers, vertex colours. Skins, morph targets
//! and animations are not evaluated: the rest pose is loaded and one warning is logged.
//!
//! Every accessor is bounds-checked against its buffer view before it is read, so a
//! malformed file gives an error naming the accessor instead of a panic.
//!
//! This file loads a file and spawns what it holds; `accessors.rs` checks the accessors
//! the `gltf` crate would read past, `importer.rs` converts meshes, materials, textures
//! and nodes into the engine's assets.

mod accessors;
mod importer;

use accessors::{check_accessors, check_attribute_types, check_shared_views_without_stride, check_texture_coordinates};
pub use importer::GltfStats;
use importer::Importer;

use super::gltf_check::{self, Findings};
use super::Assets;
use crate::components::{Light, LightKind, Material, MeshHandle, Mobility, Name, Parent, Transform};
use crate::error::{EngineError, Result};
use glam::Mat4;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// One node of the imported hierarchy. `primitives` are drawn with the node's transform.
#[derive(Clone, Debug)]
pub struct GltfNode {
    pub name: String,
    pub local: Transform,
    pub parent: Option<usize>,
    pub primitives: Vec<(MeshHandle, Material)>,
    /// KHR_lights_punctual light attached to the node.
    pub light: Option<Light>,
}

#[derive(Clone, Debug)]
pub struct GltfScene {
    pub path: PathBuf,
    pub nodes: Vec<GltfNode>,
    pub stats: GltfStats,
}

impl GltfScene {
    /// Bounds of all primitives, in the file's root space.
    pub fn bounds(&self, assets: &Assets) -> super::Aabb {
        let mut world = vec![Mat4::IDENTITY; self.nodes.len()];
        let mut out = super::Aabb::EMPTY;
        for (i, node) in self.nodes.iter().enumerate() {
            // Parents precede children in `nodes` (depth-first order).
            let parent = node.parent.map(|p| world[p]).unwrap_or(Mat4::IDENTITY);
            world[i] = parent * node.local.matrix();
            for (mesh, _) in &node.primitives {
                out = out.union(&assets.mesh(*mesh).bounds.transformed(&world[i]));
            }
        }
        out
    }
}

fn err(path: &Path, message: impl Into<String>) -> EngineError {
    EngineError::Gltf {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

/// Loads a `.gltf` or `.glb` file, adding its meshes and textures to `assets`.
pub fn load_gltf(path: &Path, assets: &mut Assets) -> Result<GltfScene> {
    let bytes = crate::files::read_asset_file(path)?;
    load_gltf_from_slice(path, &bytes, assets)
}

/// As [`load_gltf`], from bytes already in memory; `path` names the file in errors and
/// is the base for relative URIs. Warnings are logged; any error fails the load, and
/// the message lists every error in the file.
pub fn load_gltf_from_slice(path: &Path, bytes: &[u8], assets: &mut Assets) -> Result<GltfScene> {
    let GltfImport { scene, findings } = import_gltf(path, bytes, assets);
    for warning in findings.warnings() {
        log::warn!("{}: {warning}", path.display());
    }
    let errors: Vec<String> = findings.errors().map(ToString::to_string).collect();
    match (scene, errors.len()) {
        (Some(scene), 0) => Ok(scene),
        (_, 1) => Err(err(path, errors[0].clone())),
        (_, n) => Err(err(path, format!("{n} errors:\n  {}", errors.join("\n  ")))),
    }
}

/// What [`import_gltf`] found: the scene, unless there were errors, and every finding.
pub struct GltfImport {
    pub scene: Option<GltfScene>,
    pub findings: Findings,
}

/// Checks the whole file ([`super::gltf_check`]) and imports it when no error was found.
/// Never fails: every problem is a finding.
pub fn import_gltf(path: &Path, bytes: &[u8], assets: &mut Assets) -> GltfImport {
    let mut findings = Findings::default();
    let scene = import_checked(path, bytes, assets, &mut findings);
    GltfImport {
        scene: scene.filter(|_| !findings.has_errors()),
        findings,
    }
}

fn import_checked(path: &Path, bytes: &[u8], assets: &mut Assets, findings: &mut Findings) -> Option<GltfScene> {
    let base = path.parent().unwrap_or(Path::new("."));
    gltf_check::check_glb_header(bytes, findings);
    if findings.has_errors() {
        return None;
    }
    let gltf::Gltf { document, blob } = match gltf::Gltf::from_slice_without_validation(bytes) {
        Ok(g) => g,
        Err(e) => {
            gltf_check::parse_failure(&e.to_string(), findings);
            return None;
        }
    };
    let json = document.into_json();
    let references_sound = gltf_check::check_json(&json, findings);
    let buffers = gltf_check::load_buffers(&json, base, blob, findings);
    if !references_sound {
        return None;
    }
    if json.scene.is_none() && json.scenes.is_empty() && !json.nodes.is_empty() {
        findings.add(
            "NO_SCENE",
            "",
            "the file has no `scene` or `scenes`: every root node is imported",
        );
    }
    let document = gltf::Document::from_json_without_validation(json);
    check_accessors(&document, &buffers, findings);
    check_attribute_types(&document, findings);
    check_shared_views_without_stride(&document, findings);
    check_texture_coordinates(&document, findings);
    if findings.has_errors() {
        return None;
    }
    let buffers: Vec<gltf::buffer::Data> = buffers
        .into_iter()
        .map(|b| gltf::buffer::Data(b.unwrap_or_default()))
        .collect();

    let mut importer = Importer {
        path,
        base,
        buffers: &buffers,
        assets,
        textures: HashMap::new(),
        stats: GltfStats::default(),
        findings,
    };
    importer.stats.meshes = document.meshes().count();
    importer.stats.materials = document.materials().count();
    importer.stats.textures = document.textures().count();
    importer.stats.images = document.images().count();
    importer.stats.skins = document.skins().count();
    importer.stats.animations = document.animations().count();
    importer.stats.cameras = document.cameras().count();
    importer.stats.lights = document.lights().map(|l| l.count()).unwrap_or(0);
    if importer.stats.skins > 0 {
        importer.findings.add(
            "UNSUPPORTED_FEATURE",
            "/skins",
            "skins are not evaluated: the rest pose is drawn",
        );
    }
    if importer.stats.animations > 0 {
        importer.findings.add(
            "UNSUPPORTED_FEATURE",
            "/animations",
            "animations are not played: the rest pose is drawn",
        );
    }

    // Meshes first (each glTF mesh may be instanced by several nodes).
    let meshes: Vec<Vec<(MeshHandle, Material)>> = document.meshes().map(|mesh| importer.mesh(&mesh)).collect();
    let stats = importer.stats;
    if findings.has_errors() {
        return None;
    }

    // Hierarchy: the default scene, else the first, else every root node. The node
    // graph is a forest (checked above), so the walk reaches each node once.
    let roots: Vec<gltf::Node> = match document.default_scene().or_else(|| document.scenes().next()) {
        Some(scene) => scene.nodes().collect(),
        None => {
            let mut is_child = vec![false; document.nodes().count()];
            for n in document.nodes() {
                for c in n.children() {
                    is_child[c.index()] = true;
                }
            }
            document.nodes().filter(|n| !is_child[n.index()]).collect()
        }
    };
    let mut nodes = Vec::new();
    let mut stack: Vec<(gltf::Node, Option<usize>)> = roots.into_iter().rev().map(|n| (n, None)).collect();
    while let Some((node, parent)) = stack.pop() {
        let local = match node.transform() {
            gltf::scene::Transform::Matrix { matrix } => Transform::from_matrix(Mat4::from_cols_array_2d(&matrix)),
            gltf::scene::Transform::Decomposed {
                translation,
                rotation,
                scale,
            } => Transform {
                translation: translation.into(),
                rotation: glam::Quat::from_array(rotation).normalize(),
                scale: scale.into(),
            },
        };
        let primitives = node.mesh().map(|m| meshes[m.index()].clone()).unwrap_or_default();
        let light = node.light().map(|l| punctual_light(&l));
        let index = nodes.len();
        nodes.push(GltfNode {
            light,
            name: node
                .name()
                .map(str::to_owned)
                .unwrap_or_else(|| format!("node{}", node.index())),
            local,
            parent,
            primitives,
        });
        for child in node.children().collect::<Vec<_>>().into_iter().rev() {
            stack.push((child, Some(index)));
        }
    }
    let mut stats = stats;
    stats.nodes = nodes.len();
    Some(GltfScene {
        path: path.to_path_buf(),
        nodes,
        stats,
    })
}

/// KHR_lights_punctual → engine light. A light without a range reaches "infinitely"
/// far in glTF; the engine's smooth window needs a finite one, so it gets the distance
/// at which inverse-square falloff has dropped the intensity below 1/1000 of a unit.
fn punctual_light(l: &gltf::khr_lights_punctual::Light) -> Light {
    use gltf::khr_lights_punctual::Kind;
    let range = l.range().unwrap_or_else(|| (l.intensity().max(1e-3) * 1000.0).sqrt());
    let kind = match l.kind() {
        Kind::Directional => LightKind::Directional,
        Kind::Point => LightKind::Point { range },
        Kind::Spot {
            inner_cone_angle,
            outer_cone_angle,
        } => LightKind::Spot {
            range,
            inner_deg: inner_cone_angle.to_degrees(),
            outer_deg: outer_cone_angle.to_degrees(),
        },
    };
    Light {
        kind,
        color: l.color(),
        intensity: l.intensity(),
        softness: 1.0,
        lc_shadows: true,
    }
}

/// Spawns the imported hierarchy under `root`: one entity per node (Name, Transform,
/// Parent, and Light if it has one) and one child entity per primitive (MeshHandle,
/// Material, DrawBounds, Mobility).
pub fn spawn_gltf(
    world: &mut hecs::World,
    assets: &Assets,
    scene: &GltfScene,
    root: hecs::Entity,
    mobility: Mobility,
) -> Vec<hecs::Entity> {
    let mut entities = Vec::with_capacity(scene.nodes.len());
    let mut spawned = Vec::new();
    for node in &scene.nodes {
        let parent = node.parent.map(|p| entities[p]).unwrap_or(root);
        let e = world.spawn((Name(node.name.clone()), node.local, Parent(parent), mobility));
        if let Some(light) = node.light {
            world.insert_one(e, light).expect("entity just spawned");
        }
        entities.push(e);
        spawned.push(e);
        for (i, (mesh, material)) in node.primitives.iter().enumerate() {
            spawned.push(world.spawn((
                Name(format!("{}/{}", node.name, i)),
                Transform::IDENTITY,
                Parent(e),
                *mesh,
                material.clone(),
                crate::components::DrawBounds::new(assets.mesh(*mesh).bounds),
                mobility,
            )));
        }
    }
    spawned
}
