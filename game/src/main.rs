//! `game`: plays the demo level (the default), edits scenes, renders them headless,
//! inspects scene and glTF files, bakes probes and benchmarks the renderer.

// The native program's parts; what it shares with the web build is the library
// (src/lib.rs: `game::play`, `game::hud`, `game::egui_paint`).
mod app;
mod check;
mod commands;
mod editor;

use anyhow::Result;
use app::{log_capture, play};
use clap::{Args, Parser, Subcommand};
use commands::{headless, inspect, probes};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "game",
    version,
    about = "Local-cubemap engine: play, edit, render, inspect, bake and benchmark scenes"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Open a window on a scene (default: the shipped demo scene) and fly around it.
    Play(PlayArgs),
    /// Render a scene (or a lone glTF file) headless to a PNG.
    Render(RenderArgs),
    /// Print what a scene (.ron) or glTF (.gltf/.glb) file contains, one `name: count` per line.
    Inspect(InspectArgs),
    /// Render N frames headless and write timings as JSON.
    Bench(BenchArgs),
    /// Bake every local-cubemap probe of a scene and write them as KTX2 files.
    Bake(BakeArgs),
    /// Open a scene in the editor: outliner, inspector, gizmos, live re-bake, undo, save.
    Edit(EditArgs),
    /// Print each probe's box, bake point, resolution and how far its box is from the
    /// room; with --fit NAME, the box fitted to that probe's room (--write stores it).
    Probes(ProbesArgs),
    /// Compare two images with FLIP (NVIDIA's perceptual difference): print the mean and
    /// the 99th percentile, write the error map with --out, exit 1 above --max-mean.
    Compare(CompareArgs),
    /// Run the scene checks of `<scene>.checks.ron` files: views against approved images,
    /// bakes, probe coverage, loading, setting changes, frame budgets. Exit 1 when a check
    /// fails, 2 on a bad checks file.
    Check(check::CheckArgs),
}

#[derive(Args, Debug)]
pub struct CompareArgs {
    /// The reference image (PNG).
    pub reference: PathBuf,
    /// The image compared with it, of the same size.
    pub test: PathBuf,
    /// Fail (exit 1) when the FLIP mean is above this.
    #[arg(long)]
    pub max_mean: Option<f32>,
    /// Write the FLIP error map (magma colours) here.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

#[derive(Args, Debug)]
pub struct EditArgs {
    /// Scene file (RON); the shipped default scene when omitted.
    pub scene: Option<PathBuf>,
    /// Select this entity at start.
    #[arg(long, value_name = "NAME")]
    pub select: Option<String>,
    /// Viewport shading at start (the Debug views panel switches it).
    #[arg(long, default_value = "shaded", value_parser = clap::value_parser!(engine::settings::DebugView))]
    pub view: engine::settings::DebugView,
    /// Debug image at start: `shadow-map`, or a probe's name for its cube faces.
    #[arg(long, value_name = "IMAGE")]
    pub image: Option<String>,
    /// Exit after this many frames (tests).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub frames: Option<u64>,
    /// Write the last frame (panels included) to this PNG before exiting (with --frames).
    #[arg(long)]
    pub screenshot: Option<PathBuf>,
    /// Window size in pixels, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720", value_parser = parse_size)]
    pub size: (u32, u32),
}

#[derive(Args, Debug)]
pub struct BakeArgs {
    /// Scene file (RON); the shipped default scene when omitted.
    pub scene: Option<PathBuf>,
    /// Folder for the KTX2 files (default: `<scene>.bake/` beside the scene, where
    /// play/render/bench look for them).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// After the bake that is written, bake this many more times in the same process
    /// (the driver's shaders compiled by then) and print the median time of those.
    #[arg(long, default_value_t = 0, value_parser = clap::value_parser!(u32).range(0..=100))]
    pub rounds: u32,
    #[command(flatten)]
    pub settings: SettingsArgs,
}

/// Options shared by every command that renders.
#[derive(Args, Clone, Debug, Default)]
pub struct SettingsArgs {
    /// Override a render setting from the scene, e.g. `--set exposure=1.5` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE", long_help = set_help())]
    pub overrides: Vec<String>,
}

#[derive(Args, Debug)]
pub struct PlayArgs {
    /// Scene file (RON); the shipped default scene when omitted.
    pub scene: Option<PathBuf>,
    /// Camera to start from (the scene's first camera when omitted).
    #[arg(long)]
    pub camera: Option<String>,
    /// Follow the scene's scripted camera path NAME instead of the player's input; the
    /// simulation then runs on a fixed 30 Hz clock, so runs are reproducible.
    #[arg(long, value_name = "NAME")]
    pub path: Option<String>,
    /// Start in free-fly mode instead of walking (F toggles).
    #[arg(long)]
    pub fly: bool,
    /// Exit after this many frames.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub frames: Option<u64>,
    /// Write the last frame to this PNG before exiting (with --frames, or on Esc).
    #[arg(long)]
    pub screenshot: Option<PathBuf>,
    /// Show the HUD (frame and pass timings) from the start; F1 toggles it.
    #[arg(long)]
    pub hud: bool,
    /// Window size in pixels, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720", value_parser = parse_size)]
    pub size: (u32, u32),
    #[command(flatten)]
    pub settings: SettingsArgs,
}

#[derive(Args, Debug)]
pub struct RenderArgs {
    /// Scene file (RON); the shipped default scene when omitted.
    #[arg(conflicts_with = "gltf")]
    pub scene: Option<PathBuf>,
    /// Render this glTF file alone, framed by an automatic camera and a default light.
    #[arg(long)]
    pub gltf: Option<PathBuf>,
    /// Output PNG.
    #[arg(long)]
    pub out: PathBuf,
    #[arg(long, default_value_t = 1280, value_parser = clap::value_parser!(u32).range(1..=8192))]
    pub width: u32,
    #[arg(long, default_value_t = 720, value_parser = clap::value_parser!(u32).range(1..=8192))]
    pub height: u32,
    /// Camera name (the scene's first camera when omitted).
    #[arg(long)]
    pub camera: Option<String>,
    /// Instead of a frame, write the six faces of this probe's bake (mip 0) as a cross.
    #[arg(long, value_name = "PROBE", conflicts_with = "gltf")]
    pub debug_probe: Option<String>,
    /// Put a switchable (door, shutter) in a named state first, e.g.
    /// `--switch shutter_w=closed` (repeatable), as play does: the probes it changes
    /// are re-baked (in memory; the bake files keep the scene as loaded).
    #[arg(long = "switch", value_name = "NAME=STATE", conflicts_with = "gltf", value_parser = parse_switch)]
    pub switches: Vec<String>,
    #[command(flatten)]
    pub settings: SettingsArgs,
}

#[derive(Args, Debug)]
pub struct ProbesArgs {
    /// Scene file (RON); the shipped default scene when omitted.
    pub scene: Option<PathBuf>,
    /// Fit this probe's proxy box to the room around its bake point and print it.
    #[arg(long, value_name = "NAME")]
    pub fit: Option<String>,
    /// With --fit: store the fitted box in the scene file (its comments and layout kept).
    #[arg(long)]
    pub write: bool,
    /// Measure (and fit) with a switchable in a named state, e.g. `--switch
    /// alcove_door=closed` (repeatable): the walls and doors as play shows them then.
    /// Measuring only: a box fitted in another state is not written.
    #[arg(long = "switch", value_name = "NAME=STATE", value_parser = parse_switch, conflicts_with = "write")]
    pub switches: Vec<String>,
}

#[derive(Args, Debug)]
pub struct InspectArgs {
    /// A scene (.ron) or glTF (.gltf, .glb) file.
    pub file: PathBuf,
}

#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Scene file (RON); the shipped default scene when omitted.
    pub scene: Option<PathBuf>,
    /// Frames to time (after the warm-up frames).
    #[arg(long, default_value_t = 100, value_parser = clap::value_parser!(u32).range(1..))]
    pub frames: u32,
    /// Untimed frames first (lavapipe compiles shaders at first draw).
    #[arg(long, default_value_t = 3)]
    pub warmup: u32,
    /// Write the JSON report here (stdout when omitted).
    #[arg(long)]
    pub json: Option<PathBuf>,
    #[arg(long, default_value_t = 1280, value_parser = clap::value_parser!(u32).range(1..=8192))]
    pub width: u32,
    #[arg(long, default_value_t = 720, value_parser = clap::value_parser!(u32).range(1..=8192))]
    pub height: u32,
    /// Camera name (the scene's first camera when omitted).
    #[arg(long)]
    pub camera: Option<String>,
    /// Compare techniques in one run, interleaved, and report ratios of medians:
    /// `shadows` (default scene assets/scenes/bench_shadows.ron), `reflections`
    /// (assets/scenes/bench_reflections.ron), `lc` (assets/scenes/gallery.ron) or
    /// `probes` (assets/scenes/bench_probes.ron).
    #[arg(long, value_enum)]
    pub compare: Option<Compare>,
    /// Frame times while every probe re-bakes in the background (within `bake.budget_ms`
    /// a frame) against frames without a re-bake, round by round.
    #[arg(long, conflicts_with = "compare")]
    pub rebake: bool,
    /// With --rebake: each round switches this switchable to STATE (odd rounds) or back
    /// to its initial state (even rounds), re-baking the probes it changes, instead of
    /// re-baking every probe; e.g. `--switch alcove_door=open`.
    #[arg(long = "switch", value_name = "NAME=STATE", value_parser = parse_switch)]
    pub switch: Option<String>,
    /// Time the bake judgement (`engine::render::probes::key`) instead of frames: judging every
    /// probe's bake at load (both keys) and after a switch (the surface key, what
    /// play's re-baker computes), medians over --rounds; with --switch, of that switch.
    #[arg(long, conflicts_with_all = ["compare", "rebake"])]
    pub judge: bool,
    /// Time relights against full re-bakes instead of frames: per probe at 64, 128 and
    /// 256 texels a face (medians over --rounds), then --frames frames while the sun moves
    /// at the level's speed with relighting on (`bake.relights_per_frame`) and off.
    #[arg(long, conflicts_with_all = ["compare", "rebake", "judge"])]
    pub relight: bool,
    /// Rounds of the interleaved comparison (each config renders --frames per round).
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..))]
    pub rounds: u32,
    #[command(flatten)]
    pub settings: SettingsArgs,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Compare {
    /// shadows.mode = lc | shadowmap | none, static shell x1 / x4 / x16 triangles.
    Shadows,
    /// Probes with and without local correction, and no probes (x1 / x4 triangles).
    Lc,
    /// reflections.mode = lc | lc+planar | planar-all, static scene x1 / x4 / x16.
    Reflections,
    /// The scene's probes as they are (8 in the default scene), and merged into 2 that
    /// cover the same space: per-draw probe selection makes the count nearly free.
    Probes,
    /// The generated levels of 1, 8 and 32 rooms with the camera seeing one room
    /// (culling on), and 32 rooms with culling off: cost against the size of the world.
    World,
    /// The camera view at msaa = 1, 2 and 4 (default scene: Frost Hall).
    Msaa,
    /// The scene drawn at render.scale = 1, 0.75 and 0.5 of the output, scaled up in tone
    /// mapping (default scene: Frost Hall).
    Scale,
}

/// `--help` for `--set`: every key from the settings table.
fn set_help() -> String {
    format!(
        "Override a render setting from the scene (repeatable). Keys:\n{}",
        engine::settings::help()
    )
}

/// `--switch NAME=STATE`: a malformed one is a bad command-line value (exit 2).
fn parse_switch(arg: &str) -> Result<String, String> {
    match arg.split_once('=') {
        Some((name, state)) if !name.is_empty() && !state.is_empty() => Ok(arg.to_string()),
        _ => Err(format!("expected NAME=STATE (e.g. alcove_door=open), got `{arg}`")),
    }
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s.split_once('x').ok_or_else(|| format!("`{s}` is not WIDTHxHEIGHT"))?;
    let parse = |v: &str| v.trim().parse::<u32>().ok().filter(|v| (1..=8192).contains(v));
    match (parse(w), parse(h)) {
        (Some(w), Some(h)) => Ok((w, h)),
        _ => Err(format!("`{s}` is not WIDTHxHEIGHT with sides in 1..=8192")),
    }
}

/// The scene to use: the argument, or the shipped level found from the current folder.
pub fn scene_path(arg: &Option<PathBuf>) -> Result<PathBuf> {
    match arg {
        Some(path) => Ok(path.clone()),
        None => Ok(engine::scene::default_scene_path()?),
    }
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        None => play::run(PlayArgs {
            scene: None,
            camera: None,
            path: None,
            fly: false,
            frames: None,
            screenshot: None,
            hud: false,
            size: (1280, 720),
            settings: SettingsArgs::default(),
        }),
        Some(Command::Play(args)) => play::run(args),
        Some(Command::Render(args)) => headless::render(args),
        Some(Command::Inspect(args)) => inspect::run(args),
        Some(Command::Bench(args)) => headless::bench(args),
        Some(Command::Bake(args)) => headless::bake(args),
        Some(Command::Edit(args)) => editor::run(args),
        Some(Command::Probes(args)) => probes::run(args),
        Some(Command::Compare(args)) => headless::compare(args),
        Some(Command::Check(_)) => unreachable!("handled in main"),
    }
}

/// Rust starts programs with SIGPIPE ignored, so printing to a closed pipe (`game inspect
/// | head -1`) is an error that `println!` turns into a panic. Its default action ends the
/// process quietly instead, as it ends every Unix filter.
fn end_quietly_on_a_closed_pipe() {
    #[cfg(unix)]
    // SAFETY: called first in `main`, before any thread starts; SIG_DFL is a valid action.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

/// Without `XDG_RUNTIME_DIR` (a headless machine, CI) Mesa's Vulkan drivers print "XDG_RUNTIME_DIR
/// is invalid or not set" on every start. Give them a private folder of this user's, as a
/// login session would: made with mode 0700, used only if it is ours and private.
fn provide_a_runtime_dir() {
    #[cfg(unix)]
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        use std::os::unix::fs::{DirBuilderExt, MetadataExt, PermissionsExt};
        // SAFETY: getuid cannot fail and touches no memory of ours.
        let uid = unsafe { libc::getuid() };
        let dir = std::env::temp_dir().join(format!("game-runtime-{uid}"));
        let _ = std::fs::DirBuilder::new().mode(0o700).create(&dir);
        let private = std::fs::symlink_metadata(&dir)
            .is_ok_and(|m| m.is_dir() && m.uid() == uid && m.permissions().mode() & 0o077 == 0);
        if private {
            // First thing in `main`: no other thread reads the environment yet.
            std::env::set_var("XDG_RUNTIME_DIR", &dir);
        }
    }
}

fn main() -> ExitCode {
    end_quietly_on_a_closed_pipe();
    provide_a_runtime_dir();
    log_capture::init();
    let cli = Cli::parse();
    if let Some(Command::Check(args)) = &cli.command {
        return match check::run(args) {
            Ok(true) => ExitCode::SUCCESS,
            Ok(false) => ExitCode::FAILURE,
            Err(e) => failed(&e),
        };
    }
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => failed(&e),
    }
}

/// Prints the error a command ended with and gives its exit code, the one table of them:
/// 0 all passed; 1 a check failed or the command's work failed (a GPU fault, a file that
/// could not be read or written); 2 the input is wrong: the command line (clap's errors
/// too), a file it names that is not there, a checks file, a scene, a glTF file, a
/// setting, a name the scene does not have.
fn failed(error: &anyhow::Error) -> ExitCode {
    eprintln!("error: {error:#}");
    let input = error.chain().any(|cause| {
        cause.is::<app::bad_input::BadInput>()
            || cause.is::<check::format::BadChecksFile>()
            || cause
                .downcast_ref::<engine::EngineError>()
                .is_some_and(engine::EngineError::is_bad_input)
    });
    ExitCode::from(if input { 2 } else { 1 })
}
