//! Local cubemaps, the engine's headline technique, in one place: the probe atlas and its
//! storage formats (`atlas.rs`), which probes reach each draw (`reach.rs`), what a bake
//! draws (`inputs.rs`) and the lamp shadows it shades with (`bake_shadows.rs`), the bake pass (`bake_pass.rs`) with its prefilter and store
//! passes (`prefilter.rs`, `store.rs`, each beside its WGSL), what a bake point saw
//! (`seen.rs`) and the bake key judged against it (`key.rs`; its visibility results
//! kept between judgements, `seen_memo.rs`; its parts by entity, `key_parts.rs`), the Renderer's bake API
//! (`bake.rs`), bakes on disk (`cache.rs`), background re-bakes during play
//! (`rebake.rs`), the surface bake (`surface.rs`) a probe is relit from when a light
//! changes (`relight.rs` beside its WGSL) and when play relights
//! (`relight_schedule.rs`), and fitting a probe's box to its room (`fit.rs`, CPU only).
//!
//! Inputs: the world's `ReflectionProbe`s, its static draws and lights. Outputs: each
//! probe's atlas slot (prefiltered radiance, transmittance and surface bake), its bake
//! files, and the judgement of whether a stored bake is current or only its light. The folder sits inside `render`
//! because the bake draws with the frame's forward pass while the Renderer owns the
//! atlas: as a top-level module it would form a ring with `render`.

pub mod atlas;
mod bake;
pub mod bake_pass;
pub mod bake_shadows;
pub mod bake_state;
pub mod cache;
pub mod cube_io;
#[cfg(not(target_arch = "wasm32"))]
pub mod fit;
pub mod inputs;
pub mod key;
pub mod key_parts;
pub mod prefilter;
pub mod reach;
pub mod rebake;
pub mod relight;
pub mod relight_schedule;
pub mod seen;
pub mod seen_memo;
pub mod startup;
pub mod store;
pub mod surface;
