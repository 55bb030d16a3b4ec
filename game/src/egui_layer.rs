//! egui on a window, shared by the play HUD and the editor: input from winit, one UI
//! pass per frame, and painting the result over the frame (through a non-sRGB view, as
//! egui blends in gamma space). Also lends egui GPU textures (the editor's viewport).

use winit::window::Window;

pub struct EguiLayer {
    pub context: egui::Context,
    state: egui_winit::State,
    renderer: egui_wgpu::Renderer,
}

impl EguiLayer {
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
        EguiLayer {
            context,
            state,
            renderer: egui_wgpu::Renderer::new(device, format, egui_wgpu::RendererOptions::default()),
        }
    }

    /// Gives egui the event; true if egui used it (so the camera should not).
    pub fn on_event(&mut self, window: &Window, event: &winit::event::WindowEvent) -> bool {
        self.state.on_window_event(window, event).consumed
    }

    /// Runs one UI pass over this frame's input (`Context::root_ui` gives the root `Ui`
    /// for panels).
    pub fn run(&mut self, window: &Window, ui: impl FnMut(&egui::Context)) -> egui::FullOutput {
        let input = self.state.take_egui_input(window);
        let mut output = self.context.run_pass(input, ui);
        self.state
            .handle_platform_output(window, std::mem::take(&mut output.platform_output));
        output
    }

    /// A GPU texture egui can show (`egui::Image`), or the id to update for `replace`.
    pub fn register_texture(
        &mut self,
        device: &wgpu::Device,
        view: &wgpu::TextureView,
        replace: Option<egui::TextureId>,
    ) -> egui::TextureId {
        match replace {
            Some(id) => {
                self.renderer
                    .update_egui_texture_from_wgpu_texture(device, view, wgpu::FilterMode::Linear, id);
                id
            }
            None => self
                .renderer
                .register_native_texture(device, view, wgpu::FilterMode::Linear),
        }
    }

    /// Paints `output` over `target`: over the frame already there, or over `clear`.
    pub fn paint(
        &mut self,
        gpu: &engine::gpu::Gpu,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        size: (u32, u32),
        clear: Option<wgpu::Color>,
        mut output: egui::FullOutput,
    ) {
        let (device, queue) = (&gpu.device, &gpu.queue);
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
                label: Some("egui"),
                color_attachments: &[Some(engine::render::target::color_attachment(
                    target,
                    clear.map_or(wgpu::LoadOp::Load, wgpu::LoadOp::Clear),
                ))],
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
