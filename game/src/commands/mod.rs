//! The command-line tools besides play, edit and check: headless render, bake, bench and
//! compare (`headless/`), `inspect`, `probes` (with the text edits its `--write` makes,
//! `scene_text.rs`).

pub mod headless;
pub mod inspect;
pub mod probes;
pub mod scene_text;
