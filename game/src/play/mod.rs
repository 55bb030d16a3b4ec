//! Play, as native and web share it: [`session::PlaySession`] sequences a frame (input,
//! path clock, player, switches, the engine's tick, crystals, re-bakes), which
//! `crate::play_loop` runs with the renderer and the HUD; the player
//! (`player.rs`) walks with the controller (`controller.rs`) against the level's colliders
//! (`collision.rs`); `gameplay.rs` is the crystal hunt.

pub mod collision;
pub mod controller;
pub mod gameplay;
pub mod player;
pub mod session;
