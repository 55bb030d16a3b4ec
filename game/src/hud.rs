//! The play-mode HUD (egui), drawn over the tone-mapped frame, natively and in the
//! browser (the caller runs the egui pass with its platform's input and paints it with
//! `egui_paint.rs`):
//! - always: the game's status (crystals found, time of day, walk/fly) and, once every
//!   crystal is found, the win message;
//! - F1 (or `--hud`): the engine panel, frame time and per-pass CPU/GPU times, and the
//!   technique switches.

use crate::play::controller::Mode;
use crate::play::session::GameStatus;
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
}

impl Hud {
    pub fn record(&mut self, frame_ms: f64, cpu: FrameCpuTimes, gpu: Option<GpuPassTimes>) {
        self.recorded += 1;
        // The first frame builds the pipelines the scene uses: not a frame time.
        if self.recorded > 1 {
            self.frame_ms.push_back(frame_ms);
            if self.frame_ms.len() > 120 {
                self.frame_ms.pop_front();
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
    /// says), the planar views the last frame rendered, the crystals, the clock and the background re-bakes.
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
                    ui.label(match status.mode {
                        Mode::Walk => {
                            "WASD walk · Shift run · Space jump · mouse look (click grabs, Esc lets go) · E door or shutter (near) · F fly"
                        }
                        Mode::Fly => "WASD/QE fly · Shift faster · RMB look · LMB orbit · wheel dolly · F walk",
                    });
                    ui.label("T pause the sun · [ ] time of day · F1 HUD · F2 GPU timing · Esc quit");
                });
    }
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
                let mode = match (status.scripted, status.mode) {
                    (true, _) => "scripted path",
                    (false, Mode::Walk) if status.grabbed => "walking",
                    (false, Mode::Walk) => "walking (click to look around)",
                    (false, Mode::Fly) => "flying",
                };
                ui.label(
                    egui::RichText::new(mode)
                        .size(13.0)
                        .color(egui::Color32::from_gray(200)),
                );
                if let Some(hint) = &status.hint {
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
            hud.record(ms, cpu.clone(), None);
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
            grabbed: false,
            hint: None,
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
