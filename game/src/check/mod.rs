//! `game check [PATH...]`: the scene tests a level designer writes without Rust. Each
//! scene may have a checks file beside it (`format.rs`); every check runs headless and
//! prints one line, pass, fail or skip, with its figure. Views are compared with their
//! approved images by FLIP; `--approve` writes the actual images as the new approved
//! ones. `--junit` writes JUnit XML and `--report` an HTML page with the images side by
//! side (`report.rs`). Exit: 0 when nothing failed, 1 when a check failed, 2 on a bad
//! checks file (the error names file:line:column).

mod files;
pub mod format;
mod report;
mod results;
mod runner;
mod views;

pub use results::{CheckArgs, CheckResult, Outcome};

pub use files::{add_view_check, checks_path};
use files::{checks_files, glob_match};
use runner::run_file;

use anyhow::{Context, Result};
use engine::scene::Scene;
use format::{BadChecksFile, Check, Kind};
use std::path::{Path, PathBuf};

/// Runs the checks; returns whether none failed. A bad checks file is an error (exit 2).
pub fn run(args: &CheckArgs) -> Result<bool> {
    let files = checks_files(&args.paths)?;
    if files.is_empty() {
        return Err(BadChecksFile("no checks files found".to_string()).into());
    }
    // Every file is parsed before anything runs: a mistake stops the run at once.
    let mut parsed = Vec::new();
    for file in &files {
        parsed.push((file.clone(), format::load(file)?));
    }
    let out_dir = match &args.report {
        Some(dir) => dir.clone(),
        None => default_out_dir(&files[0]),
    };
    // No output may replace what the run reads: the checks files, their scenes.
    let scenes: Vec<PathBuf> = files.iter().filter_map(|f| format::scene_of(f)).collect();
    let inputs: Vec<&Path> = files.iter().chain(&scenes).map(PathBuf::as_path).collect();
    for (flag, out) in [("--junit", &args.junit), ("--report", &args.report)] {
        if let Some(out) = out {
            crate::app::outputs::refuse_input(flag, out, &inputs)?;
        }
    }
    // Nothing passes without having compared something: a file without checks, a
    // filter that selects none, or an approval of a view that is not there is a mistake.
    if let Some((file, _)) = parsed.iter().find(|(_, c)| c.checks.is_empty()) {
        return Err(BadChecksFile(format!("{}: the file has no checks", file.display())).into());
    }
    let selected: Vec<(PathBuf, Vec<Check>)> = parsed
        .into_iter()
        .map(|(file, checks)| {
            let picked = checks
                .checks
                .into_iter()
                .filter(|c| args.filter.as_deref().is_none_or(|p| glob_match(p, &c.name)))
                .collect();
            (file, picked)
        })
        .collect();
    let views: Vec<&str> = selected
        .iter()
        .flat_map(|(_, checks)| checks.iter())
        .filter(|c| matches!(c.check, Kind::View { .. }))
        .map(|c| c.name.as_str())
        .collect();
    if selected.iter().all(|(_, checks)| checks.is_empty()) {
        return Err(BadChecksFile(format!(
            "--filter `{}` matches no check",
            args.filter.as_deref().unwrap_or("")
        ))
        .into());
    }
    if let Some(unknown) = args.approve.iter().find(|n| !views.contains(&n.as_str())) {
        return Err(BadChecksFile(format!(
            "--approve `{unknown}`: no View check of that name runs (views: {})",
            views.join(", ")
        ))
        .into());
    }
    for (file, checks) in &selected {
        check_paths_used(file, checks)?;
    }
    let mut results = Vec::new();
    for (file, checks) in selected {
        if !checks.is_empty() {
            results.extend(run_file(args, &file, &checks, &out_dir)?);
        }
    }
    for r in &results {
        let word = match r.outcome {
            Outcome::Pass => "pass",
            Outcome::Fail => "FAIL",
            Outcome::Skip => "skip",
            Outcome::Approved => "approved",
        };
        let message = if r.message.is_empty() {
            String::new()
        } else {
            format!(" — {}", r.message)
        };
        println!(
            "{word} {} {} ({}): {}{message}",
            r.file.display(),
            r.name,
            r.kind,
            r.figure
        );
    }
    let failed = results.iter().filter(|r| r.outcome == Outcome::Fail).count();
    let skipped = results.iter().filter(|r| r.outcome == Outcome::Skip).count();
    let approved = results.iter().filter(|r| r.outcome == Outcome::Approved).count();
    println!(
        "checks: {} passed, {failed} failed, {skipped} skipped, {approved} approved",
        results.len() - failed - skipped - approved
    );
    if let Some(path) = &args.junit {
        std::fs::write(path, report::junit(&results)).with_context(|| format!("writing {}", path.display()))?;
        println!("wrote {}", path.display());
    }
    if let Some(dir) = &args.report {
        let index = report::html(&results, dir)?;
        println!("wrote {}", index.display());
    }
    Ok(failed == 0)
}

/// Every camera and camera path a check names is one of the scene's, and a view's time
/// lies within its path (past the end a path has no camera to give): else a bad checks
/// file, naming
/// file:line:column and the check. A scene that does not load is left to `run_file`,
/// which fails each check saying so.
fn check_paths_used(file: &Path, checks: &[Check]) -> Result<()> {
    let uses: Vec<(&Check, &str, Option<f32>)> = checks
        .iter()
        .flat_map(|c| {
            format::paths_used(&c.check)
                .into_iter()
                .map(move |(name, time)| (c, name, time))
        })
        .collect();
    let cameras: Vec<(&Check, &str)> = checks
        .iter()
        .flat_map(|c| format::cameras_used(&c.check).into_iter().map(move |name| (c, name)))
        .collect();
    if uses.is_empty() && cameras.is_empty() {
        return Ok(());
    }
    let scene_path = format::scene_of(file).unwrap_or_else(|| file.with_extension(""));
    let (loaded, _warnings) = crate::app::log_capture::capture_warnings(|| Scene::load(&scene_path));
    let Ok(scene) = loaded else { return Ok(()) };
    for (check, name) in cameras {
        if scene.camera(Some(name)).is_none() {
            let (line, column) = check.at;
            return Err(BadChecksFile(format!(
                "{}:{line}:{column}: check `{}`: the scene has no camera `{name}` (it has: {})",
                file.display(),
                check.name,
                scene.camera_names().join(", ")
            ))
            .into());
        }
    }
    for (check, name, time) in uses {
        let (line, column) = check.at;
        let at = format!("{}:{line}:{column}: check `{}`", file.display(), check.name);
        let Some(path) = scene.camera_paths.iter().find(|p| p.name == name) else {
            let names: Vec<&str> = scene.camera_paths.iter().map(|p| p.name.as_str()).collect();
            return Err(BadChecksFile(format!(
                "{at}: the scene has no camera path `{name}` (it has: {})",
                if names.is_empty() {
                    "none".to_string()
                } else {
                    names.join(", ")
                }
            ))
            .into());
        };
        if let Some(time) = time.filter(|t| *t > path.duration()) {
            return Err(BadChecksFile(format!(
                "{at}: the time {time} s is past the end of camera path `{name}` at {} s",
                path.duration()
            ))
            .into());
        }
    }
    Ok(())
}

/// Runs every check of a scene's checks file, approving the views named in `approve`:
/// the editor's Checks panel. Images go where `game check`'s do ([`default_out_dir`]).
pub fn run_scene(scene: &Path, approve: &[String]) -> Result<Vec<CheckResult>> {
    let file = checks_path(scene);
    let checks = format::load(&file)?;
    let args = CheckArgs {
        approve: approve.to_vec(),
        ..CheckArgs::default()
    };
    run_file(&args, &file, &checks.checks, &default_out_dir(&file))
}

/// Where a run's actual and difference images go without `--report`: `target/check/` in
/// the project of the checks file, the nearest folder above it holding a `Cargo.toml`
/// (this repository), else beside the checks file; never the current folder by accident.
pub fn default_out_dir(checks_file: &Path) -> PathBuf {
    let absolute = std::path::absolute(checks_file).unwrap_or_else(|_| checks_file.to_path_buf());
    let folder = absolute.parent().unwrap_or(Path::new(".")).to_path_buf();
    let project = folder
        .ancestors()
        .find(|dir| dir.join("Cargo.toml").is_file())
        .unwrap_or(&folder);
    project.join("target").join("check")
}
