//! The camera view's targets: HDR colour and depth of the frame's size and sample
//! count, kept between frames and made anew when either changes, and which sample
//! counts the adapter takes for them. Inputs: the device, the frame's size and samples;
//! output: [`FrameTargets`], which the forward pass draws into (`ForwardTarget`) and
//! tone mapping reads.

use super::forward::{ForwardTarget, DEPTH_FORMAT, HDR_FORMAT};
use super::target::{multisampled_2d, texture_2d};

/// Whether the camera view's targets (HDR colour, depth) can take `samples` samples per
/// pixel on this adapter (WebGPU guarantees 1 and 4).
pub fn supports_samples(gpu: &crate::gpu::Gpu, samples: u32) -> bool {
    [HDR_FORMAT, DEPTH_FORMAT].iter().all(|f| {
        gpu.adapter
            .get_texture_format_features(*f)
            .flags
            .sample_count_supported(samples)
    })
}

/// Colour (HDR) and depth textures of one size and sample count, recreated when either
/// changes. With several samples the pass draws into multisampled colour and depth and
/// resolves the colour into `hdr`, which tone mapping reads; the samples are not kept.
/// (Cloning copies the handles, not the textures.)
#[derive(Clone)]
pub struct FrameTargets {
    pub size: (u32, u32),
    pub samples: u32,
    /// The (resolved) HDR colour.
    pub hdr: wgpu::TextureView,
    /// The multisampled HDR colour, with several samples.
    hdr_samples: Option<wgpu::TextureView>,
    pub depth: wgpu::TextureView,
}

/// The camera view's targets, kept between frames: made anew when a frame asks for
/// another size or sample count.
#[derive(Default)]
pub struct KeptTargets(Option<FrameTargets>);

impl KeptTargets {
    /// The targets of a frame of `size` with `samples` samples.
    pub fn for_frame(&mut self, device: &wgpu::Device, size: (u32, u32), samples: u32) -> &FrameTargets {
        if self
            .0
            .as_ref()
            .is_some_and(|kept| kept.size != size || kept.samples != samples)
        {
            self.0 = None;
        }
        self.0
            .get_or_insert_with(|| FrameTargets::new(device, size, samples, "frame"))
    }
}

impl FrameTargets {
    pub fn new(device: &wgpu::Device, size: (u32, u32), samples: u32, label: &str) -> Self {
        let view = |t: wgpu::Texture| t.create_view(&Default::default());
        let usage = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING;
        let hdr = view(texture_2d(
            device,
            &format!("{label} hdr colour"),
            size,
            HDR_FORMAT,
            usage,
        ));
        let (hdr_samples, depth) = if samples > 1 {
            (
                Some(view(multisampled_2d(
                    device,
                    &format!("{label} hdr samples"),
                    size,
                    HDR_FORMAT,
                    samples,
                ))),
                view(multisampled_2d(
                    device,
                    &format!("{label} depth samples"),
                    size,
                    DEPTH_FORMAT,
                    samples,
                )),
            )
        } else {
            (
                None,
                view(texture_2d(device, &format!("{label} depth"), size, DEPTH_FORMAT, usage)),
            )
        };
        FrameTargets {
            size,
            samples,
            hdr,
            hdr_samples,
            depth,
        }
    }

    /// The HDR target, cleared to `clear`.
    pub fn target(&self, clear: [f32; 4]) -> ForwardTarget<'_> {
        ForwardTarget {
            keep_depth: false,
            viewport: None,
            color: self.hdr_samples.as_ref().unwrap_or(&self.hdr),
            resolve: self.hdr_samples.as_ref().map(|_| &self.hdr),
            depth: &self.depth,
            clear,
            more_colors: &[],
        }
    }
}
