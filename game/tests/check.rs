//! `game check` end to end on a small room written here: approving views, a static wall
//! moved by a metre failing BakesCurrent and the view that shows it, a dynamic object's
//! move failing no bake check, a broken checks file (exit 2 naming file:line:column),
//! the JUnit structure CI servers read, and an HTML report whose images exist.

mod common;
use common::*;
use std::path::{Path, PathBuf};

/// The room: a mirror floor, an emissive static wall facing the camera (in the probe's
/// bake and in the view), a dynamic crate in view, one probe, one camera.
fn room(wall_z: f32, crate_x: f32) -> String {
    format!(
        r#"(
    settings: (ambient: (intensity: 0.4)),
    entities: [
        (name: "floor", transform: (scale: (6.0, 1.0, 8.0)), mesh: Some(Primitive(Plane)),
         material: Some((base_color: Some((0.9, 0.9, 0.9, 1.0)), metallic: Some(1.0), roughness: Some(0.05)))),
        (name: "wall", transform: (translation: (0.0, 1.5, {wall_z}), rotation_deg: (90.0, 0.0, 0.0), scale: (6.0, 1.0, 3.0)),
         mesh: Some(Primitive(Plane)),
         material: Some((base_color: Some((0.0, 0.0, 0.0, 1.0)), emissive: Some((0.9, 0.4, 0.1))))),
        (name: "crate", mobility: Dynamic, transform: (translation: ({crate_x}, 0.5, -1.0)), mesh: Some(Primitive(Cube)),
         material: Some((base_color: Some((0.2, 0.5, 0.9, 1.0))))),
        (name: "sun", transform: (translation: (0.0, 4.0, 2.0), look_at: Some((0.0, 0.0, 0.0))),
         light: Some((kind: Directional, intensity: 2.0))),
        (name: "probe", transform: (translation: (0.0, 1.5, 0.0), scale: (6.0, 3.0, 8.0)), probe: Some((resolution: 32))),
        (name: "camera", transform: (translation: (0.0, 1.6, 3.5), look_at: Some((0.0, 1.0, -3.0))),
         camera: Some((fov_y_deg: 60.0))),
    ],
)
"#
    )
}

const CHECKS: &str = r#"// The room's checks.
(
    checks: [
        (name: "front", check: View(camera: Scene("camera"), size: (96, 64))),
        (name: "bakes", check: BakesCurrent),
        (name: "clean", check: LoadsClean(allowed: [])),
        (name: "covered", check: ProbeCoverage(points: [(0.0, 1.0, 0.0), (2.5, 2.5, -3.5)])),
        (name: "uncovered", check: ProbeCoverage(points: [(0.0, 1.0, 0.0), (9.0, 1.0, 0.0)])),
        (name: "correction", check: Changes(view: (camera: Scene("camera"), size: (96, 64)), set: ["lc.correction=false"], at_least: Some(0.001))),
        (name: "budget_any", check: FrameBudget(ms: 1000000.0, size: (64, 48), adapter: "", frames: 2)),
        (name: "budget_none", check: FrameBudget(ms: 0.001, size: (64, 48), adapter: "", frames: 2)),
        (name: "budget_elsewhere", check: FrameBudget(ms: 1.0, size: (64, 48), adapter: "no-such-adapter")),
    ],
)
"#;

struct Room {
    dir: PathBuf,
}

impl Room {
    fn new(test: &str) -> Room {
        let dir = root().join("target/check-tests").join(test);
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let room = Room { dir };
        room.write(-4.0, 1.0);
        std::fs::write(room.dir.join("room.checks.ron"), CHECKS).unwrap();
        room
    }

    fn write(&self, wall_z: f32, crate_x: f32) {
        std::fs::write(self.dir.join("room.ron"), room(wall_z, crate_x)).unwrap();
    }

    fn check(&self, extra: &[&str]) -> (Option<i32>, Vec<String>, String) {
        let mut args = vec!["check", self.dir.to_str().unwrap()];
        args.extend_from_slice(extra);
        let o = game(&args);
        let lines = text(&o.stdout).lines().map(str::to_owned).collect();
        (o.status.code(), lines, text(&o.stderr))
    }
}

/// The line of check `name`, and whether it starts with `word` (pass, FAIL, skip).
fn line<'a>(lines: &'a [String], name: &str) -> &'a str {
    lines
        .iter()
        .find(|l| l.contains(&format!(" {name} (")))
        .unwrap_or_else(|| panic!("no line for {name} in {lines:#?}"))
}

fn assert_word(lines: &[String], name: &str, word: &str) {
    let l = line(lines, name);
    assert!(l.starts_with(&format!("{word} ")), "{name}: expected {word}: {l}");
}

#[test]
fn checks_approve_then_catch_a_moved_wall_but_not_a_moved_crate() {
    if !have_gpu() {
        return;
    }
    let room = Room::new("moved_wall");
    // First run: no approved image yet; the message says how to approve.
    let (code, lines, err) = room.check(&["--filter", "front"]);
    assert_eq!(code, Some(1), "{lines:#?} {err}");
    let front = line(&lines, "front");
    assert!(
        front.starts_with("FAIL") && front.contains("--approve front"),
        "{front}"
    );

    // Bake and approve: everything but the two impossible checks passes.
    let (code, lines, err) = room.check(&["--bake", "--approve-all"]);
    assert_eq!(code, Some(1), "{lines:#?} {err}");
    assert!(room.dir.join("room.checks/front.png").exists());
    for name in ["front", "bakes", "clean", "covered", "correction", "budget_any"] {
        assert_word(&lines, name, "pass");
    }
    assert_word(&lines, "uncovered", "FAIL");
    assert!(
        line(&lines, "uncovered").contains("(9.00, 1.00, 0.00)"),
        "names the point"
    );
    assert_word(&lines, "budget_none", "FAIL");
    assert_word(&lines, "budget_elsewhere", "skip");

    // The approved view matches itself on the next run (without --bake: bakes on disk).
    let (_, lines, _) = room.check(&[]);
    assert_word(&lines, "front", "pass");
    assert_word(&lines, "bakes", "pass");

    // A static wall moved by a metre: the bake is stale and the view moved.
    room.write(-3.0, 1.0);
    let report = room.dir.join("report");
    let junit = room.dir.join("junit.xml");
    let (code, lines, err) = room.check(&["--report", report.to_str().unwrap(), "--junit", junit.to_str().unwrap()]);
    assert_eq!(code, Some(1), "{err}");
    assert_word(&lines, "bakes", "FAIL");
    assert!(line(&lines, "bakes").contains("`probe`"), "names the probe");
    assert_word(&lines, "front", "FAIL");
    assert_word(&lines, "covered", "pass");

    // JUnit: one suite for the file, a testcase per check, <failure> for each failure.
    let xml = std::fs::read_to_string(&junit).unwrap();
    assert!(xml.starts_with("<?xml"), "{xml}");
    assert_eq!(xml.matches("<testsuites ").count(), 1);
    assert_eq!(xml.matches("<testsuite ").count(), 1);
    assert_eq!(xml.matches("<testcase ").count(), 9);
    assert_eq!(xml.matches("</testcase>").count(), 9);
    let failures = lines.iter().filter(|l| l.starts_with("FAIL")).count();
    assert_eq!(xml.matches("<failure ").count(), failures);
    assert!(xml.contains(&format!("failures=\"{failures}\"")), "{xml}");
    assert_eq!(xml.matches("<skipped ").count(), 1);
    assert!(xml.contains("name=\"bakes\"") && xml.contains("type=\"BakesCurrent\""));

    // HTML: every image it links exists, the View check's three among them.
    let html = std::fs::read_to_string(report.join("index.html")).unwrap();
    let sources: Vec<&str> = html
        .split("src=\"")
        .skip(1)
        .map(|s| s.split('"').next().unwrap())
        .collect();
    assert!(sources.len() >= 6, "front's and correction's three images: {sources:?}");
    for src in &sources {
        assert!(report.join(src).is_file(), "{src} is linked but missing");
    }
    assert!(
        sources.iter().any(|s| s.ends_with("front-difference.png")),
        "{sources:?}"
    );
    check_png(&report.join(sources.iter().find(|s| s.ends_with("front-actual.png")).unwrap()));

    // The wall back in place, the dynamic crate moved instead: no bake check fails.
    room.write(-4.0, -1.5);
    let (_, lines, _) = room.check(&[]);
    assert_word(&lines, "bakes", "pass");
    assert_word(&lines, "front", "FAIL");
}

/// A linked image is a real picture of the room: not blank.
fn check_png(path: &Path) {
    let img = image::open(path).unwrap().to_rgba8();
    let first = *img.get_pixel(0, 0);
    let differing = img.pixels().filter(|p| **p != first).count();
    assert!(differing > img.pixels().count() / 4, "{} looks blank", path.display());
}

#[test]
fn a_broken_checks_file_is_a_clean_error_with_exit_2() {
    let room = Room::new("broken");
    std::fs::write(
        room.dir.join("room.checks.ron"),
        "(\n    checks: [\n        (name: \"front\", check: View(camera: Scenery(\"camera\"))),\n    ],\n)\n",
    )
    .unwrap();
    let (code, lines, err) = room.check(&[]);
    assert_eq!(code, Some(2), "{lines:#?} {err}");
    assert!(
        err.starts_with("error: ") && err.contains("room.checks.ron:3:"),
        "{err}"
    );
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(!err.contains("panicked"), "{err}");

    std::fs::write(
        room.dir.join("room.checks.ron"),
        "(checks: [(name: \"a\", check: BakesCurrent), (name: \"a\", check: BakesCurrent)])",
    )
    .unwrap();
    let (code, _, err) = room.check(&[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("`a` is used twice"), "{err}");
}

/// Checks that could check nothing, values out of range and references that leave the
/// scene's folder are bad checks files: exit 2, naming the file, the line and column of
/// the check, the check and what is wrong, before anything runs.
#[test]
fn checks_that_check_nothing_or_reach_outside_are_bad_files() {
    let room = Room::new("bad_values");
    let cases: &[(&str, &str)] = &[
        ("View(camera: Scene(\"camera\"), size: (0, 0))", "1 to 8192"),
        ("View(camera: Scene(\"camera\"), size: (100000, 100000))", "1 to 8192"),
        ("View(camera: Path(\"tour\", -1.0))", "path time"),
        (
            "View(camera: LookAt((1.0, 1.0, 1.0), (1.0, 1.0, 1.0)))",
            "is the target",
        ),
        ("View(camera: Scene(\"camera\"), mean: -0.5)", "mean"),
        (
            "View(camera: Scene(\"camera\"), reference: Some(\"../../outside/x.png\"))",
            "leaves the checks file's folder",
        ),
        (
            "View(camera: Scene(\"camera\"), reference: Some(\"/tmp/x.png\"))",
            "not absolute",
        ),
        ("View(camera: Scene(\"camera\"), reference: Some(\"x.txt\"))", ".png"),
        (
            "Changes(view: (camera: Scene(\"camera\")), set: [\"lc.correction=false\"])",
            "neither `at_least` nor `at_most`",
        ),
        (
            "Changes(view: (camera: Scene(\"camera\")), set: [], at_least: Some(0.1))",
            "`set` is empty",
        ),
        ("ProbeCoverage()", "nothing to check"),
        ("ProbeCoverage(path: Some(\"tour\"), samples: 1000000000)", "samples"),
        ("FrameBudget(ms: 0.0, size: (64, 48), adapter: \"\")", "above 0"),
        ("FrameBudget(ms: -5.0, size: (64, 48), adapter: \"\")", "above 0"),
        ("FrameBudget(ms: 10.0, size: (0, 0), adapter: \"\")", "1 to 8192"),
    ];
    for (check, what) in cases {
        std::fs::write(
            room.dir.join("room.checks.ron"),
            format!("(\n    checks: [\n        (name: \"bakes\", check: BakesCurrent),\n        (name: \"bad\", check: {check}),\n    ],\n)\n"),
        )
        .unwrap();
        let (code, lines, err) = room.check(&[]);
        assert_eq!(code, Some(2), "{check}: {lines:#?} {err}");
        assert!(
            err.contains("room.checks.ron:4:16: check `bad`") && err.contains(what),
            "{check}: {err}"
        );
        assert!(lines.iter().all(|l| !l.starts_with("pass")), "nothing ran: {lines:#?}");
    }
    // A file without checks, a filter that matches none, an approval of no view.
    std::fs::write(room.dir.join("room.checks.ron"), "(checks: [])").unwrap();
    let (code, _, err) = room.check(&[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("has no checks"), "{err}");
    std::fs::write(room.dir.join("room.checks.ron"), CHECKS).unwrap();
    let (code, _, err) = room.check(&["--filter", "nosuch*"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("`nosuch*` matches no check"), "{err}");
    let (code, _, err) = room.check(&["--approve", "nosuch"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("`nosuch`") && err.contains("views: front"), "{err}");
}

/// `--approve` writes approved images inside the scene's folder only, and never over a
/// file that is not a PNG.
#[test]
fn approve_writes_only_pngs_inside_the_scene_folder() {
    if !have_gpu() {
        return;
    }
    let room = Room::new("approve_confined");
    let outside = room.dir.parent().unwrap().join("approve_confined_outside");
    let _ = std::fs::remove_dir_all(&outside);
    // A reference that is there but is not a PNG: reported, left as it was.
    std::fs::write(
        room.dir.join("room.checks.ron"),
        "(checks: [(name: \"front\", check: View(camera: Scene(\"camera\"), size: (32, 24), reference: Some(\"front.png\")))])",
    )
    .unwrap();
    std::fs::write(room.dir.join("front.png"), "not an image").unwrap();
    let (code, lines, err) = room.check(&["--approve", "front"]);
    assert_eq!(code, Some(1), "{lines:#?} {err}");
    assert!(line(&lines, "front").contains("not a PNG"), "{lines:#?}");
    assert_eq!(std::fs::read(room.dir.join("front.png")).unwrap(), b"not an image");
    // A folder linked out of the scene's folder: nothing written through it.
    #[cfg(unix)]
    {
        std::fs::create_dir_all(&outside).unwrap();
        std::os::unix::fs::symlink(&outside, room.dir.join("linked")).unwrap();
        std::fs::write(
            room.dir.join("room.checks.ron"),
            "(checks: [(name: \"front\", check: View(camera: Scene(\"camera\"), size: (32, 24), reference: Some(\"linked/sub/front.png\")))])",
        )
        .unwrap();
        let (code, lines, err) = room.check(&["--approve", "front"]);
        assert_eq!(code, Some(1), "{lines:#?} {err}");
        assert!(line(&lines, "front").contains("leads out of"), "{lines:#?}");
        assert_eq!(std::fs::read_dir(&outside).unwrap().count(), 0, "nothing outside");
    }
    // An ordinary approval writes the PNG, and the next run compares against it.
    std::fs::remove_file(room.dir.join("front.png")).unwrap();
    std::fs::write(
        room.dir.join("room.checks.ron"),
        "(checks: [(name: \"front\", check: View(camera: Scene(\"camera\"), size: (32, 24), reference: Some(\"front.png\")))])",
    )
    .unwrap();
    let (code, _, err) = room.check(&["--approve", "front"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(std::fs::read(room.dir.join("front.png"))
        .unwrap()
        .starts_with(b"\x89PNG"));
    let (code, lines, _) = room.check(&[]);
    assert_eq!(code, Some(0), "{lines:#?}");
}

/// A copy of Frost Hall (scene, models, textures) in its own folder, with its sun's
/// softness set to `softness`, and a checks file holding BakesCurrent alone.
fn frost_hall_copy(dir: &Path, softness: &str) -> PathBuf {
    for sub in ["models", "textures"] {
        let to = dir.join(sub);
        std::fs::create_dir_all(&to).unwrap();
        for entry in std::fs::read_dir(root().join("assets").join(sub)).unwrap() {
            let entry = entry.unwrap();
            std::fs::copy(entry.path(), to.join(entry.file_name())).unwrap();
        }
    }
    let scenes = dir.join("scenes");
    std::fs::create_dir_all(&scenes).unwrap();
    let text = std::fs::read_to_string(root().join("assets/scenes/default.ron")).unwrap();
    assert_eq!(
        text.matches("softness: 0.6").count(),
        1,
        "Frost Hall's sun has softness 0.6"
    );
    let scene = scenes.join("hall.ron");
    std::fs::write(&scene, text.replace("softness: 0.6", &format!("softness: {softness}"))).unwrap();
    std::fs::write(
        scenes.join("hall.checks.ron"),
        "(checks: [(name: \"bakes\", check: BakesCurrent)])",
    )
    .unwrap();
    scene
}

/// Only the sun's softness changes (0.6 to 3.0): the bake lights the walls through LC
/// visibility, which reads it, so all three bakes are stale. BakesCurrent fails naming
/// each, and `game play` re-bakes all three at load.
#[test]
fn the_suns_softness_makes_bakes_current_fail_and_play_rebake() {
    if !have_gpu() {
        return;
    }
    let dir = root().join("target/check-tests/softness");
    let _ = std::fs::remove_dir_all(&dir);
    let scene = frost_hall_copy(&dir, "0.6");
    let o = game(&["bake", scene.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let o = game(&["check", scene.to_str().unwrap()]);
    let out = text(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{out} {}", text(&o.stderr));
    assert!(out.contains("3/3 current"), "{out}");

    frost_hall_copy(&dir, "3.0");
    let o = game(&["check", scene.to_str().unwrap()]);
    let out = text(&o.stdout);
    assert_eq!(o.status.code(), Some(1), "{out} {}", text(&o.stderr));
    let bakes = out
        .lines()
        .find(|l| l.contains(" bakes ("))
        .unwrap_or_else(|| panic!("{out}"));
    assert!(bakes.starts_with("FAIL") && bakes.contains("0/3 current"), "{bakes}");
    for probe in ["`hall_probe`", "`alcove_probe`", "`ice_probe`"] {
        assert!(bakes.contains(probe), "names {probe}: {bakes}");
    }

    if std::env::var_os("DISPLAY").is_none() && std::env::var_os("WAYLAND_DISPLAY").is_none() {
        assert!(!in_ci(), "CI=true but no DISPLAY: run the tests under xvfb-run");
        return;
    }
    let o = game(&["play", scene.to_str().unwrap(), "--frames", "2", "--size", "160x90"]);
    let err = text(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("baked 3 probe(s)"),
        "play re-bakes the three at load: {err}"
    );
    let o = game(&["check", scene.to_str().unwrap()]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "current after play's bake: {}",
        text(&o.stdout)
    );
}
