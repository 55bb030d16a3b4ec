//! The game's platform-neutral parts, shared by the native binary (`src/main.rs`) and
//! the web build (`web/`): the player's collision against the level, the first-person
//! controller and the player built on them, the crystal hunt, the play session that
//! sequences a frame of play, and the play HUD with its egui painter.

pub mod collision;
pub mod controller;
pub mod egui_paint;
pub mod gameplay;
pub mod hud;
pub mod play_session;
pub mod player;
