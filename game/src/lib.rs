//! The game's platform-neutral parts, shared by the native binary (`src/main.rs`) and
//! the web build (`web/`): play itself (`play/`: the play session that sequences a frame,
//! the player with its controller and collision against the level, the crystal hunt),
//! the play HUD, the egui painter both platforms draw it with, and play's frame loop
//! over all three (`play_loop.rs`: the start-up bakes, then each frame).
//!
//! The binary's own parts sit beside it in `src/` and are not part of this library:
//! `app/` (the native shell: windows, the loaded scene and renderer, logging, `game
//! play`), `commands/` (render, bake, bench, compare, inspect, probes), `editor/` and
//! `check/`.

pub mod egui_paint;
pub mod hud;
pub mod play;
pub mod play_loop;
