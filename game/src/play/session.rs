//! One play session, for native play (`game play`) and the web build alike: the scene,
//! its camera, the player, the crystal hunt, the scripted path with its switch events,
//! the frame clock, the background re-baker and its figures. Input: key presses by
//! physical code (winit's `KeyCode`; the web maps `KeyboardEvent.code` onto it with
//! [`key_from_code`]), mouse and touch motion through the controller, and each frame's
//! wall-clock time. Output: the camera view to render, the HUD's [`GameStatus`], the
//! game's part of the run report, and the crystals collected. The shells keep only what
//! is theirs: the window or canvas, their event sources, presenting, the HUD's paint.
//!
//! Per frame, in order: [`PlaySession::advance`] (player or path → scrub → due switch
//! events → the engine tick → gameplay), then [`PlaySession::rebake`] within the bake
//! budget, then the shell renders [`PlaySession::view`].

use crate::play::controller::{Mode, EYE_HEIGHT};
use crate::play::gameplay::CrystalHunt;
use crate::play::player::{Player, Reachable};
use anyhow::{anyhow, Result};
use engine::camera_path::{CameraPath, PathEvent};
use engine::components::{DayCycle, Transform};
use engine::gpu::Gpu;
use engine::hecs::Entity;
use engine::render::probes::rebake::Rebaker;
use engine::render::probes::relight_schedule::RelightSchedule;
use engine::render::scale::DynamicScale;
use engine::render::{CameraView, Renderer};
use engine::scene::Scene;
use engine::settings::RenderSettings;
use winit::keyboard::KeyCode;

/// How the player plays, as the shell knows it: what the HUD's hints name.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum InputMode {
    /// Keys and a mouse.
    #[default]
    Keyboard,
    /// A touch screen: the left thumb's stick, a drag to look, the page's buttons.
    Touch,
}

impl InputMode {
    /// The name in the HUD's report.
    pub fn name(self) -> &'static str {
        match self {
            InputMode::Keyboard => "keyboard",
            InputMode::Touch => "touch",
        }
    }
}

/// The touch screen's walking stick as the HUD draws it, in the HUD's points (CSS
/// pixels): its ring's centre and radius, the knob's centre, and whether a thumb holds
/// it (at rest it is drawn faint where a thumb should go).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StickView {
    pub centre: [f32; 2],
    pub knob: [f32; 2],
    pub radius: f32,
    pub held: bool,
}

/// What the shell tells the session about its input, for the HUD.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ShellInput {
    /// The cursor is grabbed for mouse look (or a touch screen looks by dragging).
    pub grabbed: bool,
    pub mode: InputMode,
    /// The touch stick, on a touch screen.
    pub stick: Option<StickView>,
}

/// The session's state as the HUD shows it (`hud.rs`), besides the timings: the game's
/// state and the render settings.
pub struct GameStatus<'a> {
    pub settings: &'a RenderSettings,
    pub hunt: &'a CrystalHunt,
    /// The sun's clock, if the scene has one.
    pub day: Option<DayCycle>,
    pub mode: Mode,
    /// Following a scripted camera path (no player input).
    pub scripted: bool,
    /// The shell's input: grabbed cursor, keyboard or touch, the touch stick.
    pub input: ShellInput,
    /// A switchable within reach (not on a scripted run): what E, or the touch screen's
    /// action button, does to it.
    pub reachable: Option<Reachable>,
    /// The fraction of the output's size the scene is drawn at now (`render.scale`, or
    /// the dynamic mode's).
    pub render_scale: f32,
    /// Background re-bakes finished, and the longest frame while one ran.
    pub rebakes_done: u32,
    pub rebake_frame_ms_max: f64,
}

/// The clock of scripted runs (`--path`, `path=`): every frame advances the world by this
/// much, so runs are reproducible.
pub const PATH_DT: f32 = 1.0 / 30.0;
/// The longest step of a real-time frame: after a stall (a tab in the background, a
/// breakpoint) the world moves on by this much, not by the whole pause.
pub const MAX_DT: f32 = 0.1;
/// In-game hours per second while [ or ] is held.
pub const SCRUB_HOURS_PER_SECOND: f32 = 2.0;

/// The keys play reads, by physical code. The web maps `KeyboardEvent.code` onto these by
/// name (the DOM's codes and winit's `KeyCode` names agree for every one of them).
pub const PLAY_KEYS: &[KeyCode] = &[
    KeyCode::KeyW,
    KeyCode::KeyA,
    KeyCode::KeyS,
    KeyCode::KeyD,
    KeyCode::KeyQ,
    KeyCode::KeyE,
    KeyCode::KeyF,
    KeyCode::KeyT,
    KeyCode::ArrowUp,
    KeyCode::ArrowDown,
    KeyCode::ArrowLeft,
    KeyCode::ArrowRight,
    KeyCode::Space,
    KeyCode::ShiftLeft,
    KeyCode::ShiftRight,
    KeyCode::BracketLeft,
    KeyCode::BracketRight,
    KeyCode::Digit1,
    KeyCode::Digit2,
    KeyCode::Digit3,
    KeyCode::Digit4,
    KeyCode::Digit5,
    KeyCode::Digit6,
    KeyCode::Digit7,
    KeyCode::Digit8,
    KeyCode::Digit9,
    KeyCode::F1,
    KeyCode::F2,
    KeyCode::Escape,
];

/// The play key with the DOM `KeyboardEvent.code` `code` ("KeyW", "Digit3", "F1").
pub fn key_from_code(code: &str) -> Option<KeyCode> {
    PLAY_KEYS.iter().copied().find(|k| format!("{k:?}") == code)
}

/// What a key press asks of the shell (the session did the rest).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShellAction {
    None,
    /// F1: show or hide the HUD's engine panel.
    ToggleHud,
    /// F2: GPU pass timings on or off.
    ToggleProfiling,
    /// Flying now (F): let the cursor go.
    ReleaseCursor,
    /// Esc: let the cursor go if it is held, else quit.
    Escape,
}

pub struct PlaySession {
    pub scene: Scene,
    camera: Entity,
    pub player: Player,
    pub hunt: CrystalHunt,
    path: Option<CameraPath>,
    /// The scripted path's switch events not yet made.
    events: Vec<PathEvent>,
    /// Background re-bakes after a switch; made once the renderer's bakes are current.
    rebaker: Option<Rebaker>,
    /// Relights while the lights change (the day cycle); made with the rebaker.
    relights: Option<RelightSchedule>,
    /// Frames advanced (the scripted clock is `frames * PATH_DT`).
    frames: u64,
    /// -1, 0 or +1 while [ or ] is held.
    scrub: f32,
    /// The longest frame while a re-bake ran.
    rebake_frame_ms_max: f64,
    /// The render scale the frames are drawn at (moved by `render.dynamic`).
    render_scale: DynamicScale,
}

impl PlaySession {
    /// Starts at `camera` (the scene's first when `None`), following the camera path
    /// `path` if named. Walks where there is ground under the start, else (or with `fly`)
    /// flies; the orbit distance is the start's distance to the scene's centre.
    pub fn new(scene: Scene, camera: Option<&str>, path: Option<&str>, fly: bool) -> Result<PlaySession> {
        let camera = find_camera(&scene, camera)?;
        let start = *scene
            .world
            .get::<&Transform>(camera)
            .map_err(|_| anyhow!("the camera has no transform"))?;
        let path = match path {
            Some(name) => Some(scene.camera_path(name)?.clone()),
            None => None,
        };
        let bounds = scene.bounds();
        let orbit = if bounds.is_empty() {
            5.0
        } else {
            (bounds.center() - start.translation).length()
        };
        let mut player = Player::new(&scene.world, &scene.assets, start, orbit);
        let has_ground = crate::play::collision::ground_height(
            player.colliders.boxes.iter(),
            &player.controller.body,
            player.controller.feet(),
        )
        .is_some();
        if has_ground && !fly {
            player.controller.set_mode(Mode::Walk);
        }
        let render_scale = DynamicScale::new(&scene.settings.render);
        Ok(PlaySession {
            hunt: CrystalHunt::new(&scene.world),
            events: path.as_ref().map(|p| p.events.clone()).unwrap_or_default(),
            path,
            player,
            camera,
            scene,
            rebaker: None,
            relights: None,
            frames: 0,
            scrub: 0.0,
            rebake_frame_ms_max: 0.0,
            render_scale,
        })
    }

    /// From now on switches re-bake in the background and light changes relight the
    /// probes; call once `renderer`'s bakes are current.
    pub fn start_rebaker(&mut self, renderer: &mut Renderer) {
        let scene = &self.scene;
        self.rebaker = Some(Rebaker::new(renderer, scene.by_ref()));
        self.relights = Some(RelightSchedule::new(renderer, &scene.world, &scene.settings));
    }

    pub fn scripted(&self) -> bool {
        self.path.is_some()
    }

    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// A key went down (`repeat`: held, auto-repeated) or up. Game keys act here; the
    /// rest move the player. Returns what the shell must do.
    pub fn key(&mut self, code: KeyCode, pressed: bool, repeat: bool) -> ShellAction {
        let first_press = pressed && !repeat;
        match code {
            KeyCode::Escape if pressed => return ShellAction::Escape,
            KeyCode::F1 if first_press => return ShellAction::ToggleHud,
            KeyCode::F2 if first_press => return ShellAction::ToggleProfiling,
            KeyCode::KeyF if first_press => {
                let mode = match self.player.controller.mode {
                    Mode::Walk => Mode::Fly,
                    Mode::Fly => Mode::Walk,
                };
                self.player.controller.set_mode(mode);
                if mode == Mode::Fly {
                    return ShellAction::ReleaseCursor;
                }
            }
            // E switches when walking within reach; flying, it is the controller's "up".
            KeyCode::KeyE if first_press && self.use_switch() => {}
            KeyCode::KeyT if first_press => {
                for day in self.scene.world.query_mut::<&mut DayCycle>() {
                    day.paused = !day.paused;
                }
            }
            KeyCode::BracketLeft | KeyCode::BracketRight => {
                let dir = if code == KeyCode::BracketLeft { -1.0 } else { 1.0 };
                if pressed {
                    self.scrub = dir;
                } else if self.scrub == dir {
                    self.scrub = 0.0;
                }
            }
            code if first_press && digit(code).is_some() => {
                // The HUD's rows, numbered from 1 (engine::settings::SETTINGS).
                self.scene.settings.toggle_hud_setting(digit(code).unwrap_or(0));
            }
            code => self.player.controller.key(code, pressed),
        }
        ShellAction::None
    }

    /// E, or the touch screen's action button: switches the switchable within reach, when
    /// walking on one's own (a scripted run does not take it). Returns whether it did.
    pub fn use_switch(&mut self) -> bool {
        if self.scripted()
            || self.player.controller.mode != Mode::Walk
            || self.player.switch_in_reach(&self.scene.world).is_none()
        {
            return false;
        }
        let (world, assets) = (&mut self.scene.world, &self.scene.assets);
        self.player.switch_nearest(world, assets, self.rebaker.as_mut());
        true
    }

    /// The settings a frame is drawn with: the scene's, at the render scale in use.
    pub fn render_settings(&self) -> RenderSettings {
        let mut settings = self.scene.settings;
        settings.render.scale = self.render_scale.scale();
        settings
    }

    /// Focus lost: nothing stays held.
    pub fn release_all(&mut self) {
        self.player.controller.release_all();
        self.scrub = 0.0;
    }

    /// One frame of the world, `wall_dt` seconds after the last (scripted runs step by
    /// [`PATH_DT`] whatever the wall clock says). Returns the crystals collected.
    pub fn advance(&mut self, wall_dt: f32) -> Vec<String> {
        // The frame just shown took `wall_dt` at the scale in use: the dynamic mode's
        // measure (the first frames, with their pipeline builds, are one window's
        // outliers, which the median leaves out).
        if self.frames > 0 {
            self.render_scale.update(wall_dt * 1e3, &self.scene.settings.render);
        }
        let dt = if self.scripted() {
            PATH_DT
        } else {
            wall_dt.clamp(0.0, MAX_DT)
        };
        let time = self.frames as f32 * PATH_DT;
        let (world, assets) = (&mut self.scene.world, &self.scene.assets);
        let camera = self.player.step(world, assets, self.path.as_ref(), time, dt);
        if let Ok(mut t) = world.get::<&mut Transform>(self.camera) {
            *t = camera;
        }
        if self.scrub != 0.0 {
            engine::systems::scrub_day(world, self.scrub * SCRUB_HOURS_PER_SECOND * dt);
        }
        self.player
            .make_due_switches(world, assets, self.rebaker.as_mut(), &mut self.events, time);
        engine::systems::tick(world, dt);
        let feet = camera.translation - engine::glam::Vec3::Y * EYE_HEIGHT;
        self.frames += 1;
        self.hunt.update(world, feet, self.player.controller.body.height, dt)
    }

    /// Spends this frame's bake budget on re-bakes that switches made due, and keeps the
    /// longest frame (`wall_dt`) that one ran in; then relights the probes the lights'
    /// changes left out of date, within `bake.relights_per_frame`.
    pub fn rebake(&mut self, renderer: &mut Renderer, gpu: &Gpu, wall_dt: f32) -> Result<()> {
        let camera = self.camera_transform().translation;
        let Some(rebaker) = self.rebaker.as_mut() else {
            return Ok(());
        };
        let scene = self.scene.by_ref();
        if rebaker.busy(renderer, scene) {
            self.rebake_frame_ms_max = self.rebake_frame_ms_max.max(wall_dt as f64 * 1e3);
        }
        rebaker.run(renderer, gpu, scene, scene.settings.bake.budget_ms)?;
        if let Some(relights) = self.relights.as_mut() {
            relights.run(renderer, gpu, scene, camera)?;
        }
        Ok(())
    }

    /// The camera's view at `aspect` (width / height).
    pub fn view(&self, aspect: f32) -> Result<CameraView> {
        CameraView::of_entity(&self.scene.world, self.camera, aspect).ok_or_else(|| anyhow!("the camera was lost"))
    }

    /// The camera's transform now.
    pub fn camera_transform(&self) -> Transform {
        self.scene
            .world
            .get::<&Transform>(self.camera)
            .map(|t| *t)
            .unwrap_or_default()
    }

    /// What the HUD shows, with the shell's `input` (whether it holds the cursor, so
    /// the HUD does not say "click to look around"; keys or touch, so its hints name
    /// the right ones). The switch in reach is the player's only: a scripted run does
    /// not take E.
    pub fn status(&self, input: ShellInput) -> GameStatus<'_> {
        GameStatus {
            settings: &self.scene.settings,
            hunt: &self.hunt,
            day: self.scene.world.query::<&DayCycle>().iter().next().copied(),
            mode: self.player.controller.mode,
            scripted: self.scripted(),
            input,
            reachable: match self.scripted() {
                true => None,
                false => self.player.switch_in_reach(&self.scene.world),
            },
            render_scale: self.render_scale.scale(),
            rebakes_done: self.rebaker.as_ref().map_or(0, |r| r.rebakes_done),
            rebake_frame_ms_max: self.rebake_frame_ms_max,
        }
    }
}

/// The camera entity named `camera` (or the first camera), or an error naming the scene
/// and the cameras it has.
/// Both are errors in the scene or the command line (`EngineError::Scene`, exit 2).
pub fn find_camera(scene: &Scene, camera: Option<&str>) -> Result<Entity> {
    scene.camera(camera).ok_or_else(|| {
        let message = match camera {
            Some(name) => format!(
                "no camera named `{name}` (cameras: {})",
                scene.camera_names().join(", ")
            ),
            None => "the scene has no camera".to_string(),
        };
        anyhow::Error::new(engine::EngineError::Scene {
            path: scene.path.clone(),
            message,
        })
    })
}

/// The number keys 1 to 9, as numbers.
fn digit(code: KeyCode) -> Option<usize> {
    use KeyCode::*;
    [Digit1, Digit2, Digit3, Digit4, Digit5, Digit6, Digit7, Digit8, Digit9]
        .iter()
        .position(|&d| d == code)
        .map(|i| i + 1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use engine::components::Switchable;

    fn frost_hall() -> Scene {
        Scene::load(&engine::scene::default_scene_path().unwrap()).unwrap()
    }

    /// A shell that holds the cursor (keys and mouse).
    const GRABBED: ShellInput = ShellInput {
        grabbed: true,
        mode: InputMode::Keyboard,
        stick: None,
    };

    /// Everything a frame of play decides, to compare two sessions by.
    fn state(s: &PlaySession) -> String {
        let t = s.camera_transform();
        let switches: Vec<usize> = s
            .scene
            .world
            .query::<&Switchable>()
            .iter()
            .map(|sw| sw.current)
            .collect();
        let status = s.status(GRABBED);
        format!(
            "frame {} camera {:?} {:?} mode {:?} crystals {} hour {:?} switches {switches:?} hint {:?} settings {:?}",
            s.frames(),
            t.translation,
            t.rotation,
            s.player.controller.mode,
            s.hunt.collected.len(),
            status.day.map(|d| d.hour),
            status.reachable.map(|r| r.hint()),
            s.scene.settings,
        )
    }

    /// A minute of input at the player's desk: walking, running, turning, a stall, flying
    /// up and back, pausing and scrubbing the sun, a HUD setting, E. Each event is
    /// (frame, DOM `KeyboardEvent.code`, pressed).
    const SCRIPT: &[(u64, &str, bool)] = &[
        (2, "KeyW", true),
        (30, "ShiftLeft", true),
        (50, "ShiftLeft", false),
        (60, "KeyD", true),
        (75, "KeyW", false),
        (80, "KeyD", false),
        (90, "KeyF", true),
        (90, "KeyF", false),
        (92, "KeyE", true),
        (110, "KeyE", false),
        (115, "KeyF", true),
        (115, "KeyF", false),
        (120, "KeyT", true),
        (120, "KeyT", false),
        (125, "BracketRight", true),
        (145, "BracketRight", false),
        (150, "Digit1", true),
        (150, "Digit1", false),
        (155, "KeyS", true),
        (170, "KeyS", false),
        (175, "KeyE", true),
        (175, "KeyE", false),
        (180, "Space", true),
        (182, "Space", false),
    ];

    /// Runs the script through `to_key` (how a shell turns its key events into codes)
    /// and returns each frame's state.
    fn play(to_key: &dyn Fn(&str) -> Option<KeyCode>) -> Vec<String> {
        let mut s = PlaySession::new(frost_hall(), None, None, false).unwrap();
        let mut out = Vec::new();
        for frame in 0..200u64 {
            for (_, code, pressed) in SCRIPT.iter().filter(|(f, _, _)| *f == frame) {
                if let Some(key) = to_key(code) {
                    s.key(key, *pressed, false);
                }
            }
            if frame == 40 {
                s.player.controller.mouse_look = true;
                s.player.controller.mouse_motion(engine::glam::Vec2::new(120.0, -30.0));
            }
            // A real-time clock, with a stall at frame 100 (clamped to MAX_DT).
            let wall_dt = if frame == 100 {
                0.7
            } else {
                1.0 / 60.0 + (frame % 3) as f32 * 0.002
            };
            s.advance(wall_dt);
            out.push(state(&s));
        }
        out
    }

    /// Native play gets winit's `KeyCode`s; the web maps `KeyboardEvent.code` onto them.
    /// Fed the same input, the two shells' sessions agree frame for frame.
    #[test]
    fn native_and_web_input_drive_the_same_session_frame_for_frame() {
        let native = |code: &str| -> Option<KeyCode> {
            Some(match code {
                "KeyW" => KeyCode::KeyW,
                "KeyD" => KeyCode::KeyD,
                "KeyS" => KeyCode::KeyS,
                "KeyE" => KeyCode::KeyE,
                "KeyF" => KeyCode::KeyF,
                "KeyT" => KeyCode::KeyT,
                "ShiftLeft" => KeyCode::ShiftLeft,
                "BracketRight" => KeyCode::BracketRight,
                "Digit1" => KeyCode::Digit1,
                "Space" => KeyCode::Space,
                _ => return None,
            })
        };
        let a = play(&native);
        let b = play(&key_from_code);
        for (frame, (a, b)) in a.iter().zip(&b).enumerate() {
            assert_eq!(a, b, "frame {frame}");
        }
        // The run went somewhere: walked, flew, scrubbed the sun, toggled a setting.
        assert_ne!(a[1], a[199]);
        assert!(
            a[100].contains("mode Fly") && a[199].contains("mode Walk"),
            "{}\n{}",
            a[100],
            a[199]
        );
        // A web mapping that missed a key (F) would fly in one and walk in the other.
        let without_f = |code: &str| key_from_code(code).filter(|k| *k != KeyCode::KeyF);
        let c = play(&without_f);
        assert!(
            a.iter().zip(&c).any(|(a, c)| a != c),
            "the comparison must see a missing key"
        );
    }

    /// Every key play reads has its DOM code, which maps back to it; others map to none.
    #[test]
    fn every_play_key_maps_from_its_dom_code() {
        for key in PLAY_KEYS {
            assert_eq!(key_from_code(&format!("{key:?}")), Some(*key));
        }
        assert_eq!(key_from_code("KeyW"), Some(KeyCode::KeyW));
        assert_eq!(key_from_code("F1"), Some(KeyCode::F1));
        assert_eq!(key_from_code("KeyZ"), None);
        assert_eq!(key_from_code(""), None);
    }

    /// A scripted run steps by PATH_DT whatever the wall clock says, so it is the same
    /// run on a slow software renderer, a fast GPU and in a browser.
    #[test]
    fn a_scripted_run_follows_its_path_on_the_fixed_clock() {
        let scene = frost_hall();
        let path = scene.camera_path("tour").unwrap().clone();
        let mut s = PlaySession::new(scene, None, Some("tour"), false).unwrap();
        for frame in 0..90u64 {
            s.advance(if frame % 2 == 0 { 0.001 } else { 0.4 });
            let expected = path.sample(frame as f32 * PATH_DT);
            assert!(
                (s.camera_transform().translation - expected.translation).length() < 1e-5,
                "frame {frame}"
            );
            assert!(s.status(GRABBED).reachable.is_none(), "no E hint on a scripted run");
        }
        // E does nothing on a scripted run.
        let before = state(&s);
        assert_eq!(s.key(KeyCode::KeyE, true, false), ShellAction::None);
        assert_eq!(state(&s), before);
    }
}
