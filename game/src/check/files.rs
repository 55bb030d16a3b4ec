//! Where checks files are and what may be written beside them: a scene's checks file, the
//! files a command line names (a file, a scene, a folder), `--filter`'s patterns, the
//! confinement of every write to the checks file's folder, and the editor's "Add view
//! check". Input: paths and patterns; output: checks files, or a refusal naming the path.

use super::format::{self, BadChecksFile};
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};

/// The checks file of a scene: `default.ron` → `default.checks.ron`.
pub fn checks_path(scene: &Path) -> PathBuf {
    let stem = scene.file_stem().and_then(|s| s.to_str()).unwrap_or("scene");
    scene.with_file_name(format!("{stem}.checks.ron"))
}

/// Adds a View check looking from `eye` at `target` to the scene's checks file (made when
/// missing), keeping the file's text as it is; returns the new check's name.
pub fn add_view_check(scene: &Path, eye: engine::glam::Vec3, target: engine::glam::Vec3) -> Result<String> {
    let file = checks_path(scene);
    let text = if file.exists() {
        std::fs::read_to_string(&file).with_context(|| format!("reading {}", file.display()))?
    } else {
        "(\n    checks: [\n    ],\n)\n".to_string()
    };
    let existing = if file.exists() {
        format::load(&file)?.checks
    } else {
        Vec::new()
    };
    let name = (1..)
        .map(|i| format!("view_{i}"))
        .find(|n| existing.iter().all(|c| c.name != *n))
        .expect("some name is free");
    let entry = format!(
        "        (name: \"{name}\", check: View(camera: LookAt(({:.3}, {:.3}, {:.3}), ({:.3}, {:.3}, {:.3})), size: (320, 180))),\n",
        eye.x, eye.y, eye.z, target.x, target.y, target.z
    );
    // The list's closing bracket is the last `]` of the file.
    let at = text
        .rfind(']')
        .ok_or_else(|| BadChecksFile(format!("{}: no `checks: [...]` list to add to", file.display())))?;
    let line_start = text[..at].rfind('\n').map(|i| i + 1).unwrap_or(at);
    let mut out = text.clone();
    out.insert_str(line_start, &entry);
    // Only a file that still parses, with the new check in it, is written.
    let parsed = format::parse(&file, &out)?;
    if !parsed.checks.iter().any(|c| c.name == name) {
        return Err(BadChecksFile(format!(
            "{}: could not add a check to its layout; add it by hand",
            file.display()
        ))
        .into());
    }
    std::fs::write(&file, &out).with_context(|| format!("writing {}", file.display()))?;
    Ok(name)
}

/// Refuses a path that would leave `folder` (the checks file's): the nearest existing
/// ancestor of `path`, links resolved, must lie inside it. The checks file's parse has
/// refused absolute references and `..` that leave; this catches a link that does.
pub(super) fn confined(path: &Path, folder: &Path) -> Result<()> {
    // A checks file named without a folder (`plain.checks.ron`) has the empty path as
    // its parent: the current folder.
    let folder = if folder.as_os_str().is_empty() {
        Path::new(".")
    } else {
        folder
    };
    let root = folder
        .canonicalize()
        .with_context(|| format!("resolving {}", folder.display()))?;
    let resolved = landing(path, 0)?;
    if !resolved.starts_with(&root) {
        // A failed write (that view fails), not a bad checks file: the file names a path
        // inside its folder, and a link on disk leads it out.
        anyhow::bail!(
            "{} leads out of {} (to {}): nothing written",
            path.display(),
            root.display(),
            resolved.display()
        );
    }
    Ok(())
}

/// Where a write to `path` lands: its nearest ancestor that exists, links resolved, with
/// the rest of the path after it. A link is followed by hand, so one whose target does
/// not exist yet (a dangling link, which a write would create) still leads where it
/// points.
fn landing(path: &Path, hops: u32) -> Result<PathBuf> {
    // As many links as the kernel follows before it gives up (ELOOP).
    if hops > 40 {
        anyhow::bail!("{}: too many links in a row", path.display());
    }
    let mut existing = path.to_path_buf();
    let mut rest: Vec<std::ffi::OsString> = Vec::new();
    loop {
        let here = if existing.as_os_str().is_empty() {
            PathBuf::from(".")
        } else {
            existing.clone()
        };
        let found = match std::fs::symlink_metadata(&here) {
            Ok(meta) if meta.file_type().is_symlink() => {
                let target =
                    std::fs::read_link(&here).with_context(|| format!("reading the link {}", here.display()))?;
                let target = match target.is_absolute() {
                    true => target,
                    false => here.parent().unwrap_or(Path::new(".")).join(target),
                };
                Some(landing(&target, hops + 1)?)
            }
            Ok(_) => Some(
                here.canonicalize()
                    .with_context(|| format!("resolving {}", here.display()))?,
            ),
            Err(_) => None,
        };
        if let Some(mut out) = found {
            out.extend(rest.iter().rev());
            return Ok(out);
        }
        let name = existing
            .file_name()
            .ok_or_else(|| anyhow::anyhow!("{}: cannot tell where it leads", path.display()))?;
        rest.push(name.to_os_string());
        existing = existing.parent().map(Path::to_path_buf).unwrap_or_default();
    }
}

/// The checks files the paths name: a checks file itself, the one beside a scene, or
/// every checks file under a folder (sorted). A folder's walk follows a link only to a
/// place inside the folder and visits each folder once (a link back up would loop).
pub(super) fn checks_files(paths: &[PathBuf]) -> Result<Vec<PathBuf>> {
    // No paths: the shipped scenes' folder of the checkout the command runs in.
    let defaults = match paths.is_empty() {
        true => {
            let shipped = engine::scene::default_scene_path()?;
            vec![shipped.parent().unwrap_or(Path::new(".")).to_path_buf()]
        }
        false => Vec::new(),
    };
    let paths = if paths.is_empty() { &defaults[..] } else { paths };
    let mut out = Vec::new();
    for p in paths {
        let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if p.is_dir() {
            let root = p.canonicalize().with_context(|| format!("resolving {}", p.display()))?;
            let mut visited = std::collections::HashSet::from([root.clone()]);
            let mut found = std::collections::HashSet::new();
            let mut stack = vec![p.clone()];
            while let Some(dir) = stack.pop() {
                let entries = std::fs::read_dir(&dir).with_context(|| format!("reading {}", dir.display()))?;
                for entry in entries {
                    let entry = entry?;
                    let path = entry.path();
                    let Ok(real) = path.canonicalize() else {
                        log::warn!("{}: a dangling link, not followed", path.display());
                        continue;
                    };
                    if entry.file_type()?.is_symlink() && !real.starts_with(&root) {
                        log::warn!(
                            "{}: not followed, the link leads out of {} (to {})",
                            path.display(),
                            root.display(),
                            real.display()
                        );
                        continue;
                    }
                    if real.is_dir() {
                        if visited.insert(real) {
                            stack.push(path);
                        }
                    } else if path.to_str().is_some_and(|s| s.ends_with(".checks.ron")) && found.insert(real) {
                        out.push(path);
                    }
                }
            }
        } else if name.ends_with(".checks.ron") {
            out.push(p.clone());
        } else if let Some(stem) = name.strip_suffix(".ron") {
            let checks = p.with_file_name(format!("{stem}.checks.ron"));
            if !checks.exists() {
                return Err(BadChecksFile(format!(
                    "{}: the scene has no checks file ({})",
                    p.display(),
                    checks.display()
                ))
                .into());
            }
            out.push(checks);
        } else {
            return Err(BadChecksFile(format!("{}: not a checks file, scene or folder", p.display())).into());
        }
    }
    out.sort();
    out.dedup();
    Ok(out)
}

/// `*` matches any run of characters; everything else matches itself.
pub(super) fn glob_match(pattern: &str, name: &str) -> bool {
    let parts: Vec<&str> = pattern.split('*').collect();
    if parts.len() == 1 {
        return pattern == name;
    }
    let (first, last) = (parts[0], parts[parts.len() - 1]);
    if !name.starts_with(first) || !name[first.len()..].ends_with(last) {
        return false;
    }
    let mut rest = &name[first.len()..name.len() - last.len()];
    for part in &parts[1..parts.len() - 1] {
        match rest.find(part) {
            Some(i) => rest = &rest[i + part.len()..],
            None => return false,
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::glob_match;

    #[test]
    fn glob_matches_runs_of_characters() {
        assert!(glob_match("tour*", "tour_2s"));
        assert!(glob_match("*s", "tour_2s"));
        assert!(glob_match("t*_*s", "tour_2s"));
        assert!(glob_match("hall", "hall"));
        assert!(!glob_match("hall", "hall_2"));
        assert!(!glob_match("t*x", "tour"));
    }
}
