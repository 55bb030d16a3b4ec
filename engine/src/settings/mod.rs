//! Render settings: read from the scene file's `settings: (...)` block and overridable
//! per run with `--set KEY=VALUE`. [`SETTINGS`] is the one table of them: each key, its
//! type and allowed values, its help, and whether the play HUD and the editor show it;
//! `set`, the `--set` help, the HUD's rows and number keys and the editor's render panel
//! are all read from it. Keys that were merged into others still parse, with a warning
//! ([`DEPRECATED`]). The files, bottom up: `values.rs` the types and their defaults,
//! `named.rs` the names of their choices, `table.rs` the table, `parse.rs` reading and
//! checking values by it.

mod named;
mod parse;
mod table;
mod values;

pub use named::*;
pub use parse::{help, MAX_RGB};
pub use table::{Deprecated, Kind, Setting, Shown, DEPRECATED, SETTINGS};
pub use values::*;
