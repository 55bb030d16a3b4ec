//! The play-mode HUD (egui), drawn over the tone-mapped frame, natively and in the
//! browser (the caller runs the egui pass with its platform's input and paints it with
//! `egui_paint.rs`):
//! - always: the game's status (crystals found, time of day, walk/fly, what a switch
//!   within reach does) in words for the input in use (keys, or touch gestures and
//!   buttons), the touch screen's walking stick, and, once every crystal is found, the
//!   win message;
//! - F1 (or `--hud`): the engine panel, frame time and per-pass CPU/GPU times, and the
//!   technique switches.

use crate::play::controller::Mode;
use crate::play::session::{GameStatus, InputMode, StickView};
use engine::render::{FrameCpuTimes, GpuPassTimes};
use engine::settings::RenderSettings;
use std::collections::VecDeque;

/// "10:30".
fn clock(hour: f32) -> String {
    let minutes = (hour.rem_euclid(24.0) * 60.0).round() as u32 % (24 * 60);
    format!("{:02}:{:02}", minutes / 60, minutes % 60)
}

#[derive(Default)]
pub struct Hud {
    /// The engine panel is shown (the game's corner always is).
    pub visible: bool,
    /// Frames recorded so far (the first one's time is not kept).
    recorded: u64,
    frame_ms: VecDeque<f64>,
    cpu: FrameCpuTimes,
    gpu: Option<GpuPassTimes>,
    /// The render scale of the last frames, oldest first (as many as `frame_ms`).
    scales: VecDeque<f32>,
}

impl Hud {
    /// Keeps a frame's figures: its time, its passes' CPU (and GPU) times, and the
    /// render scale it was drawn at.
    pub fn record(&mut self, frame_ms: f64, cpu: FrameCpuTimes, gpu: Option<GpuPassTimes>, scale: f32) {
        self.recorded += 1;
        // The first frame builds the pipelines the scene uses: not a frame time.
        if self.recorded > 1 {
            self.frame_ms.push_back(frame_ms);
            self.scales.push_back(scale);
            if self.frame_ms.len() > 120 {
                self.frame_ms.pop_front();
                self.scales.pop_front();
            }
        }
        self.cpu = cpu;
        if gpu.is_some() {
            self.gpu = gpu;
        }
    }

    /// The last frame's CPU time per pass (ms).
    pub fn cpu_passes(&self) -> &[(&'static str, f64)] {
        &self.cpu.passes
    }

    /// Mean frame time over the last frames.
    pub fn mean_frame_ms(&self) -> f64 {
        self.frame_ms.iter().sum::<f64>() / self.frame_ms.len().max(1) as f64
    }

    /// What the HUD shows, as one JSON object, the same natively (the `hud:` line when
    /// `--frames` ends a run) and in the browser (`window.lcReport`, which adds what only
    /// a page knows), so tests check the same numbers: frames drawn, frame time mean and
    /// median over the last 120 frames (the first left out), the last frame's CPU pass
    /// times, the last GPU pass times (`null` unless profiling is on, which `profiling`
    /// says), the planar views the last frame rendered, the render scale (the last
    /// frame's, its size, and each of the last frames'), the input mode and the
    /// game lines the HUD shows for it, the touch stick and the action button, the crystals, the clock and the background re-bakes.
    pub fn report(&self, frames: u64, status: &GameStatus) -> serde_json::Value {
        let mut sorted: Vec<f64> = self.frame_ms.iter().copied().collect();
        sorted.sort_by(f64::total_cmp);
        let median = sorted.get(sorted.len() / 2).copied().unwrap_or(0.0);
        let cpu: serde_json::Map<String, serde_json::Value> = self
            .cpu
            .passes
            .iter()
            .map(|(n, ms)| (n.to_string(), (*ms).into()))
            .collect();
        // GPU times exist only with profiling on (timestamp queries cost a little):
        // `null` then, with `profiling` saying why, rather than an empty object.
        let gpu: Option<serde_json::Map<String, serde_json::Value>> = self
            .gpu
            .as_ref()
            .filter(|times| !times.is_empty())
            .map(|times| times.iter().map(|(n, ms)| (n.clone(), (*ms).into())).collect());
        serde_json::json!({
            "frames": frames,
            "frame_ms_mean": self.mean_frame_ms(),
            "frame_ms_median": median,
            "cpu_ms": cpu,
            "gpu_ms": gpu,
            "planar_views": self.cpu.planar_views.len(),
            "render_scale": status.render_scale,
            "render_dynamic": status.settings.render.dynamic,
            "render_size": [self.cpu.render_size.0, self.cpu.render_size.1],
            "render_scales": self.scales.iter().collect::<Vec<_>>(),
            "input": status.input.mode.name(),
            "hud_lines": [mode_line(status), hint_line(status)],
            "stick": status.input.stick.map(|s| serde_json::json!({
                "centre": s.centre, "knob": s.knob, "radius": s.radius, "held": s.held,
            })),
            "action": action_label(status),
            "profiling": status.settings.profiling,
            "crystals": { "collected": status.hunt.collected.len(), "total": status.hunt.total },
            "won": status.hunt.won(),
            "hour": status.day.map(|d| d.hour),
            "rebakes_done": status.rebakes_done,
            "rebake_frame_ms_max": status.rebake_frame_ms_max,
            "mode": if status.scripted { "scripted".to_string() } else { format!("{:?}", status.mode).to_lowercase() },
        })
    }

    /// Builds the HUD in an egui pass: the game's corner, and the engine panel when
    /// visible.
    pub fn ui(&self, ctx: &egui::Context, status: &GameStatus) {
        let settings = status.settings;
        let mean = self.mean_frame_ms();
        let (cpu, gpu_times) = (&self.cpu, &self.gpu);
        game_overlay(ctx, status);
        if let Some(stick) = status.input.stick {
            draw_stick(ctx, &stick);
        }
        if !self.visible {
            return;
        }
        egui::Window::new("Engine")
                .default_pos([12.0, 12.0])
                .resizable(false)
                .show(ctx, |ui| {
                    ui.label(format!("frame {mean:.1} ms ({:.0} fps)", 1000.0 / mean.max(1e-3)));
                    egui::Grid::new("passes").striped(true).show(ui, |ui| {
                        ui.label("pass");
                        ui.label("CPU ms");
                        ui.label("GPU ms");
                        ui.end_row();
                        for (name, ms) in &cpu.passes {
                            ui.label(*name);
                            ui.label(format!("{ms:.2}"));
                            let g = gpu_times
                                .as_ref()
                                .and_then(|g| g.iter().find(|(n, _)| n == name))
                                .map(|(_, v)| *v);
                            ui.label(g.map(|v| format!("{v:.2}")).unwrap_or_else(|| "-".into()));
                            ui.end_row();
                        }
                    });
                    let mode = if settings.render.dynamic {
                        format!(", dynamic {:.2}-{:.2} for {:.1} ms", settings.render.min_scale.min(settings.render.scale), settings.render.scale, settings.render.target_ms)
                    } else {
                        String::new()
                    };
                    ui.label(format!(
                        "render scale {:.2} ({}x{}{mode})",
                        status.render_scale, cpu.render_size.0, cpu.render_size.1
                    ));
                    if !cpu.planar_views.is_empty() {
                        let texels: Vec<String> =
                            cpu.planar_views.iter().map(|v| format!("{}x{}", v.texels.0, v.texels.1)).collect();
                        ui.label(format!(
                            "planar views {} of {} ({})",
                            cpu.planar_views.len(),
                            settings.reflections.planar_views,
                            texels.join(", ")
                        ));
                    }
                    // Number keys switch these rows (engine::settings::SETTINGS).
                    let rows: Vec<String> = RenderSettings::hud_settings()
                        .enumerate()
                        .map(|(i, s)| format!("{} {} {}", i + 1, s.label, s.value(settings)))
                        .collect();
                    ui.label(rows.join(" · "));
                    match status.input.mode {
                        // A touch screen has no keys: the gestures and the page's buttons.
                        InputMode::Touch => {
                            ui.label(
                                "left thumb walks · drag on the right looks · Jump jumps · the button by a door or shutter switches it",
                            );
                        }
                        InputMode::Keyboard => {
                            ui.label(match status.mode {
                                Mode::Walk => {
                                    "WASD walk · Shift run · Space jump · mouse look (click grabs, Esc lets go) · E door or shutter (near) · F fly"
                                }
                                Mode::Fly => "WASD/QE fly · Shift faster · RMB look · LMB orbit · wheel dolly · F walk",
                            });
                            ui.label("T pause the sun · [ ] time of day · F1 HUD · F2 GPU timing · Esc quit");
                        }
                    }
                });
    }
}

/// The HUD's line for how the player moves, in words for the input in use: gestures on
/// a touch screen, never a click or a key.
fn mode_line(status: &GameStatus) -> &'static str {
    match (status.scripted, status.input.mode, status.mode) {
        (true, ..) => "scripted path",
        (false, InputMode::Touch, Mode::Walk) => "walking: left thumb walks, drag to look",
        (false, InputMode::Touch, Mode::Fly) => "flying: left thumb moves, drag to look",
        (false, InputMode::Keyboard, Mode::Walk) if status.input.grabbed => "walking",
        (false, InputMode::Keyboard, Mode::Walk) => "walking (click to look around)",
        (false, InputMode::Keyboard, Mode::Fly) => "flying",
    }
}

/// The HUD's line for the switch within reach: what E does, or on a touch screen, the
/// button to tap.
fn hint_line(status: &GameStatus) -> Option<String> {
    let reachable = status.reachable.as_ref()?;
    Some(match status.input.mode {
        InputMode::Keyboard => reachable.hint(),
        InputMode::Touch => format!("tap \"{}\"", reachable.action()),
    })
}

/// The touch screen's action button's label: what it does to the switch within reach
/// (none: the button is hidden).
pub fn action_label(status: &GameStatus) -> Option<String> {
    match status.input.mode {
        InputMode::Touch => status.reachable.as_ref().map(|r| r.action()),
        InputMode::Keyboard => None,
    }
}

/// The walking stick: a ring where the thumb went down (at rest, where it should go)
/// and a knob that follows the thumb; faint at rest, so a new player sees where to put
/// the thumb without it hiding the view.
fn draw_stick(ctx: &egui::Context, stick: &StickView) {
    let painter = ctx.layer_painter(egui::LayerId::new(egui::Order::Background, egui::Id::unique("stick")));
    let alpha = if stick.held { 170 } else { 70 };
    let colour = egui::Color32::from_rgba_unmultiplied(190, 235, 255, alpha);
    let centre = egui::pos2(stick.centre[0], stick.centre[1]);
    painter.circle_stroke(centre, stick.radius, egui::Stroke::new(3.0, colour));
    painter.circle_filled(
        egui::pos2(stick.knob[0], stick.knob[1]),
        stick.radius * 0.42,
        egui::Color32::from_rgba_unmultiplied(190, 235, 255, alpha / 2 + 20),
    );
}

/// The game's own corner of the screen: crystals, clock, mode; the win message.
fn game_overlay(ctx: &egui::Context, status: &GameStatus) {
    let frame = egui::Frame::new()
        .fill(egui::Color32::from_black_alpha(150))
        .corner_radius(6)
        .inner_margin(egui::Margin::symmetric(12, 8));
    egui::Area::new(egui::Id::unique("game_status"))
        .anchor(egui::Align2::RIGHT_TOP, [-12.0, 12.0])
        .interactable(false)
        .show(ctx, |ui| {
            frame.show(ui, |ui| {
                if status.hunt.active() {
                    ui.label(
                        egui::RichText::new(status.hunt.progress())
                            .size(22.0)
                            .strong()
                            .color(egui::Color32::from_rgb(120, 230, 255)),
                    );
                }
                if let Some(day) = status.day {
                    let paused = if day.paused { " (paused)" } else { "" };
                    ui.label(
                        egui::RichText::new(format!("Sun {}{paused}", clock(day.hour)))
                            .size(15.0)
                            .color(egui::Color32::from_rgb(255, 225, 170)),
                    );
                }
                ui.label(
                    egui::RichText::new(mode_line(status))
                        .size(13.0)
                        .color(egui::Color32::from_gray(200)),
                );
                if let Some(hint) = hint_line(status) {
                    ui.label(
                        egui::RichText::new(hint)
                            .size(15.0)
                            .strong()
                            .color(egui::Color32::from_rgb(255, 240, 160)),
                    );
                }
            });
        });
    if let Some(message) = status.hunt.win_message() {
        egui::Area::new(egui::Id::unique("win"))
            .anchor(egui::Align2::CENTER_CENTER, [0.0, -40.0])
            .interactable(false)
            .show(ctx, |ui| {
                frame.show(ui, |ui| {
                    ui.label(
                        egui::RichText::new(message)
                            .size(30.0)
                            .strong()
                            .color(egui::Color32::from_rgb(255, 240, 160)),
                    );
                });
            });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The one report both shells publish: the first frame (pipeline builds) is not a
    /// frame time, and the last frame's CPU pass times are under `cpu_ms`.
    #[test]
    fn the_report_leaves_the_first_frame_out_and_names_the_passes() {
        let mut hud = Hud::default();
        let cpu = FrameCpuTimes {
            passes: vec![("forward", 0.5), ("tonemap", 0.1)],
            ..Default::default()
        };
        for ms in [900.0, 10.0, 20.0, 30.0] {
            hud.record(ms, cpu.clone(), None, 1.0);
        }
        let world = engine::hecs::World::new();
        let hunt = crate::play::gameplay::CrystalHunt::new(&world);
        let settings = RenderSettings::default();
        let status = GameStatus {
            settings: &settings,
            hunt: &hunt,
            day: None,
            mode: Mode::Walk,
            scripted: true,
            input: Default::default(),
            reachable: None,
            render_scale: 1.0,
            rebakes_done: 2,
            rebake_frame_ms_max: 12.5,
        };
        let report = hud.report(4, &status);
        assert_eq!(report["frames"], 4);
        assert_eq!(report["frame_ms_mean"], 20.0, "{report}");
        assert_eq!(report["frame_ms_median"], 20.0, "{report}");
        assert_eq!(report["cpu_ms"]["forward"], 0.5, "{report}");
        assert!(report["gpu_ms"].is_null() && report["profiling"] == false, "{report}");
        assert_eq!(report["rebakes_done"], 2);
        assert_eq!(report["mode"], "scripted");
    }

    #[test]
    fn clock_formats_hours_and_minutes() {
        assert_eq!(super::clock(10.5), "10:30");
        assert_eq!(super::clock(6.0), "06:00");
        assert_eq!(super::clock(17.999), "18:00");
    }
}
