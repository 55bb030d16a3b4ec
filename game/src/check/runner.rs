//! Running one checks file: the scene loaded once (its warnings captured), stale probes
//! baked first under `--bake`, then each check in turn, pass, fail or skip with its
//! figure; a View compared with its approved image by FLIP, or approved. Input: the
//! parsed checks; output: one `CheckResult` per check.

use super::files::confined;
use super::format::{self, BadChecksFile, Check, Kind, View};
use super::results::{CheckArgs, CheckResult, Outcome, ViewImages};
use anyhow::{Context, Result};
use engine::components::ReflectionProbe;
use engine::gpu::Gpu;
use engine::render::probes::cache;
use engine::render::Renderer;
use engine::scene::Scene;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The GPU side of a file's checks, made on first need: the adapter and a renderer with
/// the scene's probes (loaded when current, else baked in memory).
pub(super) struct Renders {
    pub(super) gpu: Gpu,
    pub(super) renderer: Renderer,
}

pub(super) struct FileRun<'a> {
    pub(super) args: &'a CheckArgs,
    pub(super) file: &'a Path,
    pub(super) scene_path: PathBuf,
    /// Where actual and difference images go.
    pub(super) out_dir: PathBuf,
    pub(super) renders: Option<Renders>,
}

/// Runs the checks of one file. A check that turns out to check nothing once its scene is
/// loaded (a ProxyFit over no directions) is a bad checks file: the error, not a result.
pub(super) fn run_file(args: &CheckArgs, file: &Path, checks: &[Check], out_dir: &Path) -> Result<Vec<CheckResult>> {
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
    let (loaded, warnings) = crate::app::log_capture::capture_warnings(|| Scene::load(&scene_path));
    let scene = match loaded {
        Ok(scene) => scene,
        Err(e) => {
            // Nothing can be checked on a scene that does not load.
            return Ok(checks
                .iter()
                .map(|c| run.result(c, Outcome::Fail, "", format!("the scene does not load: {e}"), None, 0.0))
                .collect());
        }
    };
    let mut bake_note = String::new();
    if args.bake {
        // Whether a bake is current depends on the atlas's formats, so on the adapter.
        match run.bake_and_write(&scene) {
            Ok(0) => {}
            Ok(baked) => bake_note = format!("baked {baked} stale probe(s) first"),
            Err(e) => bake_note = format!("baking failed: {e:#}"),
        }
    }
    checks
        .iter()
        .map(|check| {
            let start = Instant::now();
            let mut r = match run.check(check, &scene, &warnings) {
                Ok(r) => r,
                // A check that turns out, its scene loaded, to compare nothing is a bad checks
                // file: the run stops with it (exit 2), since a pass would say nothing.
                Err(e) if e.downcast_ref::<BadChecksFile>().is_some() => return Err(e),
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
            Ok(r)
        })
        .collect()
}

pub(super) fn kind_name(kind: &Kind) -> &'static str {
    match kind {
        Kind::View { .. } => "View",
        Kind::BakesCurrent => "BakesCurrent",
        Kind::LoadsClean { .. } => "LoadsClean",
        Kind::ProbeCoverage { .. } => "ProbeCoverage",
        Kind::Changes { .. } => "Changes",
        Kind::FrameBudget { .. } => "FrameBudget",
        Kind::ProxyFit { .. } => "ProxyFit",
    }
}

impl FileRun<'_> {
    pub(super) fn result(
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

    pub(super) fn check(&mut self, check: &Check, scene: &Scene, warnings: &[String]) -> Result<CheckResult> {
        let pass_or_fail = |ok: bool| if ok { Outcome::Pass } else { Outcome::Fail };
        Ok(match &check.check {
            Kind::BakesCurrent => {
                // Current for this adapter's atlas (its formats are what `bake.format`
                // stands for here).
                let formats = self.renders(scene)?.renderer.probe_formats();
                let status = cache::bake_status(scene, &cache::bake_dir(&self.scene_path), formats);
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
            Kind::ProxyFit {
                probe,
                max_mean_deg,
                max_p95_deg,
            } => {
                let found = crate::commands::probes::probe_named(scene, probe)?;
                let error = crate::commands::probes::error_of(scene, &found);
                if error.measured == 0 {
                    // No reflector sees a surface of the room: the figures are over
                    // nothing, and a pass would say nothing.
                    let (line, column) = check.at;
                    return Err(BadChecksFile(format!(
                        "{}:{line}:{column}: check `{}`: no reflector of the scene sees a surface around `{probe}` \
                         (0 directions measured), so a ProxyFit has nothing to compare",
                        self.file.display(),
                        check.name
                    ))
                    .into());
                }
                let over: Vec<String> = [
                    ("mean", error.mean_deg, *max_mean_deg),
                    ("95th percentile", error.p95_deg, *max_p95_deg),
                ]
                .iter()
                .filter(|(_, value, max)| value > max)
                .map(|(what, value, max)| format!("{what} {value:.2}° over {max}°"))
                .collect();
                let message = if over.is_empty() {
                    String::new()
                } else {
                    format!(
                        "`{probe}`'s proxy box is off its room: {} (see `game probes --fit {probe} {}`)",
                        over.join(", "),
                        self.scene_path.display()
                    )
                };
                self.result(
                    check,
                    pass_or_fail(over.is_empty()),
                    format!(
                        "mean {:.2}° p95 {:.2}° (limits {max_mean_deg}°, {max_p95_deg}°)",
                        error.mean_deg, error.p95_deg
                    ),
                    message,
                    None,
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
    pub(super) fn compare_view(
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

    pub(super) fn save(&self, name: &str, what: &str, image: &image::RgbaImage) -> Result<PathBuf> {
        self.write_png(name, what, |path| image.save(path))
    }

    pub(super) fn save_rgb(&self, name: &str, what: &str, image: &image::RgbImage) -> Result<PathBuf> {
        self.write_png(name, what, |path| image.save(path))
    }

    /// `<out>/<name>-<what>.png`, written by `save`.
    pub(super) fn write_png(
        &self,
        name: &str,
        what: &str,
        save: impl FnOnce(&Path) -> image::ImageResult<()>,
    ) -> Result<PathBuf> {
        std::fs::create_dir_all(&self.out_dir).with_context(|| format!("creating {}", self.out_dir.display()))?;
        let path = self.out_dir.join(format!("{name}-{what}.png"));
        save(&path).with_context(|| format!("writing {}", path.display()))?;
        Ok(path)
    }
}
