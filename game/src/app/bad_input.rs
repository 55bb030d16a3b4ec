//! The game's own input errors (a name the scene does not have, a flag that needs
//! another), marked so that `main` exits 2 on them as on the engine's scene, glTF and
//! setting errors, a bad checks file and clap's: exit codes say one thing (`main.rs`,
//! `exit_code`). Input: the message; output: an error of that type.

/// An error in what the user gave: exit 2.
#[derive(Debug)]
pub struct BadInput(pub String);

impl std::fmt::Display for BadInput {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BadInput {}
