//! No output replaces an input: a command's output option (`--out`, `--json`, `--junit`,
//! `--report`) may not name a file the same command reads (the scene, a glTF file, the
//! images compared, a checks file). Input: the option, its path and the command's input
//! files; output: nothing, or a `BadInput` error (exit 2) naming both.

use super::bad_input::BadInput;
use anyhow::Result;
use std::path::Path;

/// Refuses `out` (the value of `flag`) when it is one of `inputs`, links resolved.
pub fn refuse_input(flag: &str, out: &Path, inputs: &[&Path]) -> Result<()> {
    let Ok(out_real) = out.canonicalize() else {
        // Not there yet: it cannot be an input.
        return Ok(());
    };
    if let Some(input) = inputs.iter().find(|i| i.canonicalize().is_ok_and(|r| r == out_real)) {
        return Err(BadInput(format!(
            "{flag} {} names an input of the run ({}): nothing written",
            out.display(),
            input.display()
        ))
        .into());
    }
    Ok(())
}
