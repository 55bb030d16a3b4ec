//! Golden images compared with FLIP (nv-flip). References live in `tests/golden/`.
//! A missing reference fails; only `UPDATE_GOLDEN=1` writes one. On failure the actual
//! image and FLIP's error map are written to `target/test-images/` as
//! `NAME-actual.png` and `NAME-difference.png`.

use crate::{out_dir, repo_root};
use anyhow::{bail, Context, Result};

/// Per-test FLIP limits: the mean error and the error at a percentile.
#[derive(Clone, Copy, Debug)]
pub struct Thresholds {
    pub mean: f32,
    pub percentile: f32,
    pub percentile_max: f32,
}

impl Default for Thresholds {
    /// Tight enough that a moved object, a wrong colour or a flipped image fails; loose
    /// enough for rasterisation differences between drivers.
    fn default() -> Self {
        Thresholds {
            mean: 0.01,
            percentile: 0.99,
            percentile_max: 0.2,
        }
    }
}

pub use engine::flip::{flip, FlipStats};

/// Compares `actual` with `tests/golden/NAME.png`.
pub fn check(name: &str, actual: &image::RgbaImage, limits: Thresholds) -> Result<FlipStats> {
    let reference_path = repo_root().join("tests/golden").join(format!("{name}.png"));
    if std::env::var("UPDATE_GOLDEN").is_ok_and(|v| v == "1") {
        actual
            .save(&reference_path)
            .with_context(|| format!("writing {}", reference_path.display()))?;
        eprintln!("UPDATE_GOLDEN=1: wrote {}", reference_path.display());
    }
    let actual_path = out_dir().join(format!("{name}-actual.png"));
    let Ok(reference) = image::open(&reference_path) else {
        actual.save(&actual_path)?;
        bail!(
            "missing reference {} (the actual image is at {}; look at it, then run with UPDATE_GOLDEN=1 to accept it)",
            reference_path.display(),
            actual_path.display()
        );
    };
    let reference = reference.to_rgba8();
    if reference.dimensions() != actual.dimensions() {
        actual.save(&actual_path)?;
        bail!(
            "{name}: reference is {:?}, actual is {:?}",
            reference.dimensions(),
            actual.dimensions()
        );
    }
    let (stats, map) = flip(&reference, actual, limits.percentile);
    eprintln!(
        "{name}: FLIP mean {:.5} (limit {}), p{} {:.5} (limit {})",
        stats.mean,
        limits.mean,
        limits.percentile * 100.0,
        stats.percentile_value,
        limits.percentile_max
    );
    if stats.mean > limits.mean || stats.percentile_value > limits.percentile_max {
        actual.save(&actual_path)?;
        let diff_path = out_dir().join(format!("{name}-difference.png"));
        map.save(&diff_path)?;
        bail!(
            "{name}: FLIP mean {:.5} / p{} {:.5} exceed {} / {}; see {} and {}",
            stats.mean,
            limits.percentile * 100.0,
            stats.percentile_value,
            limits.mean,
            limits.percentile_max,
            actual_path.display(),
            diff_path.display()
        );
    }
    Ok(stats)
}
