//! Replacing a file the user keeps (a scene the editor saves, a probe box `game probes
//! --write` stores) so that a failure at any point leaves the old file whole: input, the
//! path and the new bytes; output, the file replaced, its previous version kept as
//! `<name>.bak`.

use anyhow::{bail, Context, Result};
use std::io::Write;
use std::path::Path;

/// How the bytes of a save reach the temporary file (a test injects a failing writer).
pub type WriteFn<'a> = &'a mut dyn FnMut(&mut dyn Write, &[u8]) -> std::io::Result<()>;

/// Replaces `path` with `bytes`: a temporary file beside it, written, flushed and synced;
/// the previous file copied to `<path>.bak`; then the temporary file renamed over `path`
/// (atomic on one file system). On any error the temporary file is removed and `path`
/// is untouched.
pub fn write_atomically(path: &Path, bytes: &[u8], write: WriteFn) -> Result<()> {
    let name = path
        .file_name()
        .with_context(|| format!("{}: not a file path", path.display()))?
        .to_string_lossy()
        .into_owned();
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    // This process's own temporary file: two writers of one file (the editor beside
    // `game probes --write`) must not take each other's away.
    let tmp = dir.join(format!(".{name}.{}.saving", std::process::id()));
    // A read-only file is its owner's "do not change": refuse, as an editor does.
    let permissions = match std::fs::metadata(path) {
        Ok(meta) if meta.permissions().readonly() => {
            bail!("{} is read-only: nothing written", path.display())
        }
        Ok(meta) => Some(meta.permissions()),
        Err(_) => None,
    };
    let result = (|| -> Result<()> {
        let mut file = std::fs::File::create(&tmp).with_context(|| format!("creating {}", tmp.display()))?;
        write(&mut file, bytes).with_context(|| format!("writing {}", tmp.display()))?;
        file.flush().with_context(|| format!("flushing {}", tmp.display()))?;
        file.sync_all().with_context(|| format!("syncing {}", tmp.display()))?;
        drop(file);
        // The new file keeps the old one's permissions (a private scene stays private).
        if let Some(permissions) = &permissions {
            std::fs::set_permissions(&tmp, permissions.clone())
                .with_context(|| format!("keeping the permissions of {}", path.display()))?;
        }
        if path.exists() {
            let backup = dir.join(format!("{name}.bak"));
            std::fs::copy(path, &backup)
                .with_context(|| format!("keeping the previous version as {}", backup.display()))?;
        }
        std::fs::rename(&tmp, path).with_context(|| format!("replacing {}", path.display()))?;
        Ok(())
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}
