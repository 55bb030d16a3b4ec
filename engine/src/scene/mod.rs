//! Scenes: the RON file format (`format.rs`), building it into a `hecs::World` plus
//! assets with every check on the way (`build.rs`), and what a loaded scene offers:
//! its cameras, its bounds, a glTF file as a scene of its own.
//!
//! A scene file is a list of entities; each may carry a mesh (a glTF file, by path
//! relative to the scene file, or a built-in primitive), a material override, a light
//! and a camera, or place a part (another scene file's entities: `instances.rs`).
//! Unknown fields are errors (so a typo is never silently dropped), and syntax errors
//! report the file, line and column. See `assets/scenes/default.ron`.

mod build;
mod entity_parts;
mod format;
mod instances;
mod loaded;
mod probe_parts;
pub use crate::ranges;

pub use build::primitive_material;
pub use format::*;
pub use instances::MAX_INSTANCE_DEPTH;
pub(crate) use loaded::scene_err;
pub use loaded::{Scene, SceneRef, MAX_ENTITIES, MAX_TRIANGLES};

use crate::assets::gltf_import::{load_gltf_from_slice, spawn_gltf};
use crate::assets::{Aabb, Assets};
use crate::components::*;
use crate::error::{EngineError, Result};
use crate::hierarchy::propagate_transforms;
use crate::settings::RenderSettings;
use glam::Vec3;
use hecs::{Entity, World};
use std::path::{Path, PathBuf};

/// Where the shipped level lies in a checkout or an install of the game.
pub const DEFAULT_SCENE: &str = "assets/scenes/default.ron";

/// The shipped level: [`DEFAULT_SCENE`] in the current folder or the nearest folder above
/// it (so commands work from anywhere inside a checkout, tests from their crate's folder).
/// Outside one there is none, and the error says to name a scene: never the folder the
/// binary was built from.
pub fn default_scene_path() -> Result<PathBuf> {
    let here = std::env::current_dir().map_err(|e| EngineError::io(Path::new("."), e))?;
    here.ancestors()
        .map(|folder| folder.join(DEFAULT_SCENE))
        .find(|candidate| candidate.is_file())
        .ok_or_else(|| {
            scene_err(
                &here,
                format!("no scene named, and no {DEFAULT_SCENE} here or in a folder above: name a scene file"),
            )
        })
}

impl Scene {
    pub fn load(path: &Path) -> Result<Scene> {
        Scene::from_bytes(path, &crate::files::read_asset_file(path)?)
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

    /// A scene holding one glTF file, framed by an automatic camera ("auto") and lit by a
    /// default directional light from above-front-left: for `game render --gltf`.
    pub fn from_gltf(path: &Path) -> Result<Scene> {
        Scene::from_gltf_bytes(path, &crate::files::read_asset_file(path)?)
    }

    /// [`Scene::from_gltf`] from the bytes of a glTF or GLB file (the glTF fuzz target's
    /// entry: parsing, buffers, accessors, import, the node hierarchy and its bounds).
    pub fn from_gltf_bytes(path: &Path, bytes: &[u8]) -> Result<Scene> {
        let mut world = World::new();
        let mut assets = Assets::default();
        let gltf = load_gltf_from_slice(path, bytes, &mut assets)?;
        let root = world.spawn((Name("model".into()), Transform::IDENTITY, Mobility::Static));
        spawn_gltf(&mut world, &assets, &gltf, root, Mobility::Static);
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

    /// The camera path called `name`, or an error naming the scene and the paths it has.
    pub fn camera_path(&self, name: &str) -> crate::error::Result<&crate::camera_path::CameraPath> {
        self.camera_paths.iter().find(|p| p.name == name).ok_or_else(|| {
            let names: Vec<&str> = self.camera_paths.iter().map(|p| p.name.as_str()).collect();
            crate::error::EngineError::Scene {
                path: self.path.clone(),
                message: format!(
                    "no camera path named `{name}` (paths: {})",
                    if names.is_empty() {
                        "none".to_string()
                    } else {
                        names.join(", ")
                    }
                ),
            }
        })
    }

    pub fn camera_names(&self) -> Vec<String> {
        self.world.query::<&Camera>().iter().map(|c| c.name.clone()).collect()
    }

    /// World-space bounds of every mesh entity.
    pub fn bounds(&self) -> Aabb {
        world_bounds(&self.world, &self.assets)
    }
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

pub use crate::hierarchy::with_descendants;

/// World bounds of every mesh entity (a directional light's shadow frustum covers them).
pub fn world_bounds(world: &World, assets: &crate::assets::Assets) -> crate::assets::Aabb {
    let mut out = crate::assets::Aabb::EMPTY;
    for (mesh, global, placed) in world
        .query::<(&MeshHandle, &GlobalTransform, Option<&crate::components::DrawBounds>)>()
        .without::<&crate::components::Hidden>()
        .iter()
    {
        out = out.union(&crate::components::DrawBounds::world_of(
            placed,
            &assets.mesh(*mesh).bounds,
            &global.0,
        ));
    }
    out
}
