//! The checks file beside a scene, `<scene>.checks.ron`: a list of named checks, each of
//! one kind. Parsing reports the file, line and column of a mistake, as scene files do;
//! unknown fields are errors.
//!
//! ```ron
//! (checks: [
//!     (name: "hall", check: View(camera: Scene("main"), size: (320, 180))),
//!     (name: "tour_2s", check: View(camera: Path("tour", 2.0), mean: 0.02)),
//!     (name: "bakes", check: BakesCurrent),
//!     (name: "clean", check: LoadsClean(allowed: [])),
//!     (name: "coverage", check: ProbeCoverage(path: Some("tour"))),
//!     (name: "mirror", check: Changes(view: (camera: Scene("main")), set: ["lc.correction=false"], at_least: Some(0.02))),
//!     (name: "budget", check: FrameBudget(ms: 40.0, size: (960, 540), adapter: "nvidia")),
//!     (name: "hall_box", check: ProxyFit(probe: "hall_probe", max_mean_deg: 2.0, max_p95_deg: 12.0)),
//! ])
//! ```

use serde::Deserialize;
use std::path::{Path, PathBuf};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChecksFile {
    pub checks: Vec<Check>,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Check {
    pub name: String,
    pub check: Kind,
    /// Line and column of the check's name in its file, for errors found after parsing.
    #[serde(skip)]
    pub at: (usize, usize),
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Kind {
    /// A rendered view against its approved image.
    View {
        camera: CameraSpec,
        #[serde(default = "default_size")]
        size: (u32, u32),
        #[serde(default)]
        set: Vec<String>,
        /// The approved image, relative to the checks file; by default
        /// `<scene>.checks/<name>.png`.
        #[serde(default)]
        reference: Option<PathBuf>,
        /// FLIP limits: the mean error, and the error at the 99th percentile.
        #[serde(default = "default_mean")]
        mean: f32,
        #[serde(default = "default_p99")]
        p99: f32,
    },
    /// Every probe's bake on disk was made from the scene as it is.
    BakesCurrent,
    /// The scene loads with no warning but those whose text contains an allowed one.
    LoadsClean {
        #[serde(default)]
        allowed: Vec<String>,
    },
    /// Every point, and every sample along a camera path, lies inside some probe's
    /// influence box.
    ProbeCoverage {
        #[serde(default)]
        points: Vec<[f32; 3]>,
        #[serde(default)]
        path: Option<String>,
        #[serde(default = "default_samples")]
        samples: u32,
    },
    /// Settings change a view by at least / at most a FLIP mean.
    Changes {
        view: View,
        set: Vec<String>,
        #[serde(default)]
        at_least: Option<f32>,
        #[serde(default)]
        at_most: Option<f32>,
    },
    /// The probe's proxy box is close to its room: the lookup error figures of
    /// `game probes` (mean and 95th percentile, in degrees) within the limits.
    ProxyFit {
        probe: String,
        max_mean_deg: f32,
        max_p95_deg: f32,
    },
    /// The bench's median frame at `size` stays within `ms`, on adapters whose name
    /// contains `adapter` (case-insensitive); skipped on others.
    FrameBudget {
        ms: f64,
        size: (u32, u32),
        adapter: String,
        #[serde(default = "default_frames")]
        frames: u32,
    },
}

fn default_samples() -> u32 {
    32
}

fn default_frames() -> u32 {
    20
}

/// Where a view looks from.
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub enum CameraSpec {
    /// A camera entity of the scene, by name.
    Scene(String),
    /// A camera path of the scene at a time in seconds (the world advanced to it too,
    /// as `game play --path` does).
    Path(String, f32),
    /// An explicit eye position and the point it looks at (the scene's first camera's
    /// lens).
    LookAt([f32; 3], [f32; 3]),
}

/// A view of the scene: a camera, a size and `--set` overrides.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct View {
    pub camera: CameraSpec,
    #[serde(default = "default_size")]
    pub size: (u32, u32),
    #[serde(default)]
    pub set: Vec<String>,
}

fn default_size() -> (u32, u32) {
    (320, 180)
}

fn default_mean() -> f32 {
    0.01
}

fn default_p99() -> f32 {
    0.2
}

/// A checks file that could not be read or parsed, with where.
#[derive(Debug)]
pub struct BadChecksFile(pub String);

impl std::fmt::Display for BadChecksFile {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BadChecksFile {}

/// Reads and parses a checks file; names repeated within it are an error too.
pub fn load(path: &Path) -> Result<ChecksFile, BadChecksFile> {
    let bytes = engine::files::read_asset_file(path).map_err(|e| BadChecksFile(e.to_string()))?;
    let text = String::from_utf8(bytes).map_err(|_| BadChecksFile(format!("{}: not UTF-8 text", path.display())))?;
    parse(path, &text)
}

/// Parses the text of a checks file; `path` names it in errors.
pub fn parse(path: &Path, text: &str) -> Result<ChecksFile, BadChecksFile> {
    // As scene files: `Some(…)` is never needed.
    let options = ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME);
    let mut file: ChecksFile = options.from_str(text).map_err(|e| {
        BadChecksFile(format!(
            "{}:{}:{}: {}",
            path.display(),
            e.span.start.line,
            e.span.start.col,
            e.code
        ))
    })?;
    for c in &mut file.checks {
        c.at = position_of(text, &c.name);
    }
    let mut seen = std::collections::HashSet::new();
    for c in &file.checks {
        if !seen.insert(c.name.as_str()) {
            return Err(BadChecksFile(format!(
                "{}: check name `{}` is used twice",
                path.display(),
                c.name
            )));
        }
        if c.name.is_empty() || c.name.contains(['/', '\\']) {
            return Err(BadChecksFile(format!(
                "{}: check name `{}` must be non-empty, without slashes (it names the image file)",
                path.display(),
                c.name
            )));
        }
        if let Err(what) = validate(&c.check) {
            let (line, column) = c.at;
            return Err(BadChecksFile(format!(
                "{}:{line}:{column}: check `{}`: {what}",
                path.display(),
                c.name
            )));
        }
    }
    Ok(file)
}

/// Largest view edge, as `game render` allows.
pub const MAX_VIEW_EDGE: u32 = 8192;
/// Most samples along a camera path a ProbeCoverage check takes.
pub const MAX_SAMPLES: u32 = 100_000;
/// Most frames a FrameBudget check renders.
pub const MAX_FRAMES: u32 = 10_000;

/// Line and column (1-based) of the check named `name` in `text`: where its name is.
fn position_of(text: &str, name: &str) -> (usize, usize) {
    let at = text.find(&format!("\"{name}\"")).unwrap_or(0);
    let line = text[..at].matches('\n').count() + 1;
    let column = at - text[..at].rfind('\n').map_or(0, |n| n + 1) + 1;
    (line, column)
}

fn check_size(what: &str, (w, h): (u32, u32)) -> Result<(), String> {
    if !(1..=MAX_VIEW_EDGE).contains(&w) || !(1..=MAX_VIEW_EDGE).contains(&h) {
        return Err(format!(
            "{what} ({w}, {h}) must be 1 to {MAX_VIEW_EDGE} pixels each way"
        ));
    }
    Ok(())
}

fn check_camera(camera: &CameraSpec) -> Result<(), String> {
    match camera {
        CameraSpec::Scene(_) => Ok(()),
        CameraSpec::Path(_, time) if !time.is_finite() || *time < 0.0 => Err(format!(
            "the path time {time} must be a finite number of seconds, 0 or more"
        )),
        CameraSpec::Path(..) => Ok(()),
        CameraSpec::LookAt(eye, target) => {
            if eye.iter().chain(target).any(|v| !v.is_finite()) {
                Err("the eye and the target must be finite".into())
            } else if eye == target {
                Err(format!("the eye {eye:?} is the target: no direction to look in"))
            } else {
                Ok(())
            }
        }
    }
}

fn check_reference(reference: &Path) -> Result<(), String> {
    use std::path::Component;
    if reference.extension().and_then(|e| e.to_str()) != Some("png") {
        return Err(format!("reference {} must be a .png file", reference.display()));
    }
    // Relative to the checks file, and never out of its folder: `--approve` writes it.
    let mut depth = 0i32;
    for part in reference.components() {
        match part {
            Component::Normal(_) => depth += 1,
            Component::CurDir => {}
            Component::ParentDir => depth -= 1,
            Component::RootDir | Component::Prefix(_) => {
                return Err(format!(
                    "reference {} must be relative to the checks file's folder, not absolute",
                    reference.display()
                ))
            }
        }
        if depth < 0 {
            return Err(format!(
                "reference {} leaves the checks file's folder",
                reference.display()
            ));
        }
    }
    Ok(())
}

/// A check that could check nothing, or holds a value out of range: why.
fn validate(check: &Kind) -> Result<(), String> {
    let limit = |what: &str, v: f32| {
        if v.is_finite() && v >= 0.0 {
            Ok(())
        } else {
            Err(format!("{what} {v} must be a finite number, 0 or more"))
        }
    };
    match check {
        Kind::View {
            camera,
            size,
            set,
            reference,
            mean,
            p99,
        } => {
            check_camera(camera)?;
            check_overrides(&[set])?;
            check_size("size", *size)?;
            limit("mean", *mean)?;
            limit("p99", *p99)?;
            reference.as_deref().map_or(Ok(()), check_reference)
        }
        Kind::BakesCurrent => Ok(()),
        Kind::LoadsClean { allowed } => match allowed.iter().any(|a| a.trim().is_empty()) {
            // Every warning's text contains the empty string: it would allow them all.
            true => Err("an empty `allowed` entry allows every warning: nothing is checked".into()),
            false => Ok(()),
        },
        Kind::ProbeCoverage { points, path, samples } => {
            if points.is_empty() && path.is_none() {
                return Err("no points and no path: nothing to check".into());
            }
            if points.iter().flatten().any(|v| !v.is_finite()) {
                return Err("points must be finite".into());
            }
            if path.is_some() && !(1..=MAX_SAMPLES).contains(samples) {
                return Err(format!("samples {samples} must be 1 to {MAX_SAMPLES}"));
            }
            Ok(())
        }
        Kind::Changes {
            view,
            set,
            at_least,
            at_most,
        } => {
            check_camera(&view.camera)?;
            check_size("view size", view.size)?;
            if set.is_empty() {
                return Err("no settings to change (`set` is empty): nothing to compare".into());
            }
            check_overrides(&[&view.set, set])?;
            if at_least.is_none() && at_most.is_none() {
                return Err("neither `at_least` nor `at_most`: nothing to compare".into());
            }
            for (what, v) in [("at_least", at_least), ("at_most", at_most)] {
                if let Some(v) = v {
                    limit(what, *v)?;
                }
            }
            if *at_least == Some(0.0) && at_most.is_none() {
                // Every difference, none included, is at least 0.
                return Err("`at_least: 0` alone passes on any image, an unchanged one too: nothing to compare".into());
            }
            if let (Some(lo), Some(hi)) = (at_least, at_most) {
                if lo > hi {
                    return Err(format!("at_least {lo} is above at_most {hi}: no figure passes"));
                }
            }
            Ok(())
        }
        Kind::ProxyFit {
            probe,
            max_mean_deg,
            max_p95_deg,
        } => {
            if probe.trim().is_empty() {
                return Err("no probe named: nothing to check".into());
            }
            limit("max_mean_deg", *max_mean_deg)?;
            limit("max_p95_deg", *max_p95_deg)
        }
        Kind::FrameBudget { ms, size, frames, .. } => {
            check_size("size", *size)?;
            if !ms.is_finite() || *ms <= 0.0 {
                return Err(format!("the budget {ms} ms must be a finite number above 0"));
            }
            if !(1..=MAX_FRAMES).contains(frames) {
                return Err(format!("frames {frames} must be 1 to {MAX_FRAMES}"));
            }
            Ok(())
        }
    }
}

/// The scene cameras a check looks through (by name): the scene must have each, checked
/// once it is loaded.
pub fn cameras_used(kind: &Kind) -> Vec<&str> {
    match kind {
        Kind::View {
            camera: CameraSpec::Scene(name),
            ..
        }
        | Kind::Changes {
            view: View {
                camera: CameraSpec::Scene(name),
                ..
            },
            ..
        } => vec![name.as_str()],
        _ => Vec::new(),
    }
}

/// The `--set` overrides a check renders with, each a value `--set` would take: a bad
/// one is a bad checks file, not a failed check.
fn check_overrides(sets: &[&Vec<String>]) -> Result<(), String> {
    let mut settings = engine::settings::RenderSettings::default();
    for set in sets {
        settings.apply_overrides(set).map_err(|e| format!("`set`: {e}"))?;
    }
    Ok(())
}

/// The camera paths a check looks along, with the time it looks at (none for a
/// ProbeCoverage, which samples the whole path). The scene must have each, and each
/// time must lie within its path: checked once the scene is loaded.
pub fn paths_used(kind: &Kind) -> Vec<(&str, Option<f32>)> {
    let camera = match kind {
        Kind::View { camera, .. } => Some(camera),
        Kind::Changes { view, .. } => Some(&view.camera),
        Kind::ProbeCoverage { path: Some(name), .. } => return vec![(name.as_str(), None)],
        _ => None,
    };
    match camera {
        Some(CameraSpec::Path(name, time)) => vec![(name.as_str(), Some(*time))],
        _ => Vec::new(),
    }
}

/// The scene a checks file belongs to: `default.checks.ron` → `default.ron`.
pub fn scene_of(checks: &Path) -> Option<PathBuf> {
    let name = checks.file_name()?.to_str()?;
    let stem = name.strip_suffix(".checks.ron")?;
    Some(checks.with_file_name(format!("{stem}.ron")))
}

/// The folder of approved images: `default.checks.ron` → `default.checks/`.
pub fn reference_dir(checks: &Path) -> PathBuf {
    let name = checks
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or("scene.checks.ron");
    checks.with_file_name(name.strip_suffix(".ron").unwrap_or(name))
}
