//! The `game` binary end to end: help, flag errors, inspect, render, bench and play.

use std::path::Path;
use std::process::Output;

mod common;
use common::*;

#[test]
fn every_subcommand_has_help() {
    for (sub, needle) in [
        ("play", "--screenshot"),
        ("render", "--gltf"),
        ("inspect", "FILE"),
        ("bench", "--json"),
        ("edit", "--select"),
        ("check", "--approve"),
    ] {
        let o = game(&[sub, "--help"]);
        assert!(o.status.success(), "{sub} --help failed");
        let help = text(&o.stdout);
        assert!(help.contains(needle) && help.contains("--help"), "{sub} help: {help}");
    }
    let o = game(&["--help"]);
    assert!(text(&o.stdout).contains("inspect"));
}

#[test]
fn bad_flags_exit_2_with_claps_error() {
    for args in [
        &["render", "--widht", "5"][..],
        &["render", "--out", "x.png", "--width", "0"],
        &["bench", "--frames", "zero"],
        &["play", "--size", "12"],
        &["render", "--switch", "alcove_door"],
        &["bench", "--judge", "--switch", "=open"],
        &["frobnicate"],
    ] {
        let o = game(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", text(&o.stderr));
        assert!(text(&o.stderr).contains("error"), "{args:?}");
    }
}

/// A file that is not a PNG, given to `compare`: its error once, exit 1.
#[test]
fn compare_says_once_that_a_file_is_not_a_png() {
    let bad = out("not_a_png.png");
    std::fs::write(&bad, "this is not a png file at all, just text\n").unwrap();
    let o = game(&[
        "compare",
        root().join("docs/default.png").to_str().unwrap(),
        bad.to_str().unwrap(),
    ]);
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.matches("Invalid PNG signature").count(), 1, "{err}");
    assert!(err.contains("not_a_png.png"), "{err}");
}

/// An unknown switchable is named, with the ones the scene has.
#[test]
fn an_unknown_switch_lists_the_switchables() {
    let o = game(&[
        "render",
        "--switch",
        "nosuch=open",
        "--out",
        out("nosuch.png").to_str().unwrap(),
    ]);
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("`nosuch`") && err.contains("switchables: alcove_door, shutter_e, shutter_w"),
        "{err}"
    );
}

/// Outside a checkout, commands without a scene say to name one: they never fall back
/// on the folder the binary was built from.
#[test]
fn without_a_scene_outside_a_checkout_commands_say_to_name_one() {
    let outside = std::env::temp_dir().join("lc-engine-outside-checkout");
    std::fs::create_dir_all(&outside).unwrap();
    for args in [&["check"][..], &["render", "--out", "frame.png"][..]] {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_game"))
            .args(args)
            .current_dir(&outside)
            .output()
            .unwrap();
        let err = text(&o.stderr);
        assert!(!o.status.success(), "{args:?}: {}", text(&o.stdout));
        assert!(
            err.contains("no assets/scenes/default.ron here or in a folder above") && !err.contains("panicked"),
            "{args:?}: {err}"
        );
    }
    assert!(!outside.join("frame.png").exists(), "nothing rendered");
}

fn lines(o: &Output) -> Vec<String> {
    text(&o.stdout).lines().map(str::to_owned).collect()
}

#[test]
fn inspect_counts_gltf_and_scenes() {
    let o = game(&["inspect", "tests/data/gltf/BoxTextured.gltf"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let l = lines(&o);
    for expected in [
        "nodes: 3",
        "meshes: 1",
        "primitives: 1",
        "triangles: 12",
        "materials: 1",
        "textures: 1",
        "images: 1",
        "lights: 0",
    ] {
        assert!(l.iter().any(|x| x == expected), "missing `{expected}` in {l:?}");
    }
    let o = game(&["inspect", "tests/scenes/gltf_instance.ron"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let l = lines(&o);
    for expected in [
        "meshes: 1",
        "primitives: 2",
        "triangles: 24",
        "textures: 1",
        "cameras: 1",
        "static: 7",
        "dynamic: 5",
        "lights: 0",
    ] {
        assert!(l.iter().any(|x| x == expected), "missing `{expected}` in {l:?}");
    }
    let dir = root().join("target/test-scenes");
    std::fs::create_dir_all(&dir).unwrap();
    let switch = dir.join("switch.ron");
    std::fs::write(
        &switch,
        r#"(entities: [(name: "door", mesh: Some(Primitive(Cube)), switch: Some((states: [(name: "shut"), (name: "open", hidden: true)], initial: "shut")))])"#,
    )
    .unwrap();
    let o = game(&["inspect", switch.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(lines(&o).iter().any(|x| x == "switchable: 1"), "{:?}", lines(&o));
    // Every line is `name: count`.
    assert!(
        l.iter()
            .all(|x| x.split_once(": ").is_some_and(|(_, n)| n.parse::<usize>().is_ok())),
        "{l:?}"
    );
}

#[test]
fn inspect_rejects_broken_files_cleanly() {
    let dir = root().join("target/test-scenes");
    std::fs::create_dir_all(&dir).unwrap();
    let broken_gltf = dir.join("broken.gltf");
    std::fs::write(
        &broken_gltf,
        "{\"asset\": {\"version\": \"2.0\"}, \"meshes\": [{\"primitives\": [{\"attributes\": {\"POSITION\": 7}}]}]}",
    )
    .unwrap();
    let broken_ron = dir.join("broken.ron");
    std::fs::write(&broken_ron, "(entities: [(name: 3)])").unwrap();
    let missing = dir.join("missing.gltf");
    let unknown = dir.join("notes.txt");
    std::fs::write(&unknown, "hello").unwrap();
    for file in [&broken_gltf, &broken_ron, &missing, &unknown] {
        let o = game(&["inspect", file.to_str().unwrap()]);
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{}: {err}", file.display());
        let name = file.file_name().unwrap().to_str().unwrap();
        assert!(
            err.starts_with("error: ") && err.contains(name),
            "{}: {err}",
            file.display()
        );
        assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}

/// `inspect` on a glTF file prints every finding of the whole-file check, not only the
/// first, each with its JSON pointer and code, then the totals; errors exit 1.
#[test]
fn inspect_lists_every_gltf_finding_with_totals() {
    let dir = root().join("target/test-scenes");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("three_faults.gltf");
    let mut doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(root().join("tests/data/gltf/invalid/valid_quad.gltf")).unwrap())
            .unwrap();
    doc["bufferViews"]
        .as_array_mut()
        .unwrap()
        .push(serde_json::json!({"buffer": 0, "byteLength": 24, "byteStride": 32}));
    doc["nodes"] =
        serde_json::json!([{"mesh": 0, "rotation": [0.5, 0.0, 0.0, 0.8]}, {"children": [2]}, {"children": [1]}]);
    std::fs::write(&file, serde_json::to_vec_pretty(&doc).unwrap()).unwrap();
    let o = game(&["inspect", file.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
    let l = lines(&o);
    for expected in [
        "/bufferViews/1/byteStride: byteStride 32 is greater than byteLength 24 [BUFFER_VIEW_TOO_BIG_BYTE_STRIDE]",
        "/nodes/1: node is part of a node loop [NODE_LOOP]",
        "/nodes/2: node is part of a node loop [NODE_LOOP]",
        "/nodes/0/rotation: rotation has length",
    ] {
        assert!(
            l.iter()
                .any(|x| x.contains(expected) && x.contains("three_faults.gltf")),
            "missing `{expected}` in {l:?}"
        );
    }
    assert!(
        l.iter()
            .any(|x| x.starts_with("warning: ") && x.contains("[ROTATION_NON_UNIT]")),
        "{l:?}"
    );
    assert_eq!(l.last().map(String::as_str), Some("errors: 3, warnings: 1"), "{l:?}");
    let err = text(&o.stderr);
    assert!(err.starts_with("error: ") && err.contains("3 glTF error(s)"), "{err}");

    // A file with warnings only loads: exit 0, its counts, then the totals.
    let o = game(&["inspect", "tests/data/gltf/BoxTextured.gltf"]);
    assert!(o.status.success());
    let l = lines(&o);
    assert!(
        l.iter()
            .any(|x| x.starts_with("warning: ") && x.contains("[MESH_PRIMITIVE_ACCESSOR_WITHOUT_BYTESTRIDE]")),
        "{l:?}"
    );
    assert_eq!(l.last().map(String::as_str), Some("errors: 0, warnings: 2"), "{l:?}");
}

/// A scripted path's switch event closes a shutter during `play`: the probe it affects is
/// re-baked in the background (`rebakes_done` 1 in the HUD's report, with the longest
/// frame meanwhile), and the run goes on to its end.
#[test]
fn play_path_events_switch_a_shutter_and_rebake_in_the_background() {
    if !have_display() {
        return;
    }
    let dir = root().join("target/test-scenes");
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("shutter_room.ron");
    let _ = std::fs::remove_dir_all(dir.join("shutter_room.bake"));
    std::fs::write(
        &scene,
        r#"(
    entities: [
        (name: "floor", transform: (scale: (6.0, 1.0, 6.0)), mesh: Some(Primitive(Plane))),
        (name: "shutter", transform: (translation: (0.0, 1.5, -2.9), scale: (2.0, 2.0, 0.1)), mesh: Some(Primitive(Cube)),
         switch: Some((states: [(name: "open", hidden: true), (name: "closed")], initial: "open"))),
        (name: "sun", transform: (translation: (0.0, 4.0, 2.0), look_at: Some((0.0, 0.0, 0.0))), light: Some((kind: Directional, intensity: 2.0))),
        (name: "probe", transform: (translation: (0.0, 1.5, 0.0), scale: (6.0, 3.0, 6.0)), probe: Some((resolution: 32))),
        (name: "camera", transform: (translation: (0.0, 1.6, 2.5), look_at: Some((0.0, 1.0, -3.0))), camera: Some(())),
    ],
    camera_paths: [(
        name: "look",
        keys: [(time: 0.0, position: (0.0, 1.6, 2.5), look_at: (0.0, 1.0, -3.0)), (time: 2.0, position: (0.5, 1.6, 2.0), look_at: (0.0, 1.0, -3.0))],
        events: [(time: 0.3, switch: "shutter", state: "closed")],
    )],
)"#,
    )
    .unwrap();
    let o = game(&[
        "play",
        scene.to_str().unwrap(),
        "--path",
        "look",
        "--frames",
        "45",
        "--size",
        "160x90",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let hud = hud_report(&o);
    assert_eq!(hud["frames"], 45, "{hud}");
    assert_eq!(hud["rebakes_done"], 1, "the closed shutter's probe re-baked: {hud}");
    assert!(hud["rebake_frame_ms_max"].as_f64().unwrap() > 0.0, "{hud}");
    // Without profiling there are no GPU times, and the report says why.
    assert!(hud["gpu_ms"].is_null() && hud["profiling"] == false, "{hud}");

    // A bad event is a load error naming the path.
    let bad = dir.join("shutter_bad.ron");
    let text_bad = std::fs::read_to_string(&scene)
        .unwrap()
        .replace("state: \"closed\"", "state: \"ajar\"");
    std::fs::write(&bad, text_bad).unwrap();
    let o = game(&["inspect", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = text(&o.stderr);
    assert!(err.contains("`look`") && err.contains("`ajar`"), "{err}");
}

/// The same through `game play --path`: a cover five metres above a skylight, far
/// outside every box of the room's probe, closes at 0.3 s; play's re-baker re-bakes the
/// probe (its bake point sees the cover through the skylight), and the floor's sunlit
/// patch is gone from the last frame.
#[test]
fn play_path_closes_a_cover_far_above_a_skylight_and_rebakes_the_probe_that_sees_it() {
    if !have_display() {
        return;
    }
    let scene = root().join("tests/scenes/skylight_room.ron");
    let _ = std::fs::remove_dir_all(root().join("tests/scenes/skylight_room.bake"));
    let run = |frames: &str| {
        let shot = out(&format!("skylight_play_{frames}.png"));
        let o = game(&[
            "play",
            scene.to_str().unwrap(),
            "--path",
            "look",
            "--frames",
            frames,
            "--size",
            "160x160",
            "--screenshot",
            shot.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", text(&o.stderr));
        (hud_report(&o), read_png(&shot))
    };
    // Before the event: the patch lights the floor below the camera.
    let (hud, open) = run("5");
    assert_eq!(hud["rebakes_done"], 0, "{hud}");
    let (hud, closed) = run("30");
    assert_eq!(hud["rebakes_done"], 1, "the probe that sees the cover re-baked: {hud}");
    // Below the game's corner text (top left).
    let bright = |img: &image::RgbaImage| {
        img.enumerate_pixels()
            .filter(|(_, y, p)| *y >= 64 && p[0] > 100)
            .count()
    };
    assert!(bright(&open) > 500, "open, a sunlit patch: {} px", bright(&open));
    assert_eq!(bright(&closed), 0, "closed, none");
}

fn read_png(path: &Path) -> image::RgbaImage {
    image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgba8()
}

/// Fraction of pixels that differ clearly from the top-left (background) pixel.
fn foreground_fraction(img: &image::RgbaImage) -> f64 {
    let bg = *img.get_pixel(0, 0);
    let diff = img
        .pixels()
        .filter(|p| (0..3).map(|c| (p[c] as i32 - bg[c] as i32).abs()).sum::<i32>() > 24)
        .count();
    diff as f64 / (img.width() * img.height()) as f64
}

#[test]
fn render_default_scene_and_each_sample() {
    if !have_gpu() {
        return;
    }
    let png = out("cli-default.png");
    let o = game(&[
        "render",
        "--out",
        png.to_str().unwrap(),
        "--width",
        "256",
        "--height",
        "256",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let img = read_png(&png);
    assert_eq!(img.dimensions(), (256, 256));
    assert!(foreground_fraction(&img) > 0.5, "the room fills the view");

    let o = game(&["render", "--camera", "nosuch", "--out", png.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr).contains("main, overview"),
        "lists cameras: {}",
        text(&o.stderr)
    );

    for sample in ["Box", "BoxTextured"] {
        let png = out(&format!("cli-{sample}.png"));
        let file = format!("tests/data/gltf/{sample}.gltf");
        let o = game(&[
            "render",
            "--gltf",
            &file,
            "--out",
            png.to_str().unwrap(),
            "--width",
            "128",
            "--height",
            "128",
        ]);
        assert!(o.status.success(), "{sample}: {}", text(&o.stderr));
        let f = foreground_fraction(&read_png(&png));
        // The automatic camera frames the model: it fills a good part of the view
        // without spilling over the edges.
        assert!(f > 0.2 && f < 0.8, "{sample}: foreground {f}");
    }
}

#[test]
fn bench_writes_the_report() {
    if !have_gpu() {
        return;
    }
    let json_path = out("bench.json");
    let o = game(&[
        "bench",
        "--frames",
        "5",
        "--warmup",
        "1",
        "--width",
        "256",
        "--height",
        "128",
        "--json",
        json_path.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json_path).unwrap()).unwrap();
    assert!(v["adapter"].is_string() && v["backend"].is_string());
    assert_eq!(
        (v["width"].as_u64(), v["height"].as_u64(), v["frames"].as_u64()),
        (Some(256), Some(128), Some(5))
    );
    let f = &v["frame_ms"];
    let (median, min, max) = (
        f["median"].as_f64().unwrap(),
        f["min"].as_f64().unwrap(),
        f["max"].as_f64().unwrap(),
    );
    assert!(min > 0.0 && min <= median && median <= max, "{f}");
    for pass in ["forward", "tonemap"] {
        let p = &v["passes"][pass];
        assert!(p["cpu_ms_median"].as_f64().is_some(), "{pass}: {p}");
        // GPU times are null only where the adapter lacks timestamp queries.
        assert!(
            p["gpu_ms_median"].is_null() || p["gpu_ms_median"].as_f64().unwrap() > 0.0,
            "{pass}: {p}"
        );
        if v["adapter"].as_str().unwrap().contains("llvmpipe") {
            assert!(p["gpu_ms_median"].as_f64().is_some(), "lavapipe has timestamps: {p}");
        }
    }
    assert!(v["settings"]["exposure"].is_number());
    assert_eq!(v["settings"]["profiling"], true);
}

fn have_display() -> bool {
    if std::env::var_os("DISPLAY").is_none() && std::env::var_os("WAYLAND_DISPLAY").is_none() {
        assert!(!in_ci(), "CI=true but no DISPLAY: run the tests under xvfb-run");
        eprintln!("\n!!!!!!!! SKIPPING PLAY TEST: no DISPLAY (use xvfb-run) !!!!!!!!\n");
        return false;
    }
    true
}

/// The `hud: {...}` line `play --frames` prints at the end.
fn hud_report(o: &Output) -> serde_json::Value {
    let stdout = text(&o.stdout);
    let line = stdout
        .lines()
        .find_map(|l| l.strip_prefix("hud: "))
        .unwrap_or_else(|| panic!("no hud line in {stdout}"));
    serde_json::from_str(line).unwrap_or_else(|e| panic!("{e}: {line}"))
}

/// The demo level along its scripted `tour` path: 120 frames on the fixed 30 Hz clock
/// (4 s) in a real window, which pick up the two crystals the path passes; the
/// screenshot (with the game's HUD corner) matches the golden, and what the HUD measured
/// is sane.
#[test]
fn play_follows_a_scripted_path_collects_crystals_and_matches_the_golden() {
    if !have_display() {
        return;
    }
    let png = out("play-tour.png");
    let _ = std::fs::remove_file(&png);
    let o = game(&[
        "play",
        "--path",
        "tour",
        "--frames",
        "120",
        "--size",
        "640x360",
        "--set",
        "profiling=true",
        "--screenshot",
        png.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let stdout = text(&o.stdout);
    assert!(
        stdout.contains("collected crystal_1") && stdout.contains("collected crystal_2"),
        "{stdout}"
    );
    let img = read_png(&png);
    assert_eq!(img.dimensions(), (640, 360));
    let stats = scene_tests::golden::check("play_tour", &img, scene_tests::golden::Thresholds::default())
        .unwrap_or_else(|e| panic!("{e:#}"));
    eprintln!("play_tour FLIP: {stats:?}");

    let hud = hud_report(&o);
    assert_eq!(hud["frames"], 120, "{hud}");
    assert_eq!(hud["crystals"]["collected"], 2, "{hud}");
    assert_eq!(hud["crystals"]["total"], 6, "{hud}");
    assert_eq!(hud["won"], false);
    assert_eq!(hud["mode"], "scripted");
    assert_eq!(hud["rebakes_done"], 0, "the sun moves, nothing re-bakes: {hud}");
    // The sun's clock: 10:30 + 4 s at 20 s per hour.
    let hour = hud["hour"].as_f64().unwrap();
    assert!((hour - 10.7).abs() < 0.01, "{hour}");
    let mean = hud["frame_ms_mean"].as_f64().unwrap();
    let median = hud["frame_ms_median"].as_f64().unwrap();
    assert!(mean.is_finite() && mean > 0.0 && mean < 60_000.0, "{hud}");
    assert!(median > 0.0 && median <= mean * 10.0, "{hud}");
    // Every pass of the frame is timed on the GPU, each a positive part of the frame.
    let gpu = hud["gpu_ms"].as_object().unwrap();
    let mut gpu_total = 0.0;
    for pass in ["shadow_map", "planar_reflection", "forward", "tonemap"] {
        let ms = gpu
            .get(pass)
            .and_then(|v| v.as_f64())
            .unwrap_or_else(|| panic!("no GPU time for {pass}: {hud}"));
        assert!(ms.is_finite() && ms > 0.0, "{pass}: {ms}");
        gpu_total += ms;
    }
    assert!(
        gpu["forward"].as_f64().unwrap() > gpu["tonemap"].as_f64().unwrap(),
        "{hud}"
    );
    assert!(
        gpu_total < mean * 3.0 + 50.0,
        "GPU passes {gpu_total} ms vs frame {mean} ms"
    );
    let cpu = hud["cpu_ms"].as_object().unwrap();
    assert!(
        cpu.values()
            .all(|v| v.as_f64().is_some_and(|ms| (0.0..10_000.0).contains(&ms))),
        "{hud}"
    );
}

/// Real-time play on the level: walking mode from the start camera, the window shows the
/// scene; a missing scene is a clean error.
#[test]
fn play_walks_the_level_in_real_time_and_rejects_a_missing_scene() {
    if !have_display() {
        return;
    }
    let png = out("play.png");
    let _ = std::fs::remove_file(&png);
    let o = game(&[
        "play",
        "--frames",
        "10",
        "--size",
        "320x192",
        "--screenshot",
        png.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let img = read_png(&png);
    assert_eq!(img.dimensions(), (320, 192));
    assert!(foreground_fraction(&img) > 0.3, "the window shows the scene");
    let hud = hud_report(&o);
    assert_eq!(hud["mode"], "walk", "{hud}");
    assert_eq!(hud["crystals"]["collected"], 0, "{hud}");

    let o = game(&["play", "no/such/scene.ron", "--frames", "1"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("no/such/scene.ron"));
    let o = game(&["play", "--path", "nosuch", "--frames", "1"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr).contains("no camera path named `nosuch` (paths: tour)"),
        "{}",
        text(&o.stderr)
    );
}

/// The dynamic render scale on a scripted run with a target no frame can meet: it steps
/// down, never up, to the bottom of its range and stays there (the unit tests of
/// `engine/src/render/scale.rs` show it settling on reachable targets without pumping).
#[test]
fn play_with_a_dynamic_render_scale_comes_down_to_its_floor_and_stays() {
    if !have_display() {
        return;
    }
    let o = game(&[
        "play",
        "--path",
        "tour",
        "--frames",
        "100",
        "--size",
        "320x180",
        "--set",
        "render.dynamic=true",
        "--set",
        "render.target_ms=0.5",
        "--set",
        "render.min_scale=0.5",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let hud = hud_report(&o);
    let scales: Vec<f64> = hud["render_scales"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    eprintln!("render scale frame by frame: {scales:?}");
    assert_eq!(scales.len(), 99, "every frame but the first: {hud}");
    assert_eq!(scales[0], 1.0, "it starts at the top of its range");
    assert!(
        scales.windows(2).all(|w| w[1] <= w[0]),
        "it only comes down: {scales:?}"
    );
    assert!(
        scales[60..].iter().all(|s| *s == 0.5),
        "it rests at its floor: {scales:?}"
    );
    assert_eq!(hud["render_scale"], 0.5, "{hud}");
    assert_eq!(hud["render_size"], serde_json::json!([160, 90]), "{hud}");
    assert_eq!(hud["input"], "keyboard", "{hud}");
}

/// The editor opens on the level with its panels around the viewport (a probe selected:
/// its inspector and highlighted gizmo) and matches its golden; a bad selection is a
/// clean error.
#[test]
fn edit_shows_the_panels_and_matches_the_golden() {
    if !have_display() {
        return;
    }
    let png = out("edit.png");
    let _ = std::fs::remove_file(&png);
    let o = game(&[
        "edit",
        "--frames",
        "30",
        "--size",
        "1280x720",
        "--select",
        "hall_probe",
        "--screenshot",
        png.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let img = read_png(&png);
    assert_eq!(img.dimensions(), (1280, 720));
    let stats = scene_tests::golden::check("edit_panels", &img, scene_tests::golden::Thresholds::default())
        .unwrap_or_else(|e| panic!("{e:#}"));
    eprintln!("edit_panels FLIP: {stats:?}");
    let o = game(&["edit", "--select", "nosuch", "--frames", "1"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr).contains("no entity named `nosuch`"),
        "{}",
        text(&o.stderr)
    );
}

#[test]
fn bake_writes_ktx2_files_and_debug_probe_writes_a_cross() {
    if !have_gpu() {
        return;
    }
    let dir = root().join("target/test-bakes/cli");
    let _ = std::fs::remove_dir_all(&dir);
    let o = game(&["bake", "assets/scenes/default.ron", "--out", dir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    for probe in ["hall_probe", "alcove_probe", "ice_probe"] {
        let file = dir.join(format!("{probe}.ktx2"));
        let bytes = std::fs::read(&file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
        assert_eq!(&bytes[..12], b"\xABKTX 20\xBB\r\n\x1A\n", "{probe}: KTX2 identifier");
    }
    let png = out("cli-cross.png");
    let o = game(&["render", "--debug-probe", "hall_probe", "--out", png.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let img = read_png(&png);
    assert_eq!(img.dimensions(), (4 * 128, 3 * 128), "a 4x3 cross of 128² faces");
    // Every face of the cross holds the room (it varies), not the flat background fill.
    for (col, row) in [(1, 0), (0, 1), (1, 1), (2, 1), (3, 1), (1, 2)] {
        let values: Vec<u8> = (0..128u32)
            .flat_map(|y| (0..128u32).map(move |x| (x, y)))
            .map(|(x, y)| img.get_pixel(col * 128 + x, row * 128 + y)[1])
            .collect();
        let (lo, hi) = (values.iter().min().unwrap(), values.iter().max().unwrap());
        assert!(hi - lo > 8, "face at ({col}, {row}) is flat: {lo}..{hi}");
    }
    let o = game(&["render", "--debug-probe", "nosuch", "--out", png.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr).contains("alcove_probe, hall_probe, ice_probe"),
        "{}",
        text(&o.stderr)
    );

    let o = game(&["inspect", "assets/scenes/default.ron"]);
    assert!(lines(&o).iter().any(|l| l == "probes: 3"), "{:?}", lines(&o));
}

#[test]
fn bench_compare_shadows_reports_every_mode_and_ratio() {
    if !have_gpu() {
        return;
    }
    let json_path = out("bench-shadows.json");
    let o = game(&[
        "bench",
        "--compare",
        "shadows",
        "--frames",
        "2",
        "--rounds",
        "1",
        "--warmup",
        "1",
        "--width",
        "128",
        "--height",
        "64",
        "--json",
        json_path.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json_path).unwrap()).unwrap();
    let configs = v["configs"].as_array().unwrap();
    assert_eq!(configs.len(), 13, "3 modes x 3 subdivisions, 4 lamp configurations");
    for c in configs {
        assert!(c["frame_ms_median"].as_f64().unwrap() > 0.0, "{c}");
        let bytes = c["shadow_bytes_per_frame"].as_u64().unwrap();
        let (drawn, kept) = (
            c["shadow_layers"]["rendered"].as_u64().unwrap(),
            c["shadow_layers"]["kept"].as_u64().unwrap(),
        );
        // Kept layers draw none of the casters their views list.
        let (listed, drawn_casters) = (
            c["shadow_draws"]["listed"].as_u64().unwrap(),
            c["shadow_draws"]["drawn"].as_u64().unwrap(),
        );
        assert!(drawn_casters <= listed && (drawn > 0 || drawn_casters == 0), "{c}");
        let face = 512 * 512 * 4;
        match c["mode"].as_str().unwrap() {
            // The whole shell goes into a 2048² depth map every frame...
            "shadowmap" => assert_eq!((bytes, drawn), (2048 * 2048 * 4, 1), "{c}"),
            // ...as do four lamps' 24 faces when none is kept...
            "lamps 4 redrawn" => assert_eq!((bytes, drawn, kept), (24 * face, 24, 0), "{c}"),
            // ...while lamps that do not move, with nothing moving in range, keep their
            // faces after the first frame,
            "lamps 1" => assert_eq!((bytes, drawn, kept), (0, 0, 6), "{c}"),
            "lamps 4" => assert_eq!((bytes, drawn, kept), (0, 0, 24), "{c}"),
            // and LC shadows write nothing per frame (no dynamic casters here).
            _ => assert_eq!((bytes, drawn, kept), (0, 0, 0), "{c}"),
        }
    }
    let tris: Vec<u64> = configs
        .iter()
        .map(|c| c["static_triangles"].as_u64().unwrap())
        .collect();
    assert_eq!(tris[3], 4 * tris[0]);
    assert_eq!(tris[6], 16 * tris[0]);
    for key in [
        "shadowmap/lc x1",
        "lc/none x1",
        "shadowmap/lc x16",
        "lc x16 / lc x1",
        "lamps 4 / lamps 0",
        "lamps 4 redrawn / lamps 4",
    ] {
        assert!(v["ratios"][key].as_f64().is_some_and(|r| r > 0.0), "{key}");
    }
}

/// `game probes` prints each probe's box, bake point, resolution and error figures;
/// `--fit NAME --write` puts a box dragged off its walls back on them, editing the
/// file in place: every other byte (comments, layout) as it was, so here the shipped
/// file comes back byte for byte. Mistakes are clean errors.
#[test]
fn probes_prints_figures_and_fit_writes_the_box_in_place() {
    let o = game_headless(&["probes"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let stdout = text(&o.stdout);
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), 3, "{stdout}");
    for (line, probe) in lines.iter().zip(["alcove_probe", "hall_probe", "ice_probe"]) {
        assert!(line.starts_with(&format!("{probe}: box centre")), "{line}");
        assert!(
            line.contains("error mean") && line.contains("inside geometry: no"),
            "{line}"
        );
    }

    let dir = out("probes_fit");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("scenes")).unwrap();
    for sub in ["models", "parts", "textures"] {
        std::os::unix::fs::symlink(root().join("assets").join(sub), dir.join(sub)).unwrap();
    }
    let shipped = std::fs::read_to_string(root().join("assets/scenes/default.ron")).unwrap();
    let box_line = "transform: (translation: (10.7, 1.75, 0.0), scale: (4.6, 3.5, 5.0)),";
    assert_eq!(shipped.matches(box_line).count(), 1, "the alcove probe's box");
    let shrunk = shipped.replace(
        box_line,
        "transform: (translation: (10.7, 1.75, 0.0), scale: (3.6, 3.5, 5.0)),",
    );
    let scene = dir.join("scenes/level.ron");
    std::fs::write(&scene, &shrunk).unwrap();
    let path = scene.to_str().unwrap();
    let o = game_headless(&["probes", "--fit", "alcove_probe", "--write", path]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let report = text(&o.stdout);
    assert!(
        report.contains("alcove_probe fitted:") && report.contains("wrote alcove_probe's box"),
        "{report}"
    );
    assert_eq!(
        std::fs::read_to_string(&scene).unwrap(),
        shipped,
        "only the box changed, back to the shipped one"
    );
    assert_eq!(
        std::fs::read_to_string(scene.with_extension("ron.bak")).unwrap(),
        shrunk,
        "the previous file is kept"
    );

    for (args, message) in [
        (
            vec!["probes", "--write", path],
            "--write stores a fitted box: say which probe with --fit NAME",
        ),
        (
            vec!["probes", "--fit", "nosuch", path],
            "no probe named `nosuch` (probes: alcove_probe, hall_probe, ice_probe)",
        ),
    ] {
        let o = game_headless(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(text(&o.stderr).contains(message), "{args:?}: {}", text(&o.stderr));
    }
}

/// A room turned 30° as a group, its walls and its probe children of it: `game probes
/// --fit --write` fits the probe in world space and writes the box in the room's space.
/// The written box lies on the room's inner surfaces within 1 cm, the entity keeps its
/// parent, and `game probes` then reports the fitted figures. A parent scaled unevenly,
/// with the room's walls turned against its axes, is refused, saying why.
#[test]
fn probes_fit_writes_a_childs_box_in_its_parents_space() {
    use engine::glam::{Quat, Vec3};
    let dir = out("probes_fit_child");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    // The room's inner box: x ±4, y 0..3, z ±3 in the room's space.
    let room = |parent_transform: &str, walls_turn: f32| {
        let wall = |name: &str, t: (f32, f32, f32), s: (f32, f32, f32)| {
            format!(
                "(name: \"{name}\", parent: \"room\", transform: (translation: ({}, {}, {}), rotation_deg: (0.0, {walls_turn}, 0.0), scale: ({}, {}, {})), mesh: Primitive(Cube)),",
                t.0, t.1, t.2, s.0, s.1, s.2
            )
        };
        [
            "(entities: [".to_string(),
            format!("(name: \"room\", transform: {parent_transform}),"),
            wall("floor", (0.0, -0.1, 0.0), (8.4, 0.2, 6.4)),
            wall("ceiling", (0.0, 3.1, 0.0), (8.4, 0.2, 6.4)),
            wall("north", (0.0, 1.5, -3.1), (8.4, 3.0, 0.2)),
            wall("south", (0.0, 1.5, 3.1), (8.4, 3.0, 0.2)),
            wall("west", (-4.1, 1.5, 0.0), (0.2, 3.0, 6.4)),
            wall("east", (4.1, 1.5, 0.0), (0.2, 3.0, 6.4)),
            // Off its walls: smaller, and shifted.
            "(name: \"room_probe\", parent: \"room\", transform: (translation: (0.3, 1.4, 0.2), scale: (6.0, 2.5, 5.0)), probe: (resolution: 32)),".into(),
            "])".into(),
        ]
        .join("\n")
    };
    let scene = dir.join("turned_room.ron");
    let turned = "(translation: (3.0, 0.0, -2.0), rotation_deg: (0.0, 30.0, 0.0))";
    std::fs::write(&scene, room(turned, 0.0)).unwrap();
    let path = scene.to_str().unwrap();
    let o = game_headless(&["probes", "--fit", "room_probe", "--write", path]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let report = text(&o.stdout);
    assert!(report.contains("wrote room_probe's box"), "{report}");
    let mean = |line: &str| -> f32 {
        let at = line.find("error mean ").expect("figures") + "error mean ".len();
        line[at..].split('°').next().unwrap().parse().unwrap()
    };
    let line_of = |report: &str, start: &str| report.lines().find(|l| l.starts_with(start)).unwrap().to_string();
    let (before, fitted) = (
        mean(&line_of(&report, "room_probe in the file:")),
        mean(&line_of(&report, "room_probe fitted:")),
    );
    assert!(
        fitted < before * 0.5,
        "the fit halves the error at least: {before}° -> {fitted}°"
    );

    // Written under the room, and in the world on its inner surfaces.
    let loaded = engine::scene::Scene::load(&scene).unwrap();
    let file = engine::scene::parse_scene(&scene, &std::fs::read_to_string(&scene).unwrap()).unwrap();
    let desc = file.entities.iter().find(|e| e.name == "room_probe").unwrap();
    assert_eq!(desc.parent.as_deref(), Some("room"), "the probe keeps its parent");
    let probe = engine::components::scene_probes(&loaded.world)
        .into_iter()
        .find(|(_, p)| p.name == "room_probe")
        .unwrap()
        .1;
    let rotation = Quat::from_rotation_y(30f32.to_radians());
    let expected: Vec<Vec3> = (0..8)
        .map(|i| {
            let local = Vec3::new(
                if i & 1 == 0 { -4.0 } else { 4.0 },
                if i & 2 == 0 { 0.0 } else { 3.0 },
                if i & 4 == 0 { -3.0 } else { 3.0 },
            );
            Vec3::new(3.0, 0.0, -2.0) + rotation * local
        })
        .collect();
    let p = &probe.proxy;
    for i in 0..8 {
        let unit = Vec3::new(
            if i & 1 == 0 { -0.5 } else { 0.5 },
            if i & 2 == 0 { -0.5 } else { 0.5 },
            if i & 4 == 0 { -0.5 } else { 0.5 },
        );
        let corner = p.center + p.rotation * (unit * p.size);
        let off = expected
            .iter()
            .map(|e| e.distance(corner))
            .fold(f32::INFINITY, f32::min);
        assert!(
            off < 0.01,
            "corner {corner} is {:.1} mm off the room's inner surfaces",
            off * 1e3
        );
    }
    let o = game_headless(&["probes", path]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let now = mean(&line_of(&text(&o.stdout), "room_probe:"));
    assert!(
        (now - fitted).abs() < 0.01,
        "the written box measures as fitted: {now}° vs {fitted}°"
    );

    // A parent scaled unevenly whose walls (and so the fitted box) are turned against it.
    let sheared = dir.join("sheared_room.ron");
    std::fs::write(
        &sheared,
        room("(translation: (3.0, 0.0, -2.0), scale: (1.5, 1.0, 1.0))", 20.0),
    )
    .unwrap();
    let o = game_headless(&["probes", "--fit", "room_probe", "--write", sheared.to_str().unwrap()]);
    let err = text(&o.stderr);
    assert!(!o.status.success(), "refused");
    assert!(
        err.contains("`room_probe`")
            && err.contains("`room`")
            && err.contains("scaled unevenly")
            && err.contains("sheared"),
        "{err}"
    );
}
