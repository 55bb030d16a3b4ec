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
        (name: "box", check: ProxyFit(probe: "probe", max_mean_deg: 0.5, max_p95_deg: 1.0)),
        (name: "nobox", check: ProxyFit(probe: "nosuch", max_mean_deg: 90.0, max_p95_deg: 90.0)),
    ],
)
"#;

/// The room with a two-second camera path, `tour` (for Path views and ProbeCoverage).
fn room_with_tour() -> String {
    room(-4.0, 1.0).replacen(
        "    ],\n)",
        "    ],\n    camera_paths: [(name: \"tour\", keys: [(time: 0.0, position: (0.0, 1.6, 3.0), look_at: (0.0, 1.0, -3.0)), (time: 2.0, position: (1.0, 1.6, 2.0), look_at: (0.0, 1.0, -3.0))])],\n)",
        1,
    )
}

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
        let o = game_headless(&args);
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

    // Bake and approve: the view is approved (compared with nothing, so no pass), and
    // everything but the two impossible checks passes.
    let (code, lines, err) = room.check(&["--bake", "--approve-all"]);
    assert_eq!(code, Some(1), "{lines:#?} {err}");
    assert!(room.dir.join("room.checks/front.png").exists());
    assert_word(&lines, "front", "approved");
    for name in ["bakes", "clean", "covered", "correction", "budget_any", "box"] {
        assert_word(&lines, name, "pass");
    }
    assert_word(&lines, "nobox", "FAIL");
    assert!(
        line(&lines, "nobox").contains("no probe named `nosuch` (probes: probe)"),
        "names the probes"
    );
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
    // And what changed: the wall, from the parts of the key the bake folder keeps.
    assert!(
        line(&lines, "bakes").contains("the scene changed since the bake: `wall` changed"),
        "names the entity: {}",
        line(&lines, "bakes")
    );
    assert_word(&lines, "front", "FAIL");
    assert_word(&lines, "covered", "pass");
    // The probe's box still ends where the wall was: its lookups are off by degrees.
    assert_word(&lines, "box", "FAIL");
    assert!(
        line(&lines, "box").contains("proxy box is off its room"),
        "{}",
        line(&lines, "box")
    );

    // JUnit: one suite for the file, a testcase per check, <failure> for each failure.
    let xml = std::fs::read_to_string(&junit).unwrap();
    assert!(xml.starts_with("<?xml"), "{xml}");
    assert_eq!(xml.matches("<testsuites ").count(), 1);
    assert_eq!(xml.matches("<testsuite ").count(), 1);
    assert_eq!(xml.matches("<testcase ").count(), 11);
    assert_eq!(xml.matches("</testcase>").count(), 11);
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
    std::fs::write(room.dir.join("room.ron"), room_with_tour()).unwrap();
    let cases: &[(&str, &str)] = &[
        (
            "View(camera: Path(\"tour\", 3.0))",
            "the time 3 s is past the end of camera path `tour` at 2 s",
        ),
        (
            "Changes(view: (camera: Path(\"walk\", 1.0)), set: [\"lc.correction=false\"], at_least: Some(0.1))",
            "the scene has no camera path `walk` (it has: tour)",
        ),
        (
            "ProbeCoverage(path: Some(\"walk\"))",
            "the scene has no camera path `walk` (it has: tour)",
        ),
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
        (
            "ProxyFit(probe: \"\", max_mean_deg: 1.0, max_p95_deg: 1.0)",
            "nothing to check",
        ),
        (
            "ProxyFit(probe: \"probe\", max_mean_deg: -1.0, max_p95_deg: 1.0)",
            "max_mean_deg",
        ),
        (
            "ProxyFit(probe: \"probe\", max_mean_deg: 1.0, max_p95_deg: NaN)",
            "max_p95_deg",
        ),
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
    for sub in ["models", "parts", "textures"] {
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

/// Only the sun's softness changes (0.6 to 3.0): a light edit, which changes no surface
/// a bake stores, so BakesCurrent still passes; the radiance, lit through LC visibility
/// that reads the softness, is relit at load (`game render` and `game play` relight the
/// three probes and bake none). The frame from the kept bake equals, pixel for pixel, the
/// frame after deleting the bake folder (a fresh bake under the new softness).
#[test]
fn a_light_edit_keeps_bakes_current_and_relights_at_load() {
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
    assert_eq!(
        o.status.code(),
        Some(0),
        "a light edit stales no bake: {out} {}",
        text(&o.stderr)
    );
    assert!(out.contains("3/3 current"), "{out}");

    let render = |name: &str| {
        let png = dir.join(name);
        let o = game(&[
            "render",
            scene.to_str().unwrap(),
            "--out",
            png.to_str().unwrap(),
            "--width",
            "160",
            "--height",
            "90",
        ]);
        let err = text(&o.stderr);
        assert!(o.status.success(), "{err}");
        (image::open(&png).unwrap().to_rgba8(), err)
    };
    let (kept, err) = render("kept.png");
    assert!(
        err.contains("relit 3 probe(s) at load"),
        "the three are relit at load: {err}"
    );
    assert!(!err.contains("baked "), "nothing is re-baked for a light: {err}");
    // The relit radiance was written back: the next load takes it as stored.
    let (again, err) = render("again.png");
    assert!(!err.contains("relit") && !err.contains("baked "), "{err}");
    assert!(kept == again);
    std::fs::remove_dir_all(engine::render::probes::cache::bake_dir(&scene)).unwrap();
    let (fresh, err) = render("fresh.png");
    assert!(err.contains("baked 3 probe(s)"), "{err}");
    let differing = kept.pixels().zip(fresh.pixels()).filter(|(a, b)| a != b).count();
    assert_eq!(differing, 0, "the frame from the kept bake is the fresh bake's");

    if std::env::var_os("DISPLAY").is_none() && std::env::var_os("WAYLAND_DISPLAY").is_none() {
        assert!(!in_ci(), "CI=true but no DISPLAY: run the tests under xvfb-run");
        return;
    }
    frost_hall_copy(&dir, "0.6");
    let o = game(&["play", scene.to_str().unwrap(), "--frames", "2", "--size", "160x90"]);
    let err = text(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("relit 3 probe(s) at load"),
        "play relights the three at load: {err}"
    );
    assert!(!err.contains("baked 3 probe(s)"), "and bakes none: {err}");
    let o = game(&["check", scene.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "still current: {}", text(&o.stdout));
}

/// Every file under `dir` with its bytes, skipping `skip` (the scene's own folder).
fn snapshot(dir: &Path, skip: &Path) -> std::collections::BTreeMap<PathBuf, Vec<u8>> {
    let mut out = std::collections::BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path == skip {
                continue;
            }
            if path.is_dir() {
                stack.push(path);
            } else {
                out.insert(path.clone(), std::fs::read(&path).unwrap_or_default());
            }
        }
    }
    out
}

mod random_checks {
    use proptest::prelude::*;

    fn pick<T: Clone + std::fmt::Debug + 'static>(values: &[T]) -> impl Strategy<Value = T> {
        proptest::sample::select(values.to_vec())
    }

    /// Numbers a checks file might hold: mostly usable ones (so that files run), at the
    /// edges, and out of range.
    fn number() -> impl Strategy<Value = &'static str> {
        prop_oneof![
            8 => pick(&["0.001", "0.05", "0.5", "2.0", "1000000.0"]),
            1 => pick(&["0.0", "-5.0"]),
            1 => pick(&["NaN", "inf", "-inf", "1e30"]),
        ]
    }

    fn size() -> impl Strategy<Value = &'static str> {
        prop_oneof![
            8 => pick(&["(1, 1)", "(16, 12)", "(24, 16)"]),
            1 => pick(&["(0, 0)", "(9000, 10)", "(100000, 100000)"]),
        ]
    }

    fn camera() -> impl Strategy<Value = String> {
        prop_oneof![
            Just("Scene(\"camera\")".to_string()),
            Just("Scene(\"nobody\")".to_string()),
            number().prop_map(|t| format!("Path(\"tour\", {t})")),
            (number(), number()).prop_map(|(a, b)| format!("LookAt(({a}, 1.0, 2.0), (0.0, {b}, -3.0))")),
            Just("LookAt((1.0, 1.0, 1.0), (1.0, 1.0, 1.0))".to_string()),
        ]
    }

    fn reference() -> impl Strategy<Value = &'static str> {
        prop_oneof![
            4 => pick(&["None", "Some(\"ok.png\")", "Some(\"sub/ok.png\")"]),
            1 => reference_out(),
        ]
    }

    fn reference_out() -> impl Strategy<Value = &'static str> {
        pick(&[
            "Some(\"../escape.png\")",
            "Some(\"../../escape/x.png\")",
            "Some(\"/tmp/lc-engine-check-escape.png\")",
            "Some(\"x.txt\")",
            "Some(\"sub/../../escape.png\")",
        ])
    }

    /// One check of a random kind with random values (the grammar is always valid).
    fn check() -> impl Strategy<Value = String> {
        let bound = || prop_oneof![Just("None".to_string()), number().prop_map(|n| format!("Some({n})"))];
        let whole = || prop_oneof![6 => pick(&["1", "2", "3"]), 1 => pick(&["0", "1000000000"])];
        prop_oneof![
            (camera(), size(), reference(), number(), number()).prop_map(|(c, s, r, m, p)| format!(
                "View(camera: {c}, size: {s}, reference: {r}, mean: {m}, p99: {p})"
            )),
            Just("BakesCurrent".to_string()),
            pick(&["[]", "[\"inside\"]"]).prop_map(|a| format!("LoadsClean(allowed: {a})")),
            (
                pick(&["[]", "[(0.0, 1.0, 0.0)]", "[(9.0, 1.0, 0.0)]", "[(NaN, 1.0, 0.0)]"]),
                pick(&["None", "Some(\"tour\")", "Some(\"nosuch\")"]),
                whole()
            )
                .prop_map(|(pts, path, n)| format!("ProbeCoverage(points: {pts}, path: {path}, samples: {n})")),
            (
                camera(),
                size(),
                pick(&["[]", "[\"lc.correction=false\"]", "[\"exposure=-1\"]"]),
                bound(),
                bound()
            )
                .prop_map(|(c, s, set, lo, hi)| format!(
                    "Changes(view: (camera: {c}, size: {s}), set: {set}, at_least: {lo}, at_most: {hi})"
                )),
            (number(), size(), pick(&["\"\"", "\"no-such-adapter\""]), whole())
                .prop_map(|(ms, s, a, f)| format!("FrameBudget(ms: {ms}, size: {s}, adapter: {a}, frames: {f})")),
            (pick(&["\"probe\"", "\"\"", "\"nosuch\""]), number(), number())
                .prop_map(|(p, m, q)| format!("ProxyFit(probe: {p}, max_mean_deg: {m}, max_p95_deg: {q})")),
        ]
    }

    pub fn checks_file() -> impl Strategy<Value = String> {
        proptest::collection::vec(check(), 1..=2).prop_map(|checks| {
            let body: Vec<String> = checks
                .iter()
                .enumerate()
                .map(|(i, c)| format!("        (name: \"c{i}\", check: {c}),\n"))
                .collect();
            format!("(\n    checks: [\n{}    ],\n)\n", body.concat())
        })
    }
}

/// Random checks files (valid grammar, random values: NaN, infinities, zero and huge
/// sizes, references that climb out or are absolute, checks with nothing to compare),
/// each run with `--approve-all` and then again: never a panic, exit 0, 1 or 2 only,
/// every pass line carries a measured figure, and nothing outside the scene's folder
/// changes. Cases are few because each accepted file renders on the GPU.
#[test]
fn random_checks_files_never_panic_pass_vacuously_or_write_outside() {
    use proptest::prelude::{prop_assert, prop_assert_eq};
    use proptest::test_runner::{Config, TestRunner};
    if !have_gpu() {
        return;
    }
    // Its own parent folder, which no other test writes in, holding a sibling folder.
    let parent = root().join("target/check-random");
    let _ = std::fs::remove_dir_all(&parent);
    std::fs::create_dir_all(parent.join("escape")).unwrap();
    std::fs::write(parent.join("escape/x.png"), "a file outside the scene's folder").unwrap();
    let room_dir = Room {
        dir: parent.join("room"),
    };
    std::fs::create_dir_all(&room_dir.dir).unwrap();
    let room = room_dir;
    std::fs::write(room.dir.join("room.ron"), room_with_tour()).unwrap();
    let escape = Path::new("/tmp/lc-engine-check-escape.png");
    let _ = std::fs::remove_file(escape);
    let before = snapshot(&parent, &room.dir);
    // What the runs did, so that the property is shown to have run checks at all.
    let (runs, passes, fails) = (
        std::cell::Cell::new([0u32; 3]),
        std::cell::Cell::new(0u32),
        std::cell::Cell::new(0u32),
    );
    let mut runner = TestRunner::new(Config {
        cases: 32,
        failure_persistence: None,
        ..Config::default()
    });
    runner
        .run(&random_checks::checks_file(), |file| {
            std::fs::write(room.dir.join("room.checks.ron"), &file).unwrap();
            for extra in [&["--approve-all"][..], &[]] {
                let (code, lines, err) = room.check(extra);
                let all = format!("{file}\n{lines:#?}\n{err}");
                prop_assert!(!err.contains("panicked"), "{all}");
                prop_assert!(matches!(code, Some(0..=2)), "exit {code:?}: {all}");
                let mut counted = runs.get();
                counted[code.unwrap() as usize] += 1;
                runs.set(counted);
                passes.set(passes.get() + lines.iter().filter(|l| l.starts_with("pass ")).count() as u32);
                fails.set(fails.get() + lines.iter().filter(|l| l.starts_with("FAIL ")).count() as u32);
                if code == Some(2) {
                    prop_assert!(err.contains("room.checks.ron:"), "a bad file names itself: {all}");
                    prop_assert!(lines.iter().all(|l| !l.starts_with("pass")), "{all}");
                }
                for l in lines.iter().filter(|l| l.starts_with("pass ")) {
                    // `pass FILE NAME (KIND): FIGURE`: something was measured.
                    let figure = l.split_once("): ").map_or("", |(_, f)| f);
                    prop_assert!(figure.chars().any(|c| c.is_ascii_digit()), "no figure: {l}\n{all}");
                }
                prop_assert_eq!(&snapshot(&parent, &room.dir), &before, "written outside: {}", all);
                prop_assert!(!escape.exists(), "wrote {}: {}", escape.display(), all);
            }
            Ok(())
        })
        .unwrap();
    let [clean, failed, bad] = runs.get();
    eprintln!(
        "runs: {clean} exit 0, {failed} exit 1, {bad} exit 2; {} checks passed, {} failed",
        passes.get(),
        fails.get()
    );
    assert!(
        clean > 0 && failed > 0 && bad > 0 && passes.get() > 0,
        "the random files should reach every outcome"
    );
}
