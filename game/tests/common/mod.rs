//! What the `game` binary's tests share: the repository root, running the binary, and
//! whether a GPU adapter is there (under CI a missing one fails).
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::{Command, Output};

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

pub fn out(name: &str) -> PathBuf {
    let dir = root().join("target/test-images");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

pub fn game(args: &[&str]) -> Output {
    run_game(args, true)
}

/// `game` without a display: for the commands that open no window (`check`), so that
/// dozens of short runs do not connect to the X server the windowed tests share.
pub fn game_headless(args: &[&str]) -> Output {
    run_game(args, false)
}

fn run_game(args: &[&str], display: bool) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_game"));
    if !display {
        cmd.env_remove("DISPLAY").env_remove("WAYLAND_DISPLAY");
    }
    cmd.args(args).current_dir(root());
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        let dir = std::env::temp_dir().join("game-cli-xdg");
        std::fs::create_dir_all(&dir).unwrap();
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700)).unwrap();
        }
        cmd.env("XDG_RUNTIME_DIR", dir);
    }
    cmd.output().expect("running game")
}

pub fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

pub use scene_tests::in_ci;

/// True if the GPU commands can run here; under CI a missing adapter is a failure. The
/// probe renders a scene without probes: the shipped level's bakes are not in git, and
/// tests probing at once would each bake and write them while another reads them.
pub fn have_gpu() -> bool {
    let scene = root().join("tests/scenes/sphere_lit.ron");
    let o = game(&[
        "render",
        scene.to_str().unwrap(),
        "--out",
        out("probe.png").to_str().unwrap(),
        "--width",
        "64",
        "--height",
        "64",
    ]);
    if o.status.success() {
        return true;
    }
    let err = text(&o.stderr);
    assert!(!in_ci(), "CI=true but `game render` failed: {err}");
    eprintln!("\n!!!!!!!! SKIPPING GPU CLI TEST: {err} !!!!!!!!\n");
    false
}
