//! A small wgpu engine for indoor scenes lit with local cubemaps, shadow maps and planar
//! reflections. The scene is a `hecs::World`; systems are plain functions over it; the
//! renderer runs one struct per pass in the order `render::Renderer::render` shows.

pub mod assets;
pub mod bounds;
pub mod camera_path;
pub mod components;
pub mod cube_file;
pub mod error;
pub mod files;
#[cfg(not(target_arch = "wasm32"))]
pub mod flip;
pub mod gpu;
pub mod hierarchy;
pub mod lc;
pub mod limits;
pub mod motion;
pub mod ranges;
pub mod render;
pub mod scene;
pub mod settings;
pub mod shaders;
#[cfg(not(target_arch = "wasm32"))]
pub mod static_geometry;
pub mod systems;

pub use error::{EngineError, Result};
pub use glam;
pub use hecs;
pub use wgpu;
