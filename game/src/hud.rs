//! The play-mode HUD (egui): frame time and per-pass CPU/GPU times, toggled with F1
//! (hidden at start unless `--hud`).
//! Drawn over the tone-mapped frame on the window surface.

use engine::render::{FrameCpuTimes, GpuPassTimes};
use std::collections::VecDeque;
use winit::window::Window;

pub struct Hud {
    pub visible: bool,
    context: egui::Context,
    state: egui_winit::State,
    renderer: egui_wgpu::Renderer,
    frame_ms: VecDeque<f64>,
    cpu: FrameCpuTimes,
    gpu: Option<GpuPassTimes>,
}

impl Hud {
    pub fn new(window: &Window, device: &wgpu::Device, format: wgpu::TextureFormat) -> Self {
        let context = egui::Context::default();
        let state = egui_winit::State::new(
            context.clone(),
            egui::ViewportId::ROOT,
            window,
            Some(window.scale_factor() as f32),
            None,
            Some(device.limits().max_texture_dimension_2d as usize),
        );
        Hud {
            visible: false,
            context,
            state,
            renderer: egui_wgpu::Renderer::new(device, format, egui_wgpu::RendererOptions::default()),
            frame_ms: VecDeque::new(),
            cpu: FrameCpuTimes::default(),
            gpu: None,
        }
    }

    /// Gives egui the event; true if egui used it (so the camera should not).
    pub fn on_event(&mut self, window: &Window, event: &winit::event::WindowEvent) -> bool {
        self.visible && self.state.on_window_event(window, event).consumed
    }

    pub fn record(&mut self, frame_ms: f64, cpu: FrameCpuTimes, gpu: Option<GpuPassTimes>) {
        self.frame_ms.push_back(frame_ms);
        if self.frame_ms.len() > 120 {
            self.frame_ms.pop_front();
        }
        self.cpu = cpu;
        if gpu.is_some() {
            self.gpu = gpu;
        }
    }

    /// Mean frame time over the last frames.
    pub fn mean_frame_ms(&self) -> f64 {
        self.frame_ms.iter().sum::<f64>() / self.frame_ms.len().max(1) as f64
    }

    /// Draws the HUD into `target` (already holding the frame).
    pub fn draw(
        &mut self,
        window: &Window,
        gpu: &engine::gpu::Gpu,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        size: (u32, u32),
        settings: &engine::settings::RenderSettings,
    ) {
        if !self.visible {
            return;
        }
        let (device, queue) = (&gpu.device, &gpu.queue);
        let input = self.state.take_egui_input(window);
        let mean = self.mean_frame_ms();
        let (cpu, gpu) = (&self.cpu, &self.gpu);
        let mut output = self.context.run_pass(input, |ctx| {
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
                            let g = gpu
                                .as_ref()
                                .and_then(|g| g.iter().find(|(n, _)| n == name))
                                .map(|(_, v)| *v);
                            ui.label(g.map(|v| format!("{v:.2}")).unwrap_or_else(|| "-".into()));
                            ui.end_row();
                        }
                    });
                    let on = |b: bool| if b { "on" } else { "off" };
                    ui.label(format!(
                        "1 LC reflections {} · 2 LC correction {} · 3 LC shadows {} · 4 shadow maps {} · 5 planar {:?} · 6 refraction {}",
                        on(settings.reflections.lc),
                        on(settings.lc.correction),
                        on(settings.shadows.lc),
                        on(settings.shadows.map),
                        settings.reflections.planar,
                        on(settings.lc.refraction)
                    ));
                    ui.label("F1 HUD · F2 GPU timing · WASD/QE fly · RMB look · LMB orbit · wheel dolly · Esc quit");
                });
        });
        self.state
            .handle_platform_output(window, std::mem::take(&mut output.platform_output));
        let mut textures = std::mem::take(&mut output.textures_delta);
        let pixels_per_point = output.pixels_per_point;
        let jobs = self
            .context
            .tessellate(std::mem::take(&mut output.shapes), pixels_per_point);
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [size.0, size.1],
            pixels_per_point,
        };
        for (id, deltas) in &textures.set {
            for delta in deltas {
                self.renderer.update_texture(device, queue, *id, delta);
            }
        }
        let extra = self.renderer.update_buffers(device, queue, encoder, &jobs, &screen);
        if !extra.is_empty() {
            queue.submit(extra);
        }
        {
            let pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("hud"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: target,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Load,
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            self.renderer.render(&mut pass.forget_lifetime(), &jobs, &screen);
        }
        for id in &textures.free {
            self.renderer.free_texture(id);
        }
        // Applied above; epaint asserts that nothing is dropped unapplied.
        textures.clear();
    }
}
