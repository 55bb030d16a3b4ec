//! Painting egui over a frame with egui-wgpu, shared by the native window (through the
//! binary's `app/egui_layer.rs`, which adds winit input) and the web build: one UI
//! pass's output tessellated and drawn over the target (through a non-sRGB view, as
//! egui blends in gamma space). Also lends egui GPU textures (the editor's viewport).

pub struct EguiPainter {
    renderer: egui_wgpu::Renderer,
}

impl EguiPainter {
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Self {
        EguiPainter {
            renderer: egui_wgpu::Renderer::new(device, format, egui_wgpu::RendererOptions::default()),
        }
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

    /// Paints `output` (of a pass of `context`) over `target` (a view of `size` pixels):
    /// over the frame already there, or over `clear`.
    pub fn paint(
        &mut self,
        context: &egui::Context,
        gpu: &engine::gpu::Gpu,
        encoder: &mut wgpu::CommandEncoder,
        (target, size): (&wgpu::TextureView, (u32, u32)),
        clear: Option<wgpu::Color>,
        mut output: egui::FullOutput,
    ) {
        let (device, queue) = (&gpu.device, &gpu.queue);
        let mut textures = std::mem::take(&mut output.textures_delta);
        let pixels_per_point = output.pixels_per_point;
        let jobs = context.tessellate(std::mem::take(&mut output.shapes), pixels_per_point);
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [size.0, size.1],
            pixels_per_point,
        };
        self.set_textures(gpu, &textures);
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
        self.free_textures(&textures);
        // Applied above; epaint asserts that nothing is dropped unapplied.
        textures.clear();
    }

    /// Applies a pass's texture changes without painting it: keeps a second painter (the
    /// web build's read-back target) in step with the frames it does not draw.
    pub fn update_textures(&mut self, gpu: &engine::gpu::Gpu, mut textures: egui::TexturesDelta) {
        self.set_textures(gpu, &textures);
        self.free_textures(&textures);
        textures.clear();
    }

    fn set_textures(&mut self, gpu: &engine::gpu::Gpu, textures: &egui::TexturesDelta) {
        for (id, deltas) in &textures.set {
            for delta in deltas {
                self.renderer.update_texture(&gpu.device, &gpu.queue, *id, delta);
            }
        }
    }

    fn free_textures(&mut self, textures: &egui::TexturesDelta) {
        for id in &textures.free {
            self.renderer.free_texture(id);
        }
    }
}
