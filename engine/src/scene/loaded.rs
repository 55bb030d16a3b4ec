//! What a loaded scene is, below the loader's files (`build.rs`, `entity_parts.rs`)
//! and the module that reads scene files (`mod.rs`): the [`Scene`] value and the
//! [`SceneRef`] frames and bakes read it through, the error every part of loading
//! reports with, and the loader's size limits. Input: none; output: the types and the
//! constants.

use crate::assets::gltf_import::GltfStats;
use crate::assets::Assets;
use crate::camera_path::CameraPath;
use crate::error::EngineError;
use crate::settings::RenderSettings;
use hecs::World;
use std::path::{Path, PathBuf};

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

impl Scene {
    /// The scene as frames and bakes read it, under its own settings.
    pub fn by_ref(&self) -> SceneRef<'_> {
        SceneRef::new(&self.world, &self.assets, &self.settings)
    }
}

/// A scene as a frame or a bake reads it: its world, its assets and the settings it is
/// drawn under (the scene's own, or a view's changed copy), borrowed together, so the
/// renderer's calls take the scene as one value.
#[derive(Clone, Copy)]
pub struct SceneRef<'a> {
    pub world: &'a World,
    pub assets: &'a Assets,
    pub settings: &'a RenderSettings,
}

impl<'a> SceneRef<'a> {
    pub fn new(world: &'a World, assets: &'a Assets, settings: &'a RenderSettings) -> Self {
        SceneRef {
            world,
            assets,
            settings,
        }
    }

    /// The same world and assets under `settings` (a check's view, `--set`).
    pub fn with_settings(self, settings: &'a RenderSettings) -> Self {
        SceneRef { settings, ..self }
    }
}

/// A scene file's error: the file, and what is wrong with it (naming the entity and the
/// field).
pub(crate) fn scene_err(path: &Path, message: impl Into<String>) -> EngineError {
    EngineError::Scene {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

/// Most entities and triangles a scene may hold: beyond these a load is refused with a
/// clear error rather than failing later in an allocation.
pub const MAX_ENTITIES: usize = 200_000;
pub const MAX_TRIANGLES: usize = 20_000_000;
