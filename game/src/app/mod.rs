//! The native program's shell: a scene loaded with its renderer for any command
//! (`session.rs`), windows with a GPU surface (`window.rs`) and egui on them
//! (`egui_layer.rs`), the logger (`log_capture.rs`), replacing files safely
//! (`atomic_write.rs`), and `game play` in a window
//! (`play.rs`, over the library's play session).

pub mod atomic_write;
pub mod egui_layer;
pub mod log_capture;
pub mod play;
pub mod session;
pub mod window;
