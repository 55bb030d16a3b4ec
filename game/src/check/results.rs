//! What a run of the checks takes and gives: its command-line arguments (`CheckArgs`)
//! and each check's result (`CheckResult`: outcome, figure, message, images). Below the
//! runner, the view checks and the reports, which all read or make them.

use std::path::PathBuf;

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
