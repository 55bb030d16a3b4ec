//! `game check [PATH...]`: the scene tests a level designer writes without Rust. Each
//! scene may have a checks file beside it (`format.rs`); every check runs headless and
//! prints one line, pass, fail or skip, with its figure. Views are compared with their
//! approved images by FLIP; `--approve` writes the actual images as the new approved
//! ones. `--junit` writes JUnit XML and `--report` an HTML page with the images side by
//! side (`report.rs`). Exit: 0 when nothing failed, 1 when a check failed, 2 on a bad
//! checks file (the error names file:line:column).

pub mod format;
mod report;

use crate::session::sync_bakes;
use anyhow::{anyhow, Context, Result};
use engine::components::{Camera, GlobalTransform, ReflectionProbe, Transform};
use engine::gpu::Gpu;
use engine::probe_cache;
use engine::render::target::OffscreenTarget;
use engine::render::{CameraView, FrameOutput, Renderer};
use engine::scene::Scene;
use engine::settings::RenderSettings;
use format::{BadChecksFile, CameraSpec, Check, Kind, View};
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(clap::Args, Debug, Default)]
pub struct CheckArgs {
    /// Checks files, scene files (their `.checks.ron`) or folders (every checks file
    /// inside); `assets/scenes` by default.
    pub paths: Vec<PathBuf>,
    /// Bake stale probes first (and write them), so BakesCurrent checks what was baked.
    #[arg(long)]
    pub bake: bool,
    /// Write JUnit XML, one testcase per check.
    #[arg(long, value_name = "FILE")]
    pub junit: Option<PathBuf>,
    /// Write an HTML report (`index.html` and its images) into this folder.
    #[arg(long, value_name = "DIR")]
    pub report: Option<PathBuf>,
    /// Write this View check's actual image as its approved image (repeatable).
    #[arg(long, value_name = "NAME")]
    pub approve: Vec<String>,
    /// Write every View check's actual image as its approved image.
    #[arg(long)]
    pub approve_all: bool,
    /// Run only the checks whose names match (`*` matches any run of characters).
    #[arg(long, value_name = "PATTERN")]
    pub filter: Option<String>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    Pass,
    Fail,
    Skip,
    /// `--approve` wrote the view's image: nothing was compared, so it is no pass (and
    /// no failure).
    Approved,
}

/// The images of a View check: the approved one, the actual one and FLIP's error map
/// (where there is a reference to compare with).
#[derive(Clone, Debug)]
pub struct ViewImages {
    pub reference: Option<PathBuf>,
    pub actual: PathBuf,
    pub difference: Option<PathBuf>,
}

#[derive(Clone, Debug)]
pub struct CheckResult {
    pub file: PathBuf,
    pub name: String,
    pub kind: &'static str,
    pub outcome: Outcome,
    /// The measured figure (`FLIP mean 0.0012 / p99 0.03`, `3/3 current`).
    pub figure: String,
    /// Why it failed or was skipped, or what was done (approved).
    pub message: String,
    pub images: Option<ViewImages>,
    pub seconds: f64,
}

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
    let out_dir = args.report.clone().unwrap_or_else(|| PathBuf::from("target/check"));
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
            results.extend(run_file(args, &file, &checks, &out_dir));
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

/// Every camera path a check names is one of the scene's, and a view's time lies within
/// it (past the end a path has no camera to give): else a bad checks file, naming
/// file:line:column and the check. A scene that does not load is left to `run_file`,
/// which fails each check saying so.
fn check_paths_used(file: &Path, checks: &[Check]) -> Result<()> {
    let uses: Vec<(&Check, &str, Option<f32>)> = checks
        .iter()
        .flat_map(|c| format::paths_used(&c.check).into_iter().map(move |(name, time)| (c, name, time)))
        .collect();
    if uses.is_empty() {
        return Ok(());
    }
    let scene_path = format::scene_of(file).unwrap_or_else(|| file.with_extension(""));
    let (loaded, _warnings) = crate::log_capture::capture_warnings(|| Scene::load(&scene_path));
    let Ok(scene) = loaded else { return Ok(()) };
    for (check, name, time) in uses {
        let (line, column) = check.at;
        let at = format!("{}:{line}:{column}: check `{}`", file.display(), check.name);
        let Some(path) = scene.camera_paths.iter().find(|p| p.name == name) else {
            let names: Vec<&str> = scene.camera_paths.iter().map(|p| p.name.as_str()).collect();
            return Err(BadChecksFile(format!(
                "{at}: the scene has no camera path `{name}` (it has: {})",
                if names.is_empty() { "none".to_string() } else { names.join(", ") }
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

/// The checks file of a scene: `default.ron` → `default.checks.ron`.
pub fn checks_path(scene: &Path) -> PathBuf {
    let stem = scene.file_stem().and_then(|s| s.to_str()).unwrap_or("scene");
    scene.with_file_name(format!("{stem}.checks.ron"))
}

/// Runs every check of a scene's checks file, approving the views named in `approve`:
/// the editor's Checks panel. Images go to `target/check/`.
pub fn run_scene(scene: &Path, approve: &[String]) -> Result<Vec<CheckResult>> {
    let file = checks_path(scene);
    let checks = format::load(&file)?;
    let args = CheckArgs {
        approve: approve.to_vec(),
        ..CheckArgs::default()
    };
    Ok(run_file(&args, &file, &checks.checks, Path::new("target/check")))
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
fn confined(path: &Path, folder: &Path) -> Result<()> {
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
fn checks_files(paths: &[PathBuf]) -> Result<Vec<PathBuf>> {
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
fn glob_match(pattern: &str, name: &str) -> bool {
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

/// The GPU side of a file's checks, made on first need: the adapter and a renderer with
/// the scene's probes (loaded when current, else baked in memory).
struct Renders {
    gpu: Gpu,
    renderer: Renderer,
}

struct FileRun<'a> {
    args: &'a CheckArgs,
    file: &'a Path,
    scene_path: PathBuf,
    /// Where actual and difference images go.
    out_dir: PathBuf,
    renders: Option<Renders>,
}

fn run_file(args: &CheckArgs, file: &Path, checks: &[Check], out_dir: &Path) -> Vec<CheckResult> {
    let scene_path = format::scene_of(file).unwrap_or_else(|| file.with_extension(""));
    let stem = scene_path
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("scene")
        .to_string();
    let mut run = FileRun {
        args,
        file,
        scene_path: scene_path.clone(),
        out_dir: out_dir.join("images").join(&stem),
        renders: None,
    };
    let (loaded, warnings) = crate::log_capture::capture_warnings(|| Scene::load(&scene_path));
    let scene = match loaded {
        Ok(scene) => scene,
        Err(e) => {
            // Nothing can be checked on a scene that does not load.
            return checks
                .iter()
                .map(|c| run.result(c, Outcome::Fail, "", format!("the scene does not load: {e}"), None, 0.0))
                .collect();
        }
    };
    let mut bake_note = String::new();
    if args.bake {
        let stale = probe_cache::bake_status(&scene, &probe_cache::bake_dir(&scene_path))
            .iter()
            .filter(|(_, why)| why.is_some())
            .count();
        if stale > 0 {
            match run.bake_and_write(&scene) {
                Ok(()) => bake_note = format!("baked {stale} stale probe(s) first"),
                Err(e) => bake_note = format!("baking failed: {e:#}"),
            }
        }
    }
    checks
        .iter()
        .map(|check| {
            let start = Instant::now();
            let mut r = match run.check(check, &scene, &warnings) {
                Ok(r) => r,
                Err(e) => run.result(check, Outcome::Fail, "", format!("{e:#}"), None, 0.0),
            };
            r.seconds = start.elapsed().as_secs_f64();
            if matches!(check.check, Kind::BakesCurrent) && !bake_note.is_empty() {
                r.message = [bake_note.as_str(), r.message.as_str()]
                    .iter()
                    .filter(|s| !s.is_empty())
                    .copied()
                    .collect::<Vec<_>>()
                    .join("; ");
            }
            r
        })
        .collect()
}

fn kind_name(kind: &Kind) -> &'static str {
    match kind {
        Kind::View { .. } => "View",
        Kind::BakesCurrent => "BakesCurrent",
        Kind::LoadsClean { .. } => "LoadsClean",
        Kind::ProbeCoverage { .. } => "ProbeCoverage",
        Kind::Changes { .. } => "Changes",
        Kind::FrameBudget { .. } => "FrameBudget",
    }
}

impl FileRun<'_> {
    fn result(
        &self,
        check: &Check,
        outcome: Outcome,
        figure: impl Into<String>,
        message: impl Into<String>,
        images: Option<ViewImages>,
        seconds: f64,
    ) -> CheckResult {
        CheckResult {
            file: self.file.to_path_buf(),
            name: check.name.clone(),
            kind: kind_name(&check.check),
            outcome,
            figure: figure.into(),
            message: message.into(),
            images,
            seconds,
        }
    }

    fn check(&mut self, check: &Check, scene: &Scene, warnings: &[String]) -> Result<CheckResult> {
        let pass_or_fail = |ok: bool| if ok { Outcome::Pass } else { Outcome::Fail };
        Ok(match &check.check {
            Kind::BakesCurrent => {
                let status = probe_cache::bake_status(scene, &probe_cache::bake_dir(&self.scene_path));
                let stale: Vec<String> = status
                    .iter()
                    .filter_map(|(name, why)| why.as_ref().map(|w| format!("`{name}`: {w}")))
                    .collect();
                let figure = format!("{}/{} current", status.len() - stale.len(), status.len());
                let message = if stale.is_empty() {
                    String::new()
                } else {
                    format!(
                        "stale: {} (re-bake: `game bake {}`, or run with --bake)",
                        stale.join(", "),
                        self.scene_path.display()
                    )
                };
                self.result(check, pass_or_fail(stale.is_empty()), figure, message, None, 0.0)
            }
            Kind::LoadsClean { allowed } => {
                let unexpected: Vec<&String> = warnings
                    .iter()
                    .filter(|w| !allowed.iter().any(|a| w.contains(a.as_str())))
                    .collect();
                let figure = format!("{} warning(s), {} unexpected", warnings.len(), unexpected.len());
                let message = unexpected.iter().map(|w| w.as_str()).collect::<Vec<_>>().join(" | ");
                self.result(check, pass_or_fail(unexpected.is_empty()), figure, message, None, 0.0)
            }
            Kind::ProbeCoverage { points, path, samples } => {
                let mut probe_points: Vec<[f32; 3]> = points.clone();
                if let Some(name) = path {
                    let path = scene.camera_path(name)?;
                    let n = (*samples).max(2);
                    for i in 0..n {
                        let t = path.duration() * i as f32 / (n - 1) as f32;
                        probe_points.push(path.sample(t).translation.into());
                    }
                }
                let probes: Vec<ReflectionProbe> = scene.world.query::<&ReflectionProbe>().iter().cloned().collect();
                let uncovered: Vec<String> = probe_points
                    .iter()
                    .filter(|p| {
                        !probes
                            .iter()
                            .any(|probe| probe.influence.contains(engine::glam::Vec3::from(**p)))
                    })
                    .map(|p| format!("({:.2}, {:.2}, {:.2})", p[0], p[1], p[2]))
                    .collect();
                let figure = format!(
                    "{}/{} points covered",
                    probe_points.len() - uncovered.len(),
                    probe_points.len()
                );
                let message = if uncovered.is_empty() {
                    String::new()
                } else {
                    format!("outside every probe's influence: {}", uncovered.join(", "))
                };
                self.result(check, pass_or_fail(uncovered.is_empty()), figure, message, None, 0.0)
            }
            Kind::View {
                camera,
                size,
                set,
                reference,
                mean,
                p99,
            } => {
                let view = View {
                    camera: camera.clone(),
                    size: *size,
                    set: set.clone(),
                };
                let actual = self.render(&view)?;
                let reference = match reference {
                    Some(rel) => self.file.parent().unwrap_or(Path::new(".")).join(rel),
                    None => format::reference_dir(self.file).join(format!("{}.png", check.name)),
                };
                self.compare_view(check, &actual, &reference, (*mean, *p99))?
            }
            Kind::Changes {
                view,
                set,
                at_least,
                at_most,
            } => {
                let before = self.render(view)?;
                let mut changed = view.clone();
                changed.set.extend(set.iter().cloned());
                let after = self.render(&changed)?;
                let (stats, map) = engine::flip::flip(&before, &after, 0.99);
                let actual = self.save(&check.name, "actual", &after)?;
                let reference = self.save(&check.name, "reference", &before)?;
                let difference = self.save_rgb(&check.name, "difference", &map)?;
                let ok = at_least.is_none_or(|x| stats.mean >= x) && at_most.is_none_or(|x| stats.mean <= x);
                let bounds = [at_least.map(|x| format!(">= {x}")), at_most.map(|x| format!("<= {x}"))]
                    .into_iter()
                    .flatten()
                    .collect::<Vec<_>>()
                    .join(" and ");
                let message = if ok {
                    String::new()
                } else {
                    format!(
                        "`{}` changes the view by FLIP mean {:.4}; it must be {bounds}",
                        set.join(" "),
                        stats.mean
                    )
                };
                self.result(
                    check,
                    pass_or_fail(ok),
                    format!("FLIP mean {:.4} (must be {bounds})", stats.mean),
                    message,
                    Some(ViewImages {
                        reference: Some(reference),
                        actual,
                        difference: Some(difference),
                    }),
                    0.0,
                )
            }
            Kind::FrameBudget {
                ms,
                size,
                adapter,
                frames,
            } => {
                let renders = self.renders(scene)?;
                let name = renders.gpu.info.name.clone();
                if !name.to_lowercase().contains(&adapter.to_lowercase()) {
                    return Ok(self.result(
                        check,
                        Outcome::Skip,
                        format!("adapter `{name}`"),
                        format!("the budget is for adapters matching `{adapter}`"),
                        None,
                        0.0,
                    ));
                }
                let median = self.bench(*size, *frames)?;
                let message = if median <= *ms {
                    String::new()
                } else {
                    format!(
                        "median frame {median:.2} ms over the budget of {ms} ms at {}x{}",
                        size.0, size.1
                    )
                };
                self.result(
                    check,
                    pass_or_fail(median <= *ms),
                    format!("median {median:.2} ms (budget {ms} ms) on `{name}`"),
                    message,
                    None,
                    0.0,
                )
            }
        })
    }

    /// Compares a view with its approved image, or approves it.
    fn compare_view(
        &self,
        check: &Check,
        actual: &image::RgbaImage,
        reference: &Path,
        (mean, p99): (f32, f32),
    ) -> Result<CheckResult> {
        let approve = self.args.approve_all || self.args.approve.contains(&check.name);
        let actual_path = self.save(&check.name, "actual", actual)?;
        let existing = std::fs::read(reference).ok();
        let is_png = |bytes: &[u8]| bytes.starts_with(b"\x89PNG\r\n\x1a\n");
        if let Some(bytes) = existing.as_deref().filter(|b| !is_png(b)) {
            return Ok(self.result(
                check,
                Outcome::Fail,
                "not a PNG",
                format!(
                    "{} is there but is not a PNG ({} bytes); it is neither compared nor overwritten",
                    reference.display(),
                    bytes.len()
                ),
                None,
                0.0,
            ));
        }
        if approve {
            let folder = self.file.parent().unwrap_or(Path::new("."));
            confined(reference, folder)?;
            if let Some(dir) = reference.parent() {
                std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
            }
            actual
                .save_with_format(reference, image::ImageFormat::Png)
                .with_context(|| format!("writing {}", reference.display()))?;
            return Ok(self.result(
                check,
                Outcome::Approved,
                "",
                format!("wrote {}", reference.display()),
                Some(ViewImages {
                    reference: Some(reference.to_path_buf()),
                    actual: actual_path,
                    difference: None,
                }),
                0.0,
            ));
        }
        let Ok(approved) = image::open(reference) else {
            return Ok(self.result(
                check,
                Outcome::Fail,
                "no approved image",
                format!(
                    "{} is missing: look at {}, then approve it with `game check {} --approve {}`",
                    reference.display(),
                    actual_path.display(),
                    self.file.display(),
                    check.name
                ),
                Some(ViewImages {
                    reference: None,
                    actual: actual_path,
                    difference: None,
                }),
                0.0,
            ));
        };
        let approved = approved.to_rgba8();
        let reference_copy = self.save(&check.name, "reference", &approved)?;
        if approved.dimensions() != actual.dimensions() {
            return Ok(self.result(
                check,
                Outcome::Fail,
                format!("size {:?} against {:?}", actual.dimensions(), approved.dimensions()),
                "the approved image has another size",
                Some(ViewImages {
                    reference: Some(reference_copy),
                    actual: actual_path,
                    difference: None,
                }),
                0.0,
            ));
        }
        let (stats, map) = engine::flip::flip(&approved, actual, 0.99);
        let difference = self.save_rgb(&check.name, "difference", &map)?;
        let ok = stats.mean <= mean && stats.percentile_value <= p99;
        let message = if ok {
            String::new()
        } else {
            format!(
                "the view moved (limits: mean {mean}, p99 {p99}); see {}; approve with `game check {} --approve {}`",
                difference.display(),
                self.file.display(),
                check.name
            )
        };
        Ok(self.result(
            check,
            if ok { Outcome::Pass } else { Outcome::Fail },
            format!("FLIP mean {:.4} / p99 {:.4}", stats.mean, stats.percentile_value),
            message,
            Some(ViewImages {
                reference: Some(reference_copy),
                actual: actual_path,
                difference: Some(difference),
            }),
            0.0,
        ))
    }

    fn save(&self, name: &str, what: &str, image: &image::RgbaImage) -> Result<PathBuf> {
        self.write_png(name, what, |path| image.save(path))
    }

    fn save_rgb(&self, name: &str, what: &str, image: &image::RgbImage) -> Result<PathBuf> {
        self.write_png(name, what, |path| image.save(path))
    }

    /// `<out>/<name>-<what>.png`, written by `save`.
    fn write_png(&self, name: &str, what: &str, save: impl FnOnce(&Path) -> image::ImageResult<()>) -> Result<PathBuf> {
        std::fs::create_dir_all(&self.out_dir).with_context(|| format!("creating {}", self.out_dir.display()))?;
        let path = self.out_dir.join(format!("{name}-{what}.png"));
        save(&path).with_context(|| format!("writing {}", path.display()))?;
        Ok(path)
    }

    /// The adapter and renderer, made on first use. The probes come from their bakes when
    /// current, else are baked in memory (nothing written without --bake).
    fn renders(&mut self, scene: &Scene) -> Result<&mut Renders> {
        if self.renders.is_none() {
            let gpu = Gpu::headless()?;
            let mut renderer = Renderer::new(&gpu, OffscreenTarget::FORMAT, &scene.settings)?;
            let dir = probe_cache::bake_dir(&self.scene_path);
            let current = probe_cache::bake_status(scene, &dir)
                .iter()
                .all(|(_, why)| why.is_none());
            if current {
                sync_bakes(&mut renderer, &gpu, scene, &dir, false)?;
            } else {
                renderer.bake_probes(&gpu, &scene.world, &scene.assets, &scene.settings, |_, _, _| {})?;
            }
            self.renders = Some(Renders { gpu, renderer });
        }
        Ok(self.renders.as_mut().expect("made above"))
    }

    /// Bakes the stale probes and writes them (`--bake`).
    fn bake_and_write(&mut self, scene: &Scene) -> Result<()> {
        let gpu = Gpu::headless()?;
        let mut renderer = Renderer::new(&gpu, OffscreenTarget::FORMAT, &scene.settings)?;
        sync_bakes(
            &mut renderer,
            &gpu,
            scene,
            &probe_cache::bake_dir(&self.scene_path),
            false,
        )?;
        self.renders = Some(Renders { gpu, renderer });
        Ok(())
    }

    /// Renders `view` of a fresh load of the scene (a path view advances its world).
    fn render(&mut self, view: &View) -> Result<image::RgbaImage> {
        let mut scene = Scene::load(&self.scene_path)?;
        let mut settings: RenderSettings = scene.settings;
        settings.apply_overrides(&view.set)?;
        let aspect = view.size.0 as f32 / view.size.1.max(1) as f32;
        let lens = scene.world.query::<&Camera>().iter().next().cloned().unwrap_or(Camera {
            name: "check".into(),
            fov_y_deg: 60.0,
            near: 0.05,
            far: 200.0,
        });
        // A path view's switch events up to its time are made as play makes them: its
        // re-baker then re-bakes the probes they change.
        let mut switches = Vec::new();
        let mut before_switches = None;
        let camera = match &view.camera {
            CameraSpec::Scene(name) => crate::session::camera_view(&scene, Some(name), aspect)?,
            CameraSpec::Path(name, time) => {
                let path = scene.camera_path(name)?.clone();
                // The loader keeps events in time order, as play makes them.
                for event in path.events.iter().filter(|e| e.time <= *time) {
                    switches.push(crate::session::switch_target(&scene, &event.switch, &event.state)?);
                }
                if !switches.is_empty() {
                    // The bakes of the scene as loaded, nothing written (as `renders`).
                    let gpu = &self.renders(&scene)?.gpu;
                    before_switches = Some(crate::session::renderer_without_writing(
                        gpu,
                        &scene,
                        OffscreenTarget::FORMAT,
                    )?);
                }
                // The world moves as in `game play --path`, on its 30 Hz clock.
                let steps = (time * 30.0).round() as u32;
                for _ in 0..steps {
                    engine::systems::tick(&mut scene.world, 1.0 / 30.0);
                }
                let t: Transform = path.sample(*time);
                CameraView::new(&lens, &GlobalTransform(t.matrix()), aspect)
            }
            CameraSpec::LookAt(eye, target) => {
                let t = Transform::looking_at((*eye).into(), (*target).into(), engine::glam::Vec3::Y);
                CameraView::new(&lens, &GlobalTransform(t.matrix()), aspect)
            }
        };
        if let Some(mut renderer) = before_switches {
            // Play's re-bake of what the switches change, at the path's time.
            let gpu = &self.renders(&scene)?.gpu;
            crate::session::switch_as_play(&mut renderer, gpu, &mut scene, &switches)?;
            renderer.prepare_variants(gpu, &scene.world, &scene.assets, &settings)?;
            return Ok(renderer.render_image(gpu, &scene.world, &scene.assets, &settings, &camera, view.size)?);
        }
        let renders = self.renders(&scene)?;
        // Each view loads the scene anew: its meshes are uploaded again.
        renders.renderer.forget_scene_assets();
        renders
            .renderer
            .prepare_variants(&renders.gpu, &scene.world, &scene.assets, &settings)?;
        Ok(renders
            .renderer
            .render_image(&renders.gpu, &scene.world, &scene.assets, &settings, &camera, view.size)?)
    }

    /// The median frame time of `frames` frames at `size` from the scene's first camera,
    /// after a warm-up, each frame waited for.
    fn bench(&mut self, size: (u32, u32), frames: u32) -> Result<f64> {
        let mut scene = Scene::load(&self.scene_path)?;
        let camera = crate::session::find_camera(&scene, None)?;
        let aspect = size.0 as f32 / size.1 as f32;
        let renders = self.renders(&scene)?;
        renders.renderer.forget_scene_assets();
        let target = OffscreenTarget::new(&renders.gpu.device, size);
        let mut times = Vec::new();
        for i in 0..frames.max(1) + 3 {
            let start = Instant::now();
            engine::systems::tick(&mut scene.world, 1.0 / 30.0);
            let view = CameraView::of_entity(&scene.world, camera, aspect)
                .ok_or_else(|| anyhow!("camera without transform"))?;
            let output = FrameOutput {
                view: &target.view,
                format: target.format,
                size,
            };
            renders.renderer.render(
                &renders.gpu,
                &scene.world,
                &scene.assets,
                &scene.settings,
                &view,
                output,
            )?;
            renders.gpu.wait_idle();
            if i >= 3 {
                times.push(start.elapsed().as_secs_f64() * 1e3);
            }
        }
        times.sort_by(f64::total_cmp);
        Ok(times[times.len() / 2])
    }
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
