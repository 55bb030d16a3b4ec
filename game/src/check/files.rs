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
    let root = folder
        .canonicalize()
        .with_context(|| format!("resolving {}", folder.display()))?;
    let mut existing = path;
    while !existing.exists() {
        existing = existing.parent().unwrap_or(Path::new("."));
    }
    let resolved = existing
        .canonicalize()
        .with_context(|| format!("resolving {}", existing.display()))?;
    if !resolved.starts_with(&root) {
        return Err(BadChecksFile(format!(
            "{} leads out of {} (to {}): nothing written",
            path.display(),
            root.display(),
            resolved.display()
        ))
        .into());
    }
    Ok(())
}

/// The checks files the paths name: a checks file itself, the one beside a scene, or
/// every checks file under a folder (sorted).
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
            let mut stack = vec![p.clone()];
            while let Some(dir) = stack.pop() {
                let entries = std::fs::read_dir(&dir).with_context(|| format!("reading {}", dir.display()))?;
                for entry in entries {
                    let path = entry?.path();
                    if path.is_dir() {
                        stack.push(path);
                    } else if path.to_str().is_some_and(|s| s.ends_with(".checks.ron")) {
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
