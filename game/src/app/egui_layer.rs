//! egui on a window, shared by the play HUD and the editor: input from winit, one UI
//! pass per frame, and painting the result over the frame (the library's
//! `game::egui_paint`). Also lends egui GPU textures (the editor's viewport).

use game::egui_paint::EguiPainter;
use winit::window::Window;

pub struct EguiLayer {
    pub context: egui::Context,
    state: egui_winit::State,
    painter: EguiPainter,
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
            painter: EguiPainter::new(device, format),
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
        self.painter.register_texture(device, view, replace)
    }

    /// Paints `output` over `target`: over the frame already there, or over `clear`.
    pub fn paint(
        &mut self,
        gpu: &engine::gpu::Gpu,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        size: (u32, u32),
        clear: Option<wgpu::Color>,
        output: egui::FullOutput,
    ) {
        self.painter
            .paint(&self.context, gpu, encoder, (target, size), clear, output);
    }
}
