//! A window with a GPU surface, shared by `play` and `edit`: creation (an sRGB surface
//! that allows reading back for screenshots where the driver lets it), resizing (a
//! zero size, as when minimised, keeps the old configuration and frames are skipped),
//! and acquiring the next frame (a lost or outdated surface is reconfigured).

use anyhow::{anyhow, Context, Result};
use engine::gpu::Gpu;
use std::sync::Arc;
use winit::application::ApplicationHandler;
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::window::Window;

/// Runs `app` on a new event loop, polling (the frame loop redraws continuously).
pub fn run_event_loop(app: &mut impl ApplicationHandler) -> Result<()> {
    let event_loop = EventLoop::new().context("opening the window system (is DISPLAY set? try xvfb-run)")?;
    event_loop.set_control_flow(ControlFlow::Poll);
    event_loop.run_app(app).context("event loop")
}

pub struct WindowGpu {
    pub window: Arc<Window>,
    pub surface: wgpu::Surface<'static>,
    pub config: wgpu::SurfaceConfiguration,
    pub gpu: Gpu,
}

impl WindowGpu {
    pub fn create(event_loop: &ActiveEventLoop, title: &str, size: (u32, u32)) -> Result<WindowGpu> {
        let window = Arc::new(
            event_loop
                .create_window(
                    Window::default_attributes()
                        .with_title(title)
                        .with_inner_size(winit::dpi::PhysicalSize::new(size.0, size.1)),
                )
                .context("creating the window")?,
        );
        let instance = Gpu::new_instance();
        let surface = instance
            .create_surface(window.clone())
            .context("creating the window surface")?;
        let gpu = Gpu::new(instance, Some(&surface))?;
        let caps = surface.get_capabilities(&gpu.adapter);
        let format = caps
            .formats
            .iter()
            .copied()
            .find(|f| f.is_srgb())
            .or_else(|| caps.formats.first().copied())
            .ok_or_else(|| anyhow!("the surface supports no format on {}", gpu.info.name))?;
        // COPY_SRC lets `--screenshot` read the presented image itself.
        let usage = wgpu::TextureUsages::RENDER_ATTACHMENT | (caps.usages & wgpu::TextureUsages::COPY_SRC);
        let inner = window.inner_size();
        let config = wgpu::SurfaceConfiguration {
            usage,
            format,
            color_space: wgpu::SurfaceColorSpace::Auto,
            width: inner.width.max(1),
            height: inner.height.max(1),
            present_mode: wgpu::PresentMode::AutoVsync,
            desired_maximum_frame_latency: 2,
            alpha_mode: caps.alpha_modes[0],
            // egui blends in gamma space: it draws through a non-sRGB view.
            view_formats: vec![format.remove_srgb_suffix()],
        };
        surface.configure(&gpu.device, &config);
        Ok(WindowGpu {
            window,
            surface,
            config,
            gpu,
        })
    }

    /// The format egui draws through (the surface's, without sRGB encoding).
    pub fn ui_format(&self) -> wgpu::TextureFormat {
        self.config.format.remove_srgb_suffix()
    }

    pub fn extent(&self) -> (u32, u32) {
        (self.config.width, self.config.height)
    }

    /// Follows a window resize; a zero size (minimised) keeps the old configuration.
    pub fn resize(&mut self, size: winit::dpi::PhysicalSize<u32>) {
        if size.width > 0 && size.height > 0 {
            self.config.width = size.width;
            self.config.height = size.height;
            self.surface.configure(&self.gpu.device, &self.config);
        }
    }

    /// The next frame to draw, or None when this frame is to be skipped (minimised,
    /// surface reconfigured after loss, timeout, occluded).
    pub fn acquire(&mut self) -> Result<Option<wgpu::SurfaceTexture>> {
        let size = self.window.inner_size();
        if size.width == 0 || size.height == 0 {
            return Ok(None);
        }
        match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(f) | wgpu::CurrentSurfaceTexture::Suboptimal(f) => Ok(Some(f)),
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                self.surface.configure(&self.gpu.device, &self.config);
                Ok(None)
            }
            wgpu::CurrentSurfaceTexture::Timeout | wgpu::CurrentSurfaceTexture::Occluded => Ok(None),
            other => Err(anyhow!("surface: {other:?}")),
        }
    }

    /// A view of the frame for egui (non-sRGB, see `ui_format`).
    pub fn ui_view(&self, frame: &wgpu::SurfaceTexture) -> wgpu::TextureView {
        frame.texture.create_view(&wgpu::TextureViewDescriptor {
            format: Some(self.ui_format()),
            ..Default::default()
        })
    }

    /// What the frame shows, if the surface allows reading it back.
    pub fn read_frame(&self, frame: &wgpu::SurfaceTexture) -> Result<Option<image::RgbaImage>> {
        if !self.config.usage.contains(wgpu::TextureUsages::COPY_SRC) {
            return Ok(None);
        }
        Ok(Some(engine::render::target::read_texture_rgba8(
            &self.gpu.device,
            &self.gpu.queue,
            &frame.texture,
        )?))
    }
}
