//! Scenes: the RON file format, loading it into a `hecs::World` plus assets, and the
//! summary `game inspect` prints.
//!
//! A scene file is a list of entities; each may carry a mesh (a glTF file, by path
//! relative to the scene file, or a built-in primitive), a material override, a light
//! and a camera. Unknown fields are errors (so a typo is never silently dropped), and
//! syntax errors report the file, line and column. See `assets/scenes/default.ron`.

use crate::assets::gltf_import::{load_gltf, load_gltf_from_slice, spawn_gltf, GltfStats};
use crate::assets::primitives::Primitive;
use crate::assets::{Aabb, Assets, SamplerDesc, TextureData};
use crate::camera_path::CameraPath;
use crate::components::*;
use crate::error::{EngineError, Result};
use crate::settings::RenderSettings;
use crate::systems::propagate_transforms;
use glam::{EulerRot, Quat, Vec3};
use hecs::{Entity, World};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    #[serde(default)]
    pub settings: RenderSettings,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub entities: Vec<EntityDesc>,
    /// Scripted camera paths (`game play --path NAME`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub camera_paths: Vec<CameraPath>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EntityDesc {
    pub name: String,
    /// Name of an earlier entity whose transform this one is relative to.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub parent: Option<String>,
    #[serde(default)]
    pub transform: TransformDesc,
    #[serde(default)]
    pub mobility: Mobility,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mesh: Option<MeshSource>,
    /// Overrides applied field by field on top of the mesh's own material(s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub material: Option<MaterialDesc>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub light: Option<LightDesc>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub camera: Option<CameraDesc>,
    /// A local-cubemap probe whose proxy box is this entity's transform applied to the
    /// unit cube (translation = centre, rotation, scale = size).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub probe: Option<ProbeDesc>,
    /// Name of the probe this entity's lookups use alone (instead of blending).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub probe_pin: Option<String>,
    /// `Boundary` (default for static entities: baked into LC shadows) or `Interior`
    /// (not baked: casts shadow-map shadows). Dynamic entities are always `Interior`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shadow_role: Option<ShadowRole>,
    /// Constant rotation about a world axis (e.g. a sun sweeping the sky).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spin: Option<Spin>,
    /// This entity's surface is a planar reflector (plane: its position and +Y axis).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub planar_reflector: Option<PlanarReflector>,
    /// Moves around a closed loop of waypoints (dynamic entities only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub path: Option<PathFollow>,
    /// Bobs up and down (dynamic entities only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bob: Option<Bob>,
    /// Time of day: this directional light follows the sun's arc.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub day_cycle: Option<DayCycle>,
    /// The player collects this entity by coming within `radius` metres.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub collectible: Option<Collectible>,
}

impl EntityDesc {
    /// An entity with only a name: static, at the origin, no components.
    pub fn new(name: &str) -> EntityDesc {
        EntityDesc {
            name: name.to_string(),
            parent: None,
            transform: TransformDesc::default(),
            mobility: Mobility::default(),
            mesh: None,
            material: None,
            light: None,
            camera: None,
            probe: None,
            probe_pin: None,
            shadow_role: None,
            spin: None,
            planar_reflector: None,
            path: None,
            bob: None,
            day_cycle: None,
            collectible: None,
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProbeDesc {
    /// World position the cube is baked from (C); the proxy box centre when omitted.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bake_point: Option<[f32; 3]>,
    /// Where the probe applies; the proxy box grown by `blend_margin` when omitted.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub influence: Option<BoxDesc>,
    /// Metres inside the influence faces over which the weight falls from 1 to 0.
    #[serde(default = "default_blend_margin")]
    pub blend_margin: f32,
    /// Face size in texels: a power of two in 8..=1024.
    #[serde(default = "default_probe_resolution")]
    pub resolution: u32,
    /// Radiance mips (level k for roughness k/(mips-1)); default down to 4x4 texels.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mips: Option<u32>,
    /// Entities (with their children) left out of this probe's bake.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub hide: Vec<String>,
}

fn default_blend_margin() -> f32 {
    0.5
}
fn default_probe_resolution() -> u32 {
    128
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxDesc {
    pub center: [f32; 3],
    pub size: [f32; 3],
    #[serde(default)]
    pub rotation_deg: [f32; 3],
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum MeshSource {
    /// A glTF/GLB file, relative to the scene file.
    Gltf(String),
    Primitive(Primitive),
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TransformDesc {
    pub translation: [f32; 3],
    /// Euler angles in degrees: (pitch about X, yaw about Y, roll about Z), applied as
    /// yaw * pitch * roll.
    pub rotation_deg: [f32; 3],
    pub scale: [f32; 3],
    /// If set, replaces `rotation_deg` so the entity's -Z axis points at this point.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub look_at: Option<[f32; 3]>,
}

impl Default for TransformDesc {
    fn default() -> Self {
        TransformDesc {
            translation: [0.0; 3],
            rotation_deg: [0.0; 3],
            scale: [1.0; 3],
            look_at: None,
        }
    }
}

impl TransformDesc {
    pub fn to_transform(&self) -> Transform {
        let translation = Vec3::from(self.translation);
        let rotation = match self.look_at {
            Some(target) => Transform::looking_at(translation, target.into(), Vec3::Y).rotation,
            None => {
                let [p, y, r] = self.rotation_deg.map(f32::to_radians);
                Quat::from_euler(EulerRot::YXZ, y, p, r)
            }
        };
        Transform {
            translation,
            rotation,
            scale: self.scale.into(),
        }
    }
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MaterialDesc {
    /// Linear RGBA.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub base_color: Option<[f32; 4]>,
    /// PNG/JPEG, relative to the scene file.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub base_color_texture: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub metallic: Option<f32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub roughness: Option<f32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub emissive: Option<[f32; 3]>,
    /// PNG/JPEG multiplied by `emissive`, relative to the scene file.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub emissive_texture: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub transmission: Option<f32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ior: Option<f32>,
    /// IOR spread between red and blue (per-channel refraction).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dispersion: Option<f32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub double_sided: Option<bool>,
    /// Metres per texture repeat of world-aligned texture coordinates (walls, floors:
    /// the texture keeps its size whatever the entity's scale).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub world_uv: Option<f32>,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LightDesc {
    pub kind: LightKind,
    #[serde(default = "white")]
    pub color: [f32; 3],
    pub intensity: f32,
    /// LC shadow softness, transmittance mips per metre (0: hard).
    #[serde(default = "default_softness")]
    pub softness: f32,
    /// LC shadows for this light (default true; say false for a lamp inside the room).
    #[serde(default = "yes")]
    pub lc_shadows: bool,
}

fn yes() -> bool {
    true
}

fn default_softness() -> f32 {
    1.0
}

fn white() -> [f32; 3] {
    [1.0; 3]
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CameraDesc {
    pub fov_y_deg: f32,
    pub near: f32,
    pub far: f32,
}

impl Default for CameraDesc {
    fn default() -> Self {
        CameraDesc {
            fov_y_deg: 60.0,
            near: 0.05,
            far: 200.0,
        }
    }
}

/// The material a built-in primitive gets before overrides: a neutral dielectric (the
/// glTF default material is fully metallic, which looks black without an environment).
pub fn primitive_material() -> Material {
    Material {
        metallic: 0.0,
        roughness: 0.6,
        ..Material::default()
    }
}

/// A loaded scene: the world, its assets, and the render settings from the file.
pub struct Scene {
    pub path: PathBuf,
    pub world: World,
    pub assets: Assets,
    pub settings: RenderSettings,
    /// Per glTF file referenced: what it contained (for `inspect`).
    pub gltf_stats: Vec<(PathBuf, GltfStats)>,
    pub camera_paths: Vec<CameraPath>,
}

/// The default demo scene shipped with the engine.
pub fn default_scene_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenes/default.ron")
}

fn scene_err(path: &Path, message: impl Into<String>) -> EngineError {
    EngineError::Scene {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

/// Parses scene text; `path` names the file in errors.
pub fn parse_scene(path: &Path, text: &str) -> Result<SceneFile> {
    ron::Options::default()
        .from_str::<SceneFile>(text)
        .map_err(|e| EngineError::SceneSyntax {
            path: path.to_path_buf(),
            line: e.span.start.line,
            column: e.span.start.col,
            message: e.code.to_string(),
        })
}

fn check_finite(path: &Path, entity: &str, what: &str, values: &[f32]) -> Result<()> {
    if values.iter().any(|v| !v.is_finite()) {
        return Err(scene_err(
            path,
            format!("entity `{entity}`: {what} {values:?} is not finite"),
        ));
    }
    Ok(())
}

impl Scene {
    pub fn load(path: &Path) -> Result<Scene> {
        Scene::from_bytes(path, &crate::assets::read_asset_file(path)?)
    }

    /// Parses and builds a scene from the bytes of a scene file; `path` names it in
    /// errors and is the base of its relative paths. (The scene fuzz target's entry.)
    pub fn from_bytes(path: &Path, bytes: &[u8]) -> Result<Scene> {
        let text = std::str::from_utf8(bytes).map_err(|e| {
            EngineError::io(
                path,
                std::io::Error::new(std::io::ErrorKind::InvalidData, format!("not UTF-8 text: {e}")),
            )
        })?;
        let file = parse_scene(path, text)?;
        Scene::from_file(path, &file)
    }

    /// Builds the world from a parsed scene file; `path` is the base for relative paths.
    pub fn from_file(path: &Path, file: &SceneFile) -> Result<Scene> {
        let base = path.parent().unwrap_or(Path::new("."));
        let mut world = World::new();
        let mut assets = Assets::default();
        let mut gltf_stats = Vec::new();
        let mut by_name: HashMap<&str, Entity> = HashMap::new();
        let mut primitive_meshes: HashMap<Primitive, MeshHandle> = HashMap::new();
        let mut texture_files: HashMap<PathBuf, TextureHandle> = HashMap::new();
        let mut gltf_files: HashMap<PathBuf, crate::assets::gltf_import::GltfScene> = HashMap::new();

        for desc in &file.entities {
            let name = desc.name.as_str();
            let t = &desc.transform;
            check_finite(path, name, "translation", &t.translation)?;
            check_finite(path, name, "rotation_deg", &t.rotation_deg)?;
            check_finite(path, name, "scale", &t.scale)?;
            if t.scale.contains(&0.0) {
                return Err(scene_err(
                    path,
                    format!("entity `{name}`: scale {:?} has a zero component", t.scale),
                ));
            }
            if by_name.contains_key(name) {
                return Err(scene_err(path, format!("entity name `{name}` is used twice")));
            }

            let e = world.spawn((Name(desc.name.clone()), t.to_transform(), desc.mobility));
            by_name.insert(name, e);
            if let Some(parent) = &desc.parent {
                let p = *by_name.get(parent.as_str()).ok_or_else(|| {
                    scene_err(
                        path,
                        format!("entity `{name}`: parent `{parent}` is not an earlier entity"),
                    )
                })?;
                world.insert_one(e, Parent(p)).expect("entity just spawned");
            }

            let mut override_material = |base_material: &Material, assets: &mut Assets| -> Result<Material> {
                let mut m = base_material.clone();
                if let Some(o) = &desc.material {
                    apply_material_desc(path, base, name, o, &mut m, assets, &mut texture_files)?;
                }
                Ok(m)
            };

            match &desc.mesh {
                Some(MeshSource::Primitive(p)) => {
                    let mesh = *primitive_meshes.entry(*p).or_insert_with(|| assets.add_mesh(p.mesh()));
                    let material = override_material(&primitive_material(), &mut assets)?;
                    world.insert(e, (mesh, material)).expect("entity just spawned");
                }
                Some(MeshSource::Gltf(rel)) => {
                    let file = base.join(rel);
                    // Each file is loaded once; further entities instance the same meshes.
                    let gltf = match gltf_files.get(&file) {
                        Some(g) => g,
                        None => {
                            let g = load_gltf(&file, &mut assets)
                                .map_err(|err| scene_err(path, format!("entity `{name}`: {err}")))?;
                            gltf_stats.push((file.clone(), g.stats.clone()));
                            gltf_files.entry(file.clone()).or_insert(g)
                        }
                    };
                    let spawned = spawn_gltf(&mut world, gltf, e, desc.mobility);
                    // Overrides apply on top of each primitive's own material.
                    if desc.material.is_some() {
                        for s in spawned {
                            let current = world.get::<&Material>(s).ok().map(|m| (*m).clone());
                            if let Some(current) = current {
                                let m = override_material(&current, &mut assets)?;
                                world.insert_one(s, m).expect("entity just spawned");
                            }
                        }
                    }
                }
                None => {
                    if desc.material.is_some() {
                        return Err(scene_err(path, format!("entity `{name}`: has a material but no mesh")));
                    }
                }
            }

            if let Some(l) = &desc.light {
                check_light(path, name, l)?;
                world
                    .insert_one(
                        e,
                        Light {
                            kind: l.kind,
                            color: l.color,
                            intensity: l.intensity,
                            softness: l.softness,
                            lc_shadows: l.lc_shadows,
                        },
                    )
                    .expect("entity just spawned");
            }
            if let Some(r) = desc.planar_reflector {
                if !(r.resolution_scale > 0.0 && r.resolution_scale <= 2.0) {
                    return Err(scene_err(
                        path,
                        format!(
                            "entity `{name}`: planar resolution_scale {} must be in (0, 2]",
                            r.resolution_scale
                        ),
                    ));
                }
                world.insert_one(e, r).expect("entity just spawned");
            }
            if let Some(spin) = desc.spin {
                check_finite(path, name, "spin axis", &spin.axis)?;
                check_finite(path, name, "spin rate", &[spin.deg_per_second])?;
                if Vec3::from(spin.axis).length_squared() < 1e-12 {
                    return Err(scene_err(path, format!("entity `{name}`: spin axis is zero")));
                }
                world.insert_one(e, spin).expect("entity just spawned");
            }
            add_motion(path, desc, &mut world, e)?;
            if let Some(c) = &desc.camera {
                if !(c.fov_y_deg > 0.0 && c.fov_y_deg < 180.0 && c.near > 0.0 && c.far > c.near) {
                    return Err(scene_err(
                        path,
                        format!("entity `{name}`: camera needs 0 < fov_y_deg < 180 and 0 < near < far, got {c:?}"),
                    ));
                }
                world
                    .insert_one(
                        e,
                        Camera {
                            name: desc.name.clone(),
                            fov_y_deg: c.fov_y_deg,
                            near: c.near,
                            far: c.far,
                        },
                    )
                    .expect("entity just spawned");
            }
        }
        propagate_transforms(&mut world);
        // Shadow roles: inherited by a glTF entity's children.
        for desc in &file.entities {
            if desc.mobility == Mobility::Dynamic && desc.shadow_role == Some(ShadowRole::Boundary) {
                return Err(scene_err(
                    path,
                    format!("entity `{}`: a dynamic entity cannot be a shadow boundary", desc.name),
                ));
            }
            let role = ShadowRole::of(desc.mobility, desc.shadow_role);
            for e in with_descendants(&world, by_name[desc.name.as_str()]) {
                world.insert_one(e, role).expect("entity exists");
            }
        }
        add_probes(path, file, &mut world, &by_name)?;
        warn_lights_inside_probes(path, &world);
        check_limits(path, &world, &assets)?;
        let mut names = std::collections::HashSet::new();
        for p in &file.camera_paths {
            if let Some(problem) = p.problem() {
                return Err(scene_err(path, problem));
            }
            if !names.insert(p.name.as_str()) {
                return Err(scene_err(path, format!("camera path name `{}` is used twice", p.name)));
            }
        }
        // Place animated entities where their animation starts (the sun at its hour).
        crate::systems::animate(&mut world, 0.0);
        propagate_transforms(&mut world);
        Ok(Scene {
            path: path.to_path_buf(),
            world,
            assets,
            settings: file.settings,
            gltf_stats,
            camera_paths: file.camera_paths.clone(),
        })
    }

    /// A scene holding one glTF file, framed by an automatic camera ("auto") and lit by a
    /// default directional light from above-front-left: for `game render --gltf`.
    pub fn from_gltf(path: &Path) -> Result<Scene> {
        Scene::from_gltf_bytes(path, &crate::assets::read_asset_file(path)?)
    }

    /// [`Scene::from_gltf`] from the bytes of a glTF or GLB file (the glTF fuzz target's
    /// entry: parsing, buffers, accessors, import, the node hierarchy and its bounds).
    pub fn from_gltf_bytes(path: &Path, bytes: &[u8]) -> Result<Scene> {
        let mut world = World::new();
        let mut assets = Assets::default();
        let gltf = load_gltf_from_slice(path, bytes, &mut assets)?;
        let root = world.spawn((Name("model".into()), Transform::IDENTITY, Mobility::Static));
        spawn_gltf(&mut world, &gltf, root, Mobility::Static);
        let bounds = gltf.bounds(&assets);
        world.spawn((
            Name("sun".into()),
            Transform::looking_at(Vec3::new(-1.0, 2.0, 1.5), Vec3::ZERO, Vec3::Y),
            Light {
                kind: LightKind::Directional,
                color: [1.0, 0.97, 0.92],
                intensity: 3.0,
                softness: 1.0,
                lc_shadows: true,
            },
        ));
        let camera = Camera {
            name: "auto".into(),
            fov_y_deg: 45.0,
            near: 0.01,
            far: 100.0,
        };
        let transform = framing_transform(&bounds, &camera, 1.0);
        let far = (transform.translation - bounds.center()).length() * 4.0 + 1.0;
        world.spawn((
            Name("auto".into()),
            transform,
            Camera {
                near: far * 1e-4,
                far,
                ..camera
            },
        ));
        propagate_transforms(&mut world);
        Ok(Scene {
            path: path.to_path_buf(),
            world,
            assets,
            settings: RenderSettings::default(),
            gltf_stats: vec![(path.to_path_buf(), gltf.stats)],
            camera_paths: Vec::new(),
        })
    }

    /// Finds a camera by name, or the first camera when `name` is None.
    pub fn camera(&self, name: Option<&str>) -> Option<Entity> {
        let mut q = self.world.query::<(Entity, &Camera)>();
        let mut it = q.iter();
        match name {
            Some(n) => it.find(|(_, c)| c.name == n).map(|(e, _)| e),
            None => it.next().map(|(e, _)| e),
        }
    }

    pub fn camera_names(&self) -> Vec<String> {
        self.world.query::<&Camera>().iter().map(|c| c.name.clone()).collect()
    }

    /// World-space bounds of every mesh entity.
    pub fn bounds(&self) -> Aabb {
        crate::render::scene_bounds(&self.world, &self.assets)
    }

    /// Splits every triangle of the static entities' meshes into 4^`levels` (benchmarks
    /// of cost against triangle count). Returns the static triangle count after.
    pub fn subdivide_static_meshes(&mut self, levels: u32) -> usize {
        let mut handles: Vec<MeshHandle> = self
            .world
            .query::<(&MeshHandle, &Mobility)>()
            .iter()
            .filter(|(_, m)| **m == Mobility::Static)
            .map(|(h, _)| *h)
            .collect();
        handles.sort();
        handles.dedup();
        for h in &handles {
            for _ in 0..levels {
                let finer = self.assets.mesh(*h).subdivided();
                self.assets.meshes[h.0 as usize] = finer;
            }
        }
        self.world
            .query::<(&MeshHandle, &Mobility)>()
            .iter()
            .filter(|(_, m)| **m == Mobility::Static)
            .map(|(h, _)| self.assets.mesh(*h).triangle_count())
            .sum()
    }

    /// Counts for `game inspect`, in print order.
    pub fn summary(&self) -> Vec<(&'static str, usize)> {
        let w = &self.world;
        let mesh_entities: Vec<MeshHandle> = w.query::<&MeshHandle>().iter().copied().collect();
        let triangles: usize = mesh_entities
            .iter()
            .map(|m| self.assets.mesh(*m).triangle_count())
            .sum();
        let mut materials: Vec<Material> = Vec::new();
        for m in w.query::<&Material>().iter() {
            if !materials.contains(m) {
                materials.push(m.clone());
            }
        }
        let gltf_meshes: usize = self.gltf_stats.iter().map(|(_, s)| s.meshes).sum();
        let primitive_sources = {
            let mut distinct: Vec<MeshHandle> = mesh_entities.clone();
            distinct.sort();
            distinct.dedup();
            distinct.len()
                - self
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
            ("textures", self.assets.textures.len()),
            ("lights", w.query::<&Light>().iter().count()),
            ("cameras", w.query::<&Camera>().iter().count()),
            ("static", mobility(Mobility::Static)),
            ("dynamic", mobility(Mobility::Dynamic)),
            ("probes", w.query::<&ReflectionProbe>().iter().count()),
            ("planar_reflectors", w.query::<&PlanarReflector>().iter().count()),
        ]
    }
}

/// Checks and attaches the animation and gameplay components of one entity.
fn add_motion(path: &Path, desc: &EntityDesc, world: &mut World, e: Entity) -> Result<()> {
    let name = desc.name.as_str();
    let dynamic_only = |what: &str| -> Result<()> {
        if desc.mobility == Mobility::Static {
            return Err(scene_err(
                path,
                format!("entity `{name}`: `{what}` moves the entity, so it must be `mobility: Dynamic`"),
            ));
        }
        Ok(())
    };
    if let Some(p) = &desc.path {
        dynamic_only("path")?;
        for point in &p.points {
            check_finite(path, name, "path point", point)?;
        }
        if p.points.len() < 2 || !(p.speed.is_finite() && p.speed >= 0.0) || p.length() <= 0.0 {
            return Err(scene_err(
                path,
                format!(
                    "entity `{name}`: a path needs two or more distinct points and a speed >= 0 (got {} points, speed {})",
                    p.points.len(),
                    p.speed
                ),
            ));
        }
        world.insert_one(e, p.clone()).expect("entity just spawned");
    }
    if let Some(b) = desc.bob {
        dynamic_only("bob")?;
        check_finite(path, name, "bob", &[b.height, b.period_s, b.phase_s])?;
        if b.period_s <= 0.0 {
            return Err(scene_err(
                path,
                format!("entity `{name}`: bob period_s {} must be > 0", b.period_s),
            ));
        }
        world.insert_one(e, b).expect("entity just spawned");
    }
    if let Some(d) = desc.day_cycle {
        check_finite(
            path,
            name,
            "day_cycle",
            &[
                d.hour,
                d.seconds_per_hour,
                d.noon_azimuth_deg,
                d.noon_elevation_deg,
                d.sunrise,
                d.sunset,
            ],
        )?;
        if !matches!(desc.light.map(|l| l.kind), Some(LightKind::Directional)) {
            return Err(scene_err(
                path,
                format!("entity `{name}`: day_cycle needs a Directional light on the entity"),
            ));
        }
        if !(0.0 <= d.sunrise && d.sunrise < d.sunset && d.sunset <= 24.0) || d.seconds_per_hour < 0.0 {
            return Err(scene_err(
                path,
                format!(
                    "entity `{name}`: day_cycle needs 0 <= sunrise < sunset <= 24 and seconds_per_hour >= 0 (got {}..{}, {})",
                    d.sunrise, d.sunset, d.seconds_per_hour
                ),
            ));
        }
        if !(0.0..=90.0).contains(&d.noon_elevation_deg) {
            return Err(scene_err(
                path,
                format!(
                    "entity `{name}`: noon_elevation_deg {} is outside [0, 90]",
                    d.noon_elevation_deg
                ),
            ));
        }
        let mut d = d;
        d.advance(0.0); // bring the start hour into daylight
        world.insert_one(e, d).expect("entity just spawned");
    }
    if let Some(c) = desc.collectible {
        if !(c.radius.is_finite() && c.radius > 0.0) {
            return Err(scene_err(
                path,
                format!("entity `{name}`: collectible radius {} must be > 0", c.radius),
            ));
        }
        world.insert_one(e, c).expect("entity just spawned");
    }
    Ok(())
}

/// A camera transform that frames `bounds` (its bounding sphere fills the vertical field
/// of view), looking from the front-right and slightly above.
pub fn framing_transform(bounds: &Aabb, camera: &Camera, aspect: f32) -> Transform {
    let (center, radius) = if bounds.is_empty() {
        (Vec3::ZERO, 1.0)
    } else {
        (bounds.center(), ((bounds.max - bounds.min).length() * 0.5).max(1e-3))
    };
    let half_fov =
        (camera.fov_y_deg.to_radians() * 0.5).min((camera.fov_y_deg.to_radians() * 0.5 * aspect).atan().max(1e-3));
    let distance = radius / half_fov.sin() * 1.05;
    let dir = Vec3::new(0.6, 0.45, 1.0).normalize();
    Transform::looking_at(center + dir * distance, center, Vec3::Y)
}

/// `root` and every entity below it in the hierarchy.
pub fn with_descendants(world: &World, root: Entity) -> Vec<Entity> {
    let links: Vec<(Entity, Entity)> = world
        .query::<(Entity, &Parent)>()
        .iter()
        .map(|(e, p)| (e, p.0))
        .collect();
    let mut out = vec![root];
    let mut i = 0;
    while i < out.len() {
        let parent = out[i];
        for (child, p) in &links {
            if *p == parent && !out.contains(child) {
                out.push(*child);
            }
        }
        i += 1;
    }
    out
}

/// Builds the probes (their boxes come from world transforms, so after propagation),
/// resolves `hide` and `probe_pin` names, and checks what a probe needs to be valid.
fn add_probes(path: &Path, file: &SceneFile, world: &mut World, by_name: &HashMap<&str, Entity>) -> Result<()> {
    let lookup = |who: &str, what: &str, name: &str| -> Result<Entity> {
        by_name.get(name).copied().ok_or_else(|| {
            scene_err(
                path,
                format!("entity `{who}`: {what} `{name}` is not an entity of the scene"),
            )
        })
    };
    let mut probes = 0;
    let mut first: Option<(String, u32, u32)> = None;
    for desc in &file.entities {
        let Some(p) = &desc.probe else { continue };
        let name = desc.name.as_str();
        let entity = by_name[name];
        let global = world.get::<&GlobalTransform>(entity).map(|g| g.0).unwrap_or_default();
        let (scale, rotation, center) = global.to_scale_rotation_translation();
        if scale.min_element() <= 0.0 {
            return Err(scene_err(
                path,
                format!("entity `{name}`: probe proxy box size {scale:?} must be positive"),
            ));
        }
        let proxy = OrientedBox {
            center,
            rotation,
            size: scale,
        };
        let influence = match &p.influence {
            Some(b) => {
                check_finite(path, name, "influence center", &b.center)?;
                check_finite(path, name, "influence size", &b.size)?;
                check_finite(path, name, "influence rotation_deg", &b.rotation_deg)?;
                if b.size.iter().any(|v| *v <= 0.0) {
                    return Err(scene_err(
                        path,
                        format!("entity `{name}`: influence size {:?} must be positive", b.size),
                    ));
                }
                let [px, py, pz] = b.rotation_deg.map(f32::to_radians);
                OrientedBox {
                    center: b.center.into(),
                    rotation: Quat::from_euler(EulerRot::YXZ, py, px, pz),
                    size: b.size.into(),
                }
            }
            // The proxy grown by the margin, so surfaces on the room's own boundary (its
            // floor and walls) get full weight.
            None => OrientedBox {
                size: proxy.size + Vec3::splat(2.0 * p.blend_margin.max(0.0)),
                ..proxy
            },
        };
        let bake_position = match p.bake_point {
            Some(c) => {
                check_finite(path, name, "bake_point", &c)?;
                Vec3::from(c)
            }
            None => center,
        };
        if !proxy.contains(bake_position) {
            return Err(scene_err(
                path,
                format!("entity `{name}`: bake_point {bake_position:?} is outside the probe's proxy box (centre {center:?}, size {scale:?})"),
            ));
        }
        if !(p.blend_margin.is_finite() && p.blend_margin >= 0.0) {
            return Err(scene_err(
                path,
                format!("entity `{name}`: blend_margin {} must be >= 0", p.blend_margin),
            ));
        }
        let res = p.resolution;
        if !(8..=1024).contains(&res) || !res.is_power_of_two() {
            return Err(scene_err(
                path,
                format!("entity `{name}`: probe resolution {res} must be a power of two in 8..=1024"),
            ));
        }
        let full_chain = crate::render::probes::full_chain(res);
        let mips = p.mips.unwrap_or(full_chain.saturating_sub(2).max(1));
        if mips == 0 || mips > full_chain {
            return Err(scene_err(
                path,
                format!("entity `{name}`: probe mips {mips} must be in 1..={full_chain} for resolution {res}"),
            ));
        }
        probes += 1;
        if probes > crate::render::uniforms::MAX_PROBES {
            return Err(scene_err(
                path,
                format!(
                    "entity `{name}`: probe {probes} of the scene; a scene holds at most {} probes",
                    crate::render::uniforms::MAX_PROBES
                ),
            ));
        }
        match &first {
            None => first = Some((name.to_string(), res, mips)),
            Some((other, r, m)) if (*r, *m) != (res, mips) => {
                return Err(scene_err(
                    path,
                    format!("entity `{name}`: probe resolution/mips {res}/{mips} differ from `{other}`'s {r}/{m}; all probes of a scene share them"),
                ));
            }
            Some(_) => {}
        }
        let mut hidden = Vec::new();
        for h in &p.hide {
            hidden.extend(with_descendants(world, lookup(name, "hidden entity", h)?));
        }
        let probe = ReflectionProbe {
            name: name.to_string(),
            bake_position,
            proxy,
            influence,
            blend_margin: p.blend_margin,
            resolution: res,
            mips,
            hidden,
        };
        world.insert_one(entity, probe).expect("entity exists");
    }
    for desc in &file.entities {
        let Some(pin) = &desc.probe_pin else { continue };
        let probe = lookup(&desc.name, "probe_pin", pin)?;
        if world.get::<&ReflectionProbe>(probe).is_err() {
            return Err(scene_err(
                path,
                format!("entity `{}`: probe_pin `{pin}` has no probe", desc.name),
            ));
        }
        for e in with_descendants(world, by_name[desc.name.as_str()]) {
            world.insert_one(e, PinnedProbe(probe)).expect("entity exists");
        }
    }
    Ok(())
}

/// LC shadows treat the room's boundary as lying between the light and the room; a point
/// or spot light inside a probe's proxy box is not shadowed by that probe. Say so once
/// per light at load.
fn warn_lights_inside_probes(path: &Path, world: &World) {
    let probes: Vec<ReflectionProbe> = world.query::<&ReflectionProbe>().iter().cloned().collect();
    for (name, light, global) in world.query::<(&Name, &Light, &GlobalTransform)>().iter() {
        if matches!(light.kind, LightKind::Directional) || !light.lc_shadows {
            continue;
        }
        let at = global.translation();
        for probe in probes.iter().filter(|p| p.proxy.contains(at)) {
            log::warn!(
                "{}: light `{}` at {at:?} is inside probe `{}`'s proxy box; LC shadows assume lights outside the boundary, so that probe does not shadow it (shadow maps still do); say `lc_shadows: false` on the light if that is meant",
                path.display(),
                name.0,
                probe.name
            );
        }
    }
}

/// Most entities and triangles a scene may hold: beyond these a load is refused with a
/// clear error rather than failing later in an allocation.
pub const MAX_ENTITIES: usize = 200_000;
pub const MAX_TRIANGLES: usize = 20_000_000;

fn check_limits(path: &Path, world: &World, assets: &Assets) -> Result<()> {
    let entities = world.len() as usize;
    if entities > MAX_ENTITIES {
        return Err(scene_err(
            path,
            format!("{entities} entities exceed the limit of {MAX_ENTITIES}"),
        ));
    }
    let triangles: usize = world
        .query::<&MeshHandle>()
        .iter()
        .map(|m| assets.mesh(*m).triangle_count())
        .sum();
    if triangles > MAX_TRIANGLES {
        return Err(scene_err(
            path,
            format!("{triangles} triangles exceed the limit of {MAX_TRIANGLES}"),
        ));
    }
    Ok(())
}

fn check_light(path: &Path, name: &str, l: &LightDesc) -> Result<()> {
    check_finite(path, name, "light color", &l.color)?;
    check_finite(path, name, "light intensity", &[l.intensity])?;
    if !(l.softness.is_finite() && l.softness >= 0.0) {
        return Err(scene_err(
            path,
            format!("entity `{name}`: light softness {} must be >= 0", l.softness),
        ));
    }
    if l.intensity < 0.0 || l.color.iter().any(|c| *c < 0.0) {
        return Err(scene_err(
            path,
            format!("entity `{name}`: light color and intensity must be >= 0"),
        ));
    }
    match l.kind {
        LightKind::Directional => {}
        LightKind::Point { range } => {
            if !(range > 0.0 && range.is_finite()) {
                return Err(scene_err(
                    path,
                    format!("entity `{name}`: point light range {range} must be > 0"),
                ));
            }
        }
        LightKind::Spot {
            range,
            inner_deg,
            outer_deg,
        } => {
            if !(range > 0.0 && range.is_finite()) {
                return Err(scene_err(
                    path,
                    format!("entity `{name}`: spot light range {range} must be > 0"),
                ));
            }
            if !(0.0 <= inner_deg && inner_deg < outer_deg && outer_deg < 90.0) {
                return Err(scene_err(
                    path,
                    format!("entity `{name}`: spot cone needs 0 <= inner_deg < outer_deg < 90, got {inner_deg}, {outer_deg}"),
                ));
            }
        }
    }
    Ok(())
}

fn apply_material_desc(
    path: &Path,
    base: &Path,
    name: &str,
    o: &MaterialDesc,
    m: &mut Material,
    assets: &mut Assets,
    texture_files: &mut HashMap<PathBuf, TextureHandle>,
) -> Result<()> {
    let unit = |what: &str, v: f32| -> Result<f32> {
        if (0.0..=1.0).contains(&v) {
            Ok(v)
        } else {
            Err(scene_err(
                path,
                format!("entity `{name}`: material {what} {v} is outside [0, 1]"),
            ))
        }
    };
    if let Some(c) = o.base_color {
        check_finite(path, name, "material base_color", &c)?;
        m.base_color = c;
    }
    if let Some(v) = o.metallic {
        m.metallic = unit("metallic", v)?;
    }
    if let Some(v) = o.roughness {
        m.roughness = unit("roughness", v)?;
    }
    if let Some(v) = o.transmission {
        m.transmission = unit("transmission", v)?;
    }
    if let Some(e) = o.emissive {
        check_finite(path, name, "material emissive", &e)?;
        m.emissive = e;
    }
    if let Some(tile) = o.world_uv {
        if !(tile > 0.0 && tile.is_finite()) {
            return Err(scene_err(
                path,
                format!("entity `{name}`: material world_uv {tile} must be a positive number of metres"),
            ));
        }
        m.world_uv_tile = tile;
    }
    if let Some(ior) = o.ior {
        if !(ior >= 1.0 && ior.is_finite()) {
            return Err(scene_err(
                path,
                format!("entity `{name}`: material ior {ior} must be >= 1"),
            ));
        }
        m.ior = ior;
    }
    if let Some(d) = o.dispersion {
        if !(0.0..=0.5).contains(&d) {
            return Err(scene_err(
                path,
                format!("entity `{name}`: material dispersion {d} is outside [0, 0.5]"),
            ));
        }
        m.dispersion = d;
    }
    if let Some(d) = o.double_sided {
        m.double_sided = d;
    }
    let mut texture = |rel: &String| {
        let file = base.join(rel);
        *texture_files.entry(file.clone()).or_insert_with(|| {
            assets.add_texture(TextureData::load_or_fallback(&file, true, SamplerDesc::GLTF_DEFAULT))
        })
    };
    if let Some(rel) = &o.base_color_texture {
        m.base_color_texture = Some(texture(rel));
    }
    if let Some(rel) = &o.emissive_texture {
        m.emissive_texture = Some(texture(rel));
    }
    Ok(())
}
