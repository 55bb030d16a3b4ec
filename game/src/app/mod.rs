//! The native program's shell: a scene loaded with its renderer for any command
//! (`session.rs`), windows with a GPU surface (`window.rs`) and egui on them
//! (`egui_layer.rs`), the logger (`log_capture.rs`), replacing files safely
//! (`atomic_write.rs`), input errors that exit 2 (`bad_input.rs`), outputs that may not
//! replace inputs (`outputs.rs`), and `game play` in a window (`play.rs`, over the library's play session).

pub mod atomic_write;
pub mod bad_input;
pub mod egui_layer;
pub mod log_capture;
pub mod outputs;
pub mod play;
pub mod session;
pub mod window;
