//! Where the engine's files live: the platform seam for assets and bakes. Natively that
//! is the file system. On the web (`wasm32`) it is an in-memory store: the page fetches
//! the scene's files over HTTP and [`provide`]s them before loading, and bakes made in
//! the browser are kept there for the session. Paths are compared after lexical
//! normalisation (`a/b/../c` is `a/c`), as the scene names its assets relative to itself.
//! Input: paths and, on the web, the fetched bytes; output: file contents, and (natively)
//! files replaced whole ([`write_replacing`]: bakes and their parts).

use std::path::{Component, Path, PathBuf};

/// `path` with `.` and `..` resolved lexically (no file system access).
pub fn normalize(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                if !out.pop() {
                    out.push("..");
                }
            }
            other => out.push(other.as_os_str()),
        }
    }
    out
}

/// The project a file belongs to: the folder above the folder that holds it, so a scene
/// in `assets/scenes/` names its models in `assets/models/` and a model its textures in
/// `assets/textures/`. Every path a scene or a model names must stay inside it. Natively
/// the result is absolute (a file in the current folder has its project one above).
pub fn project_root(file: &Path) -> PathBuf {
    let folder = absolute(file.parent().unwrap_or(Path::new("")));
    folder.parent().map(Path::to_path_buf).unwrap_or(folder)
}

/// `path` made absolute against the current folder and normalised; on the web, where
/// the store holds relative paths, only normalised.
fn absolute(path: &Path) -> PathBuf {
    #[cfg(not(target_arch = "wasm32"))]
    if let Ok(p) = std::path::absolute(if path.as_os_str().is_empty() {
        Path::new(".")
    } else {
        path
    }) {
        return normalize(&p);
    }
    normalize(path)
}

/// `relative` (a path that a file in `folder` names) joined to `folder`, if it stays
/// inside that file's project: not absolute, and no `..` that climbs out of it. The rule
/// is lexical: a link inside the project is followed (a shared texture folder may be
/// linked in; that is the owner's choice, and these paths are only read). The error says
/// which rule failed and names the project.
pub fn inside_project(folder: &Path, relative: &Path) -> Result<PathBuf, String> {
    let root = project_root(&folder.join("file"));
    if relative.is_absolute() || relative.has_root() {
        return Err(format!(
            "`{}` is absolute; name it relative to the file, inside the project {}",
            relative.display(),
            root.display()
        ));
    }
    let joined = folder.join(relative);
    let resolved = absolute(&joined);
    // Lexically: `resolved` keeps `root` as its prefix with no `..` past it.
    let below = resolved.strip_prefix(&root).ok();
    if below.is_none_or(|b| b.components().any(|c| c == Component::ParentDir)) {
        return Err(format!(
            "`{}` leaves the project {} (the folder above the file's own)",
            relative.display(),
            root.display()
        ));
    }
    Ok(joined)
}

#[cfg(target_arch = "wasm32")]
mod store {
    use std::collections::HashMap;
    use std::path::{Path, PathBuf};
    use std::sync::{Mutex, OnceLock};

    fn files() -> &'static Mutex<HashMap<PathBuf, Vec<u8>>> {
        static FILES: OnceLock<Mutex<HashMap<PathBuf, Vec<u8>>>> = OnceLock::new();
        FILES.get_or_init(Default::default)
    }

    pub fn provide(path: &Path, bytes: Vec<u8>) {
        files()
            .lock()
            .expect("file store")
            .insert(super::normalize(path), bytes);
    }

    pub fn get(path: &Path) -> Option<Vec<u8>> {
        files()
            .lock()
            .expect("file store")
            .get(&super::normalize(path))
            .cloned()
    }
}

/// Makes `bytes` the contents of `path` for the engine's reads (the web's store).
#[cfg(target_arch = "wasm32")]
pub fn provide(path: &Path, bytes: Vec<u8>) {
    store::provide(path, bytes);
}

/// The whole file and its size, or the I/O error.
pub fn read(path: &Path) -> std::io::Result<Vec<u8>> {
    #[cfg(target_arch = "wasm32")]
    {
        store::get(path)
            .ok_or_else(|| std::io::Error::new(std::io::ErrorKind::NotFound, "not among the files the page fetched"))
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        std::fs::read(path)
    }
}

/// The size of the regular file at `path`, or an error (also for a directory or device).
pub fn regular_file_len(path: &Path) -> std::io::Result<u64> {
    #[cfg(target_arch = "wasm32")]
    {
        read(path).map(|b| b.len() as u64)
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        let meta = std::fs::metadata(path)?;
        if !meta.is_file() {
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                "not a regular file",
            ));
        }
        Ok(meta.len())
    }
}

pub fn exists(path: &Path) -> bool {
    #[cfg(target_arch = "wasm32")]
    {
        store::get(path).is_some()
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        path.exists()
    }
}

/// The largest file the engine reads whole (a scene, glTF, buffer, image or bake): far
/// above any real asset, and a guard against a path that names a device (`/dev/zero`)
/// or a file that is no asset, which would otherwise be read until memory runs out.
pub const MAX_FILE_BYTES: u64 = 1 << 31;

/// Reads a whole asset file, refusing anything but a regular file of at most
/// `MAX_FILE_BYTES`, with an error naming the file.
pub fn read_asset_file(path: &Path) -> crate::error::Result<Vec<u8>> {
    let refuse = |message: String| {
        crate::error::EngineError::io(path, std::io::Error::new(std::io::ErrorKind::InvalidInput, message))
    };
    let len = regular_file_len(path).map_err(|e| crate::error::EngineError::io(path, e))?;
    if len > MAX_FILE_BYTES {
        return Err(refuse(format!(
            "{len} bytes, over the limit of {MAX_FILE_BYTES} bytes for an asset file"
        )));
    }
    read(path).map_err(|e| crate::error::EngineError::io(path, e))
}

/// Whether bakes can be written back where they were read from. The web's store is
/// filled from the server and lives for the page: a bake made in the browser stays in
/// the GPU atlas (reading it back would need an asynchronous map), so none is written.
pub const BAKES_PERSIST: bool = cfg!(not(target_arch = "wasm32"));

/// Writes `bytes` to `path` (its folder made if missing) through a temporary file beside
/// it, renamed over it: a reader sees the old file or the new one, never half of one.
pub fn write_replacing(path: &Path, bytes: &[u8]) -> crate::error::Result<()> {
    use crate::error::EngineError;
    static WRITES: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| EngineError::io(dir, e))?;
    }
    let name = path.file_name().unwrap_or_default().to_string_lossy();
    let write = WRITES.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let tmp = path.with_file_name(format!(".{name}.{}-{write}.tmp", std::process::id()));
    let result = std::fs::write(&tmp, bytes)
        .map_err(|e| EngineError::io(&tmp, e))
        .and_then(|()| std::fs::rename(&tmp, path).map_err(|e| EngineError::io(path, e)));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normalize_resolves_dots_lexically() {
        assert_eq!(
            normalize(Path::new("assets/scenes/../models/./crate.gltf")),
            PathBuf::from("assets/models/crate.gltf")
        );
        assert_eq!(normalize(Path::new("../x")), PathBuf::from("../x"));
    }

    #[test]
    fn a_named_path_stays_inside_the_project() {
        let scene = Path::new("/game/assets/scenes");
        assert_eq!(project_root(&scene.join("hall.ron")), PathBuf::from("/game/assets"));
        assert_eq!(
            inside_project(scene, Path::new("../models/crate.gltf")),
            Ok(PathBuf::from("/game/assets/scenes/../models/crate.gltf"))
        );
        assert!(inside_project(scene, Path::new("textures/./a.png")).is_ok());
        for bad in [
            "../../x.png",
            "../models/../../x.png",
            "/etc/passwd",
            "../../other/x.png",
        ] {
            let err = inside_project(scene, Path::new(bad)).unwrap_err();
            assert!(err.contains(bad) && err.contains("/game/assets"), "{bad}: {err}");
        }
        // Relative scene paths are taken from the current folder.
        assert!(inside_project(Path::new("scenes"), Path::new("../m.gltf")).is_ok());
        assert!(inside_project(Path::new("scenes"), Path::new("../../m.gltf")).is_err());
        assert!(inside_project(Path::new(""), Path::new("../m.gltf")).is_ok());
        assert!(inside_project(Path::new(""), Path::new("../../m.gltf")).is_err());
    }
}
