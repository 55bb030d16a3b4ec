//! The second hardening round's defects (issue 44), each reproduced as a user would and
//! held fixed: checks that compare nothing, writes through links and onto inputs, a scene
//! named without a folder, a checks walk through links, images written under the current
//! folder, a closed stdout, and an entity that is its own parent. Each test failed before
//! its fix.

mod common;
use common::*;
use std::path::{Path, PathBuf};
use std::process::Output;

/// A small room: a floor, a sun, a probe over the floor, a camera.
const ROOM: &str = r#"(
    entities: [
        (name: "floor", transform: (scale: (6.0, 1.0, 6.0)), mesh: Some(Primitive(Plane))),
        (name: "sun", transform: (translation: (0.0, 4.0, 2.0), look_at: Some((0.0, 0.0, 0.0))),
         light: Some((kind: Directional, intensity: 2.0))),
        (name: "probe", transform: (translation: (0.0, 1.5, 0.0), scale: (6.0, 3.0, 6.0)), probe: Some((resolution: 16))),
        (name: "camera", transform: (translation: (0.0, 1.6, 3.0), look_at: Some((0.0, 0.5, 0.0))),
         camera: Some((fov_y_deg: 60.0))),
    ],
)
"#;

const VIEW: &str = r#"(checks: [(name: "v", check: View(camera: Scene("camera"), size: (32, 24)))])"#;

/// A fresh folder for one test, under the repository's `target/`, with `plain.ron` and
/// its checks file `checks`.
fn folder(test: &str, checks: &str) -> PathBuf {
    let dir = root().join("target/hardening-tests").join(test);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("plain.ron"), ROOM).unwrap();
    std::fs::write(dir.join("plain.checks.ron"), checks).unwrap();
    dir.canonicalize().unwrap()
}

/// `game` run in `cwd` without a display.
fn game_in(cwd: &Path, args: &[&str]) -> Output {
    let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_game"));
    cmd.args(args)
        .current_dir(cwd)
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY");
    cmd.output().expect("running game")
}

/// Row 1: a ProxyFit where no reflector sees a surface (a lone floor seen from above has
/// none around the probe but the floor, which the fit's reflectors do not face) measured
/// nothing and passed; now it is a bad checks file, exit 2, saying so.
#[test]
fn a_proxy_fit_over_no_directions_is_a_bad_checks_file() {
    let scene = r#"(entities: [
        (name: "probe", transform: (translation: (0.0, 1.5, 0.0), scale: (6.0, 3.0, 6.0)), probe: Some((resolution: 16))),
    ])"#;
    let dir = folder(
        "proxy_fit_nothing",
        r#"(checks: [(name: "fit", check: ProxyFit(probe: "probe", max_mean_deg: 1.0, max_p95_deg: 1.0))])"#,
    );
    std::fs::write(dir.join("plain.ron"), scene).unwrap();
    let o = game_in(&dir, &["check", "plain.ron"]);
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{}{err}", text(&o.stdout));
    assert!(err.contains("0 directions measured") && err.contains("`fit`"), "{err}");
    assert!(!text(&o.stdout).contains("pass "), "{}", text(&o.stdout));
}

/// Doubtful cases decided: `Changes` with `at_least: 0` alone and `LoadsClean` allowing
/// "" pass on anything, and a View's unknown camera or bad `set` is as wrong as an
/// unknown camera path: each a bad checks file (exit 2) naming what is wrong.
#[test]
fn checks_that_pass_on_anything_are_bad_checks_files() {
    for (test, checks, says) in [
        (
            "changes_zero",
            r#"(checks: [(name: "c", check: Changes(view: (camera: Scene("camera"), size: (32, 24)), set: ["lc.correction=false"], at_least: Some(0.0)))])"#,
            "at_least: 0",
        ),
        (
            "allow_all",
            r#"(checks: [(name: "c", check: LoadsClean(allowed: ["probe", ""]))])"#,
            "allows every warning",
        ),
        // Doubtful case decided: a View with an unknown camera or a bad `set` was a failed
        // check (exit 1) while an unknown camera path was a bad checks file (exit 2).
        (
            "unknown_camera",
            r#"(checks: [(name: "c", check: View(camera: Scene("nosuch"), size: (32, 24)))])"#,
            "no camera `nosuch` (it has: camera)",
        ),
        (
            "bad_set",
            r#"(checks: [(name: "c", check: View(camera: Scene("camera"), size: (32, 24), set: ["msaa=3"]))])"#,
            "`msaa`",
        ),
    ] {
        let dir = folder(test, checks);
        let o = game_in(&dir, &["check", "plain.ron"]);
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{test}: {}{err}", text(&o.stdout));
        assert!(
            err.contains(says) && err.contains("plain.checks.ron:1:"),
            "{test}: {err}"
        );
    }
}

/// Row 3: `--junit` (or `--report`) naming the scene or the checks file replaced it;
/// now refused, exit 2, the file untouched; so are `render --out`, `bench --json` and
/// `compare --out` naming their inputs.
#[test]
fn outputs_may_not_name_an_input() {
    let dir = folder(
        "junit_onto_scene",
        r#"(checks: [(name: "clean", check: LoadsClean(allowed: []))])"#,
    );
    for (flag, target) in [
        ("--junit", "plain.ron"),
        ("--junit", "plain.checks.ron"),
        ("--report", "plain.ron"),
    ] {
        let before = std::fs::read(dir.join(target)).unwrap();
        let o = game_in(&dir, &["check", "./plain.ron", flag, target]);
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{flag} {target}: {err}");
        assert!(err.contains("names an input of the run"), "{err}");
        assert_eq!(std::fs::read(dir.join(target)).unwrap(), before, "{target} changed");
    }
    // The other commands' outputs keep the same rule.
    std::fs::copy(root().join("docs/default.png"), dir.join("ref.png")).unwrap();
    for (args, target) in [
        (vec!["render", "plain.ron", "--out", "plain.ron"], "plain.ron"),
        (vec!["bench", "plain.ron", "--json", "plain.ron"], "plain.ron"),
        (vec!["compare", "ref.png", "ref.png", "--out", "ref.png"], "ref.png"),
    ] {
        let before = std::fs::read(dir.join(target)).unwrap();
        let o = game_in(&dir, &args);
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("names an input of the run"), "{args:?}: {err}");
        assert_eq!(std::fs::read(dir.join(target)).unwrap(), before, "{target} changed");
    }
    // An output elsewhere is written.
    let o = game_in(&dir, &["check", "./plain.ron", "--junit", "junit.xml"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    assert!(std::fs::read_to_string(dir.join("junit.xml"))
        .unwrap()
        .contains("<testsuite"));
}

/// Row 5: the checks walk followed links: one back up (`loop -> ..`) ran the same checks
/// again down `loop/loop/…`, one out (`outlink -> elsewhere`) ran checks outside. Now each
/// folder is visited once and no link leads out.
#[cfg(unix)]
#[test]
fn the_checks_walk_visits_each_folder_once_and_stays_inside() {
    let dir = folder(
        "walk_links",
        r#"(checks: [(name: "clean", check: LoadsClean(allowed: []))])"#,
    );
    let outside = dir.parent().unwrap().join("walk_links_outside");
    let _ = std::fs::remove_dir_all(&outside);
    std::fs::create_dir_all(&outside).unwrap();
    std::fs::write(outside.join("other.ron"), ROOM).unwrap();
    std::fs::write(
        outside.join("other.checks.ron"),
        r#"(checks: [(name: "outside_check", check: LoadsClean(allowed: []))])"#,
    )
    .unwrap();
    let scenes = dir.join("scenes");
    std::fs::create_dir_all(&scenes).unwrap();
    std::fs::rename(dir.join("plain.ron"), scenes.join("plain.ron")).unwrap();
    std::fs::rename(dir.join("plain.checks.ron"), scenes.join("plain.checks.ron")).unwrap();
    std::os::unix::fs::symlink("..", scenes.join("loop")).unwrap();
    std::os::unix::fs::symlink(&outside, scenes.join("outlink")).unwrap();
    let o = game_in(&dir, &["check", "scenes"]);
    let out = text(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{out}{}", text(&o.stderr));
    assert_eq!(out.matches(" clean (LoadsClean)").count(), 1, "{out}");
    assert!(!out.contains("outside_check"), "{out}");
    assert!(text(&o.stderr).contains("leads out of"), "{}", text(&o.stderr));
}

/// Rows 4, 2 and 6 (they render a view): a scene named without a folder failed to
/// approve (`resolving :`); an approval through a dangling link wrote the file outside;
/// the images went under the current folder. Now the bare name works, the link is
/// refused, and the images go to the project's `target/check/`.
#[test]
fn a_scene_named_without_a_folder_approves() {
    if !have_gpu() {
        return;
    }
    // Row 4: named without a folder, from the scene's folder.
    let dir = folder("approve_bare_name", VIEW);
    let o = game_in(&dir, &["check", "plain.ron", "--approve", "v"]);
    assert_eq!(o.status.code(), Some(0), "{}{}", text(&o.stdout), text(&o.stderr));
    assert!(dir.join("plain.checks/v.png").is_file());
}

#[cfg(unix)]
#[test]
fn an_approval_never_writes_through_a_dangling_link() {
    if !have_gpu() {
        return;
    }
    let dir = folder("approve_dangling_link", VIEW);
    let outside = dir.parent().unwrap().join("approve_dangling_link_outside");
    let _ = std::fs::remove_dir_all(&outside);
    std::fs::create_dir_all(&outside).unwrap();
    std::fs::create_dir_all(dir.join("plain.checks")).unwrap();
    std::os::unix::fs::symlink(outside.join("new.png"), dir.join("plain.checks/v.png")).unwrap();
    let o = game_in(&dir, &["check", "./plain.ron", "--approve", "v"]);
    let out = text(&o.stdout);
    assert_eq!(o.status.code(), Some(1), "{out}{}", text(&o.stderr));
    assert!(out.contains("leads out of"), "{out}");
    assert!(!outside.join("new.png").exists(), "written through the link");
}

#[cfg(unix)]
#[test]
fn images_go_to_the_project_not_the_current_folder() {
    if !have_gpu() {
        return;
    }
    // Row 6: run from an unrelated, unwritable folder; the images go to the project's
    // target/check (this repository's), the view compares and passes.
    let dir = folder("images_not_in_cwd", VIEW);
    let o = game_in(&dir, &["check", "./plain.ron", "--approve", "v"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let images = root().join("target/check/images/plain");
    let _ = std::fs::remove_dir_all(&images);
    let elsewhere = std::env::temp_dir().join(format!("hardening-cwd-{}", std::process::id()));
    std::fs::create_dir_all(&elsewhere).unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&elsewhere, std::fs::Permissions::from_mode(0o555)).unwrap();
    let o = game_in(&elsewhere, &["check", dir.join("plain.ron").to_str().unwrap()]);
    let out = text(&o.stdout);
    std::fs::set_permissions(&elsewhere, std::fs::Permissions::from_mode(0o755)).unwrap();
    assert_eq!(o.status.code(), Some(0), "{out}{}", text(&o.stderr));
    assert!(out.starts_with("pass "), "{out}");
    assert_eq!(
        std::fs::read_dir(&elsewhere).unwrap().count(),
        0,
        "written under the current folder"
    );
    assert!(
        images.join("v-actual.png").is_file(),
        "no image in the project's target/check"
    );
    std::fs::remove_dir_all(&elsewhere).unwrap();
}

/// Row 9: printing to a closed pipe (`game inspect … | head -1`) panicked with exit 101;
/// now the process ends quietly on SIGPIPE, as any Unix filter does.
#[cfg(unix)]
#[test]
fn a_closed_stdout_ends_the_command_quietly() {
    use std::os::unix::process::ExitStatusExt;
    let (reader, writer) = std::io::pipe().unwrap();
    // The reading end is closed before the command writes anything.
    drop(reader);
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_game"))
        .args(["inspect", "assets/scenes/default.ron"])
        .current_dir(root())
        .env_remove("DISPLAY")
        .stdout(writer)
        .stderr(std::process::Stdio::piped())
        .output()
        .unwrap();
    let err = text(&o.stderr);
    assert!(!err.contains("panicked") && !err.contains("Broken pipe"), "{err}");
    // SIGPIPE is 13 on Linux and the BSDs.
    assert_eq!(o.status.signal(), Some(13), "{:?}: {err}", o.status);
}

/// Doubtful case decided: an entity naming itself as its parent loaded (as a root); now
/// it is an error naming the entity.
#[test]
fn an_entity_may_not_be_its_own_parent() {
    let dir = root().join("target/hardening-tests/self_parent");
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("self_parent.ron");
    std::fs::write(
        &scene,
        r#"(entities: [(name: "a", parent: Some("a"), mesh: Some(Primitive(Cube)))])"#,
    )
    .unwrap();
    let err = engine::scene::Scene::load(&scene)
        .err()
        .expect("a self-parent loads")
        .to_string();
    assert!(err.contains("`a`") && err.contains("its own parent"), "{err}");
}

/// Row 8: a chain of parents 3,000 deep took 9.8 s to load (each entity's shadow role
/// walked its descendants with a quadratic search: cubic in all), 100,000 deep over two
/// minutes. Now one walk down the hierarchy: 100,000 deep loads (2.7 s in the debug
/// build here; this test, which would take hours before, only checks the result), every
/// world transform resolved along the chain and every entity given its shadow role.
#[test]
fn a_chain_of_parents_100_000_deep_loads() {
    let n = 100_000;
    let mut text = String::from("(entities: [\n(name: \"e0\", mesh: Some(Primitive(Cube))),\n");
    for i in 1..n {
        text.push_str(&format!(
            "(name: \"e{i}\", parent: Some(\"e{}\"), transform: (translation: (0.0, 0.01, 0.0))),\n",
            i - 1
        ));
    }
    text.push_str("])\n");
    let dir = root().join("target/hardening-tests/deep");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("deep.ron");
    std::fs::write(&path, text).unwrap();
    let scene = engine::scene::Scene::load(&path).unwrap();
    let last = scene
        .world
        .query::<(
            &engine::components::Name,
            &engine::components::GlobalTransform,
            &engine::components::ShadowRole,
        )>()
        .iter()
        .find(|(name, _, _)| name.0 == format!("e{}", n - 1))
        .map(|(_, g, role)| (g.0.w_axis.y, *role))
        .expect("the chain's last entity");
    // 100,000 products of f32 matrices drift by a few parts in a thousand.
    assert!((last.0 / (0.01 * (n - 1) as f32) - 1.0).abs() < 0.01, "{}", last.0);
    assert_eq!(last.1, engine::components::ShadowRole::Boundary);
}

/// Doubtful case fixed: with `XDG_RUNTIME_DIR` unset (headless machines, CI) every command
/// printed Mesa's "XDG_RUNTIME_DIR is invalid or not set" twice. The binary now gives the
/// drivers a private runtime folder of its own.
#[test]
fn no_runtime_dir_complaint_without_xdg_runtime_dir() {
    if !have_gpu() {
        return;
    }
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_game"))
        .args([
            "render",
            "tests/scenes/sphere_lit.ron",
            "--width",
            "32",
            "--height",
            "24",
            "--out",
        ])
        .arg(out("hardening_no_xdg.png"))
        .current_dir(root())
        .env_remove("XDG_RUNTIME_DIR")
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    let err = text(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(!err.contains("XDG_RUNTIME_DIR"), "{err}");
}

/// Doubtful cases decided for `game probes --fit NAME --write`: a fit with open sides
/// (open sky: no walls around, the box's top 2 cm above the bake point) and a fit from a
/// bake point inside geometry (a pillar's own box) are refused, the file untouched; a read-only scene file is refused (it was
/// written and left writable). A writable one keeps its permissions.
#[cfg(unix)]
#[test]
fn probes_write_refuses_fits_to_nothing_and_read_only_files() {
    use std::os::unix::fs::PermissionsExt;
    let dir = root().join("target/hardening-tests/probes_write");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let write = |name: &str, text: &str| {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        path
    };
    let probe = |at: &str| {
        format!(
            r#"(name: "probe", transform: (translation: {at}, scale: (4.0, 3.0, 4.0)), probe: Some((resolution: 16)))"#
        )
    };
    // Open sky: a probe above a floor, no walls around.
    let open = write(
        "open.ron",
        &format!(
            r#"(entities: [(name: "floor", transform: (scale: (8.0, 1.0, 8.0)), mesh: Some(Primitive(Plane))), {}])"#,
            probe("(0.0, 1.5, 0.0)")
        ),
    );
    // Inside a pillar: the bake point in a 1 m cube within a room of four walls.
    let walls = r#"(name: "floor", transform: (scale: (6.0, 1.0, 6.0)), mesh: Some(Primitive(Plane))),
        (name: "ceiling", transform: (translation: (0.0, 3.0, 0.0), rotation_deg: (180.0, 0.0, 0.0), scale: (6.0, 1.0, 6.0)), mesh: Some(Primitive(Plane))),
        (name: "wall_neg_z", transform: (translation: (0.0, 1.5, -3.0), rotation_deg: (90.0, 0.0, 0.0), scale: (6.0, 1.0, 3.0)), mesh: Some(Primitive(Plane))),
        (name: "wall_pos_z", transform: (translation: (0.0, 1.5, 3.0), rotation_deg: (-90.0, 0.0, 0.0), scale: (6.0, 1.0, 3.0)), mesh: Some(Primitive(Plane))),
        (name: "wall_neg_x", transform: (translation: (-3.0, 1.5, 0.0), rotation_deg: (0.0, 0.0, -90.0), scale: (3.0, 1.0, 6.0)), mesh: Some(Primitive(Plane))),
        (name: "wall_pos_x", transform: (translation: (3.0, 1.5, 0.0), rotation_deg: (0.0, 0.0, 90.0), scale: (3.0, 1.0, 6.0)), mesh: Some(Primitive(Plane))),
        (name: "pillar", transform: (translation: (0.0, 1.5, 0.0)), mesh: Some(Primitive(Cube)))"#;
    let inside = write(
        "inside.ron",
        &format!("(entities: [{walls}, {}])", probe("(0.0, 1.5, 0.0)")),
    );
    for (path, says) in [(&open, "no wall bounds"), (&inside, "inside geometry")] {
        let before = std::fs::read(path).unwrap();
        let o = game_in(&dir, &["probes", "--fit", "probe", "--write", path.to_str().unwrap()]);
        let err = text(&o.stderr);
        assert!(!o.status.success() && err.contains(says), "{}: {err}", path.display());
        assert_eq!(std::fs::read(path).unwrap(), before, "{} changed", path.display());
    }
    // A room to fit in: the bake point off the pillar.
    let room = write(
        "room.ron",
        &format!("(entities: [{walls}, {}])", probe("(2.0, 1.5, 2.0)")),
    );
    std::fs::set_permissions(&room, std::fs::Permissions::from_mode(0o444)).unwrap();
    let before = std::fs::read(&room).unwrap();
    let o = game_in(&dir, &["probes", "--fit", "probe", "--write", room.to_str().unwrap()]);
    let err = text(&o.stderr);
    assert!(!o.status.success() && err.contains("read-only"), "{err}");
    assert_eq!(std::fs::read(&room).unwrap(), before);
    assert_eq!(std::fs::metadata(&room).unwrap().permissions().mode() & 0o777, 0o444);
    std::fs::set_permissions(&room, std::fs::Permissions::from_mode(0o640)).unwrap();
    let o = game_in(&dir, &["probes", "--fit", "probe", "--write", room.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert_ne!(std::fs::read(&room).unwrap(), before, "the fitted box was not written");
    assert_eq!(std::fs::metadata(&room).unwrap().permissions().mode() & 0o777, 0o640);
}

/// Exit codes mean one thing: a bad `--set` value (it exited 1 though the README said 2),
/// an unknown camera, a missing scene file and a scene that does not parse are input
/// errors, exit 2.
#[test]
fn input_errors_exit_2() {
    let scene = root().join("tests/scenes/sphere_lit.ron");
    let scene = scene.to_str().unwrap();
    let png = out("hardening_exit.png");
    let png = png.to_str().unwrap();
    let broken = root().join("target/hardening-tests/broken.ron");
    std::fs::create_dir_all(broken.parent().unwrap()).unwrap();
    std::fs::write(&broken, "(entities: [(name: 3)])").unwrap();
    for (args, says) in [
        (vec!["render", scene, "--set", "msaa=3", "--out", png], "msaa"),
        (
            vec!["render", scene, "--camera", "nosuch", "--out", png],
            "no camera named `nosuch`",
        ),
        (vec!["render", "no/such/scene.ron", "--out", png], "no/such/scene.ron"),
        (vec!["inspect", broken.to_str().unwrap()], "broken.ron"),
    ] {
        let o = game_in(&root(), &args);
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(says) && !err.contains("panicked"), "{args:?}: {err}");
    }
}

/// Doubtful case fixed: a bake folder that is a regular file (or is not writable) made
/// `render` fail with a raw OS error and no image, though the bake was already made in
/// memory. Now the frame is rendered from the bake in memory, with a warning naming the
/// probe; `game bake`, whose work is the files, still fails (exit 1) saying where.
#[test]
fn a_bake_folder_that_cannot_be_written_costs_no_frame() {
    if !have_gpu() {
        return;
    }
    let dir = folder("bake_folder_is_a_file", VIEW);
    std::fs::write(dir.join("plain.bake"), "not a folder").unwrap();
    let png = dir.join("frame.png");
    let o = game_in(
        &dir,
        &[
            "render",
            "plain.ron",
            "--width",
            "64",
            "--height",
            "48",
            "--out",
            "frame.png",
        ],
    );
    let err = text(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("probe `probe` was baked but not written"), "{err}");
    assert!(image::open(&png)
        .unwrap()
        .to_rgba8()
        .pixels()
        .any(|p| p.0[..3] != [0, 0, 0]));
    let o = game_in(&dir, &["bake", "plain.ron"]);
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("could not be written") && err.contains("plain.bake"),
        "{err}"
    );
    assert_eq!(std::fs::read(dir.join("plain.bake")).unwrap(), b"not a folder");
}

/// Doubtful case fixed: `game probes` had no `--switch` to measure a probe in another
/// switch state. Frost Hall's alcove with its door open sees the hall through the
/// doorway: its figures change; with the door closed, as loaded, they are the loaded ones.
#[test]
fn probes_measure_in_another_switch_state() {
    let figures = |args: &[&str]| -> Vec<String> {
        let mut all = vec!["probes", "assets/scenes/default.ron"];
        all.extend_from_slice(args);
        let o = game_in(&root(), &all);
        assert!(o.status.success(), "{args:?}: {}", text(&o.stderr));
        text(&o.stdout).lines().map(str::to_owned).collect()
    };
    let line =
        |lines: &[String], probe: &str| -> String { lines.iter().find(|l| l.starts_with(probe)).unwrap().clone() };
    let loaded = figures(&[]);
    let open = figures(&["--switch", "alcove_door=open"]);
    let closed = figures(&["--switch", "alcove_door=closed"]);
    assert_eq!(loaded, closed, "the door is loaded closed");
    assert_ne!(
        line(&open, "alcove_probe"),
        line(&closed, "alcove_probe"),
        "the open door changed nothing"
    );
    let o = game_in(&root(), &["probes", "--switch", "nosuch=open"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
}
