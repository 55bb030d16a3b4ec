//! Planar reflections: every reflector the camera can see, within a budget, gets a view
//! of the scene mirrored about its plane, which the forward pass shows on that
//! reflector's surface over the local-cubemap reflection (dynamic objects in the mirror;
//! the room from the probes).
//!
//! Inputs: the reflectors, the camera and its view size, `reflections.planar` and
//! `reflections.planar_views`. Outputs: the chosen views (`choice.rs`), their cropped
//! mirrored cameras (`mirror.rs`) and the planar target with its lookup uniforms
//! (`pass.rs`). `frame_inputs.rs` gathers and culls; `Renderer::render` records.

pub mod choice;
pub mod mirror;
pub mod pass;

pub use mirror::{mirrored_view, Plane};
pub use pass::{MirrorView, PlanarReflectionPass};
