//! Where the engine's files live: the platform seam for assets and bakes. Natively that
//! is the file system. On the web (`wasm32`) it is an in-memory store: the page fetches
//! the scene's files over HTTP and [`provide`]s them before loading, and bakes made in
//! the browser are kept there for the session. Paths are compared after lexical
//! normalisation (`a/b/../c` is `a/c`), as the scene names its assets relative to itself.
//! Input: paths and, on the web, the fetched bytes; output: file contents.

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

/// Whether bakes can be written back where they were read from. The web's store is
/// filled from the server and lives for the page: a bake made in the browser stays in
/// the GPU atlas (reading it back would need an asynchronous map), so none is written.
pub const BAKES_PERSIST: bool = cfg!(not(target_arch = "wasm32"));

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
}
