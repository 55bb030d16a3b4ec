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
    let bytes = engine::assets::read_asset_file(path).map_err(|e| BadChecksFile(e.to_string()))?;
    let text = String::from_utf8(bytes).map_err(|_| BadChecksFile(format!("{}: not UTF-8 text", path.display())))?;
    parse(path, &text)
}

/// Parses the text of a checks file; `path` names it in errors.
pub fn parse(path: &Path, text: &str) -> Result<ChecksFile, BadChecksFile> {
    let file: ChecksFile = ron::Options::default().from_str(text).map_err(|e| {
        BadChecksFile(format!(
            "{}:{}:{}: {}",
            path.display(),
            e.span.start.line,
            e.span.start.col,
            e.code
        ))
    })?;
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
    }
    Ok(file)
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
