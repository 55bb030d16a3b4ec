//! The Khronos glTF-Validator (npm `gltf-validator`, run by `tests/oracle/validate.mjs`)
//! as the oracle for the engine's whole-file glTF checks, over the project's corpus: the
//! Khronos samples, the fuzz regressions, the malformed cases of
//! `tests/data/gltf/invalid/` and the level's generated models.
//!
//! The engine is held to the validator in four ways:
//! 1. a file the validator finds an error in is never loaded silently: the engine reports
//!    an error, or reports each of the validator's errors as a warning it loads around
//!    (`gltf_check::CODES` says which and how);
//! 2. for the curated files, every validator error whose code the engine implements is
//!    reported by the engine with that code at the same JSON pointer;
//! 3. a file the validator passes loads, unless it needs what the engine lacks (a
//!    required extension it does not support, or an enum value the validator only warns
//!    about, such as an unknown accessor type);
//! 4. whenever the engine reports one of the validator's codes, the validator reports it
//!    at the same pointer (no invented problems, the rotation tolerance included).
//!
//! `scripts/test` and `.ci/run` install the validator (`npm ci --prefix tests/oracle`).
//! Without it this test fails: it never passes by skipping.

use engine::assets::gltf_check::{self, Finding, Severity};
use engine::assets::gltf_import::import_gltf;
use engine::assets::Assets;
use scene_tests::repo_root;
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
struct Issue {
    code: String,
    pointer: String,
}

struct Verdict {
    errors: Vec<Issue>,
    warnings: Vec<Issue>,
}

/// Runs the validator over `files` in one process.
fn validate(files: &[PathBuf]) -> BTreeMap<PathBuf, Verdict> {
    let oracle = repo_root().join("tests/oracle");
    assert!(
        oracle.join("node_modules/gltf-validator").is_dir(),
        "the Khronos validator is not installed: run `npm ci --prefix tests/oracle` (scripts/test does)"
    );
    let out = Command::new("node")
        .arg(oracle.join("validate.mjs"))
        .args(files)
        .output()
        .expect("node runs (install Node.js: apt-get install nodejs npm)");
    assert!(
        out.status.success(),
        "validator failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: Value = serde_json::from_slice(&out.stdout).expect("validator prints JSON");
    let issues = |v: &Value| -> Vec<Issue> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|i| Issue {
                code: i["code"].as_str().unwrap().to_string(),
                pointer: i["pointer"].as_str().unwrap().to_string(),
            })
            .collect()
    };
    files
        .iter()
        .map(|f| {
            let v = &report[f.to_str().unwrap()];
            assert!(
                v["fatal"].is_null(),
                "{}: the validator crashed: {}",
                f.display(),
                v["fatal"]
            );
            (
                f.clone(),
                Verdict {
                    errors: issues(&v["errors"]),
                    warnings: issues(&v["warnings"]),
                },
            )
        })
        .collect()
}

fn engine_findings(file: &Path) -> Vec<Finding> {
    let bytes = std::fs::read(file).unwrap();
    let mut assets = Assets::default();
    import_gltf(file, &bytes, &mut assets).findings.0
}

fn files_in(dir: &str, curated: bool) -> Vec<(PathBuf, bool)> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(repo_root().join(dir))
        .unwrap_or_else(|e| panic!("{dir}: {e}"))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "gltf" || x == "glb"))
        .collect();
    files.sort();
    assert!(!files.is_empty(), "{dir} holds no glTF files");
    files.into_iter().map(|f| (f, curated)).collect()
}

/// The corpus, each file with whether it is curated (rule 2 applies: fuzz inputs are
/// broken in many ways at once, and the engine stops at the first stage with errors).
fn corpus() -> Vec<(PathBuf, bool)> {
    [
        files_in("tests/data/gltf", true),
        files_in("tests/data/gltf/invalid", true),
        files_in("tests/data/fuzz/gltf", false),
        files_in("assets/models", true),
    ]
    .concat()
}

fn issue(f: &Finding) -> Issue {
    Issue {
        code: f.code.to_string(),
        pointer: f.pointer.clone(),
    }
}

/// Checks the four rules for each file; returns the failures, one line each.
fn compare(files: &[(PathBuf, bool)]) -> Vec<String> {
    let paths: Vec<PathBuf> = files.iter().map(|(f, _)| f.clone()).collect();
    let verdicts = validate(&paths);
    let mut failures = Vec::new();
    for (file, curated) in files {
        let name = file.strip_prefix(repo_root()).unwrap_or(file).display().to_string();
        let verdict = &verdicts[file];
        let findings = engine_findings(file);
        let engine_errors: Vec<Issue> = findings
            .iter()
            .filter(|f| f.severity == Severity::Error)
            .map(issue)
            .collect();
        let loaded_around: Vec<Issue> = findings
            .iter()
            .filter(|f| f.severity == Severity::Warning)
            .map(issue)
            .collect();
        eprintln!(
            "{name}: validator errors {:?}; engine {:?}",
            verdict.errors.iter().map(|i| &i.code).collect::<Vec<_>>(),
            findings.iter().map(|f| f.to_string()).collect::<Vec<_>>()
        );
        // 1. Never loaded silently.
        if !verdict.errors.is_empty()
            && engine_errors.is_empty()
            && !verdict.errors.iter().all(|e| loaded_around.contains(e))
        {
            failures.push(format!(
                "{name}: the validator reports {:?}, the engine loads it without reporting them",
                verdict.errors
            ));
        }
        // 2. The engine's codes, at the validator's pointers.
        if *curated {
            for e in &verdict.errors {
                let implemented = gltf_check::CODES.iter().any(|c| c.validator && c.code == e.code);
                if implemented && !findings.iter().any(|f| issue(f) == *e) {
                    failures.push(format!("{name}: the engine misses {} at {}", e.code, e.pointer));
                }
            }
        }
        // 3. What the validator passes loads.
        // What the engine cannot do: its own codes (a required extension it lacks), and
        // what the validator only warns about but the engine cannot read.
        let lacks_capability = engine_errors.iter().all(|e| {
            let own = gltf_check::CODES.iter().any(|c| c.code == e.code && !c.validator);
            own || verdict.warnings.contains(e)
        });
        if verdict.errors.is_empty() && !engine_errors.is_empty() && !lacks_capability {
            failures.push(format!(
                "{name}: the validator passes it, the engine reports {engine_errors:?}"
            ));
        }
        // 4. No invented problems.
        for f in &findings {
            let validator_code = gltf_check::CODES.iter().any(|c| c.validator && c.code == f.code);
            let reported = verdict.errors.iter().chain(&verdict.warnings).any(|i| *i == issue(f));
            if validator_code && !reported {
                failures.push(format!("{name}: the engine reports {f}; the validator does not"));
            }
        }
    }
    failures
}

#[test]
fn the_engine_agrees_with_the_khronos_validator_on_the_corpus() {
    let files = corpus();
    let failures = compare(&files);
    assert!(
        failures.is_empty(),
        "{} disagreement(s):\n{}",
        failures.len(),
        failures.join("\n")
    );
    eprintln!("{} files agree", files.len());
}

/// The rotation tolerance, at its edge: quaternions just inside and just outside the
/// validator's 0.00769 from unit length, on both sides.
#[test]
fn rotation_tolerance_matches_the_validator() {
    let dir = std::env::temp_dir().join(format!("gltf-rotation-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut files = Vec::new();
    for length in [0.99, 0.9921, 0.9929, 1.0, 1.0071, 1.0079, 1.02] {
        let a = std::f64::consts::FRAC_1_SQRT_2 * length;
        let doc = serde_json::json!({
            "asset": {"version": "2.0"},
            "nodes": [{"rotation": [a, 0.0, 0.0, a], "children": [1]}, {"name": "leaf"}],
            "scenes": [{"nodes": [0]}], "scene": 0,
        });
        let file = dir.join(format!("rotation_{length}.gltf"));
        std::fs::write(&file, serde_json::to_vec(&doc).unwrap()).unwrap();
        files.push((file, true));
    }
    let verdicts = validate(&files.iter().map(|(f, _)| f.clone()).collect::<Vec<_>>());
    let flagged_by_validator = files
        .iter()
        .filter(|(f, _)| verdicts[f].errors.iter().any(|e| e.code == "ROTATION_NON_UNIT"))
        .count();
    // The edge is crossed: the check is not vacuous on either side.
    assert_eq!(
        flagged_by_validator, 4,
        "lengths 0.99, 0.9921, 1.0079, 1.02 are outside"
    );
    let failures = compare(&files);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
