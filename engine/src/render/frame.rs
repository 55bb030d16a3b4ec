//! A frame's values between its steps: what step 1 gathers from the world
//! ([`FrameInputs`], made by `frame_inputs.rs`) and the frame it hands on
//! ([`PreparedFrame`]: those inputs, the camera view's targets and its uniforms'
//! binding), which the later steps of `Renderer::render` consume. Input: step 1's
//! results; output: what each later step takes, and the frame's counts for its timings.

use super::forward::ForwardPass;
use super::frame_targets::FrameTargets;
use super::gpu_scene::{DrawItem, ViewBinding};
use super::planar::pass::FrameMirrors;
use super::planar::{MirrorView, PlanarReflectionPass};
use super::shadow_map::{ShadowMapPass, ShadowWork};
use super::shadow_views::ShadowView;
use super::uniforms::GpuLight;
use super::variant::FrameVariant;
use super::visibility::{DrawCounts, ViewDraws};
use super::{FrameCpuTimes, PlanarViewStats};
use glam::UVec2;

/// What one frame draws, gathered from the world once by `Renderer::extract`.
pub(super) struct FrameInputs {
    /// The draws some view needs, with their uniforms.
    pub(super) draws: Vec<DrawItem>,
    /// Draws no view needed (left out of `draws`).
    pub(super) unneeded: u32,
    /// What the camera's view submits of `draws`.
    pub(super) camera_draws: ViewDraws,
    /// What each shadow map submits of `draws` (in `shadow_views` order).
    pub(super) shadow_draws: Vec<ViewDraws>,
    /// The planar views of the reflectors chosen this frame, with what each submits.
    pub(super) mirrors: Vec<MirrorView>,
    /// The size of a layer of the planar target: the whole view at the largest
    /// reflector scale in the scene.
    pub(super) planar_layer_size: UVec2,
    /// The scene's lights, each with its shadow-map layer if it has one.
    pub(super) lights: Vec<GpuLight>,
    /// The shadow maps to render this frame (none when they are off or nothing casts).
    pub(super) shadow_views: Vec<ShadowView>,
    /// The frame's shader features.
    pub(super) variant: FrameVariant,
}

impl FrameInputs {
    /// What each scene-drawing pass submits and culls, in frame order.
    pub(super) fn draw_counts(&self) -> Vec<(&'static str, DrawCounts)> {
        let mut shadow = DrawCounts::default();
        for d in &self.shadow_draws {
            shadow += d.counts();
        }
        let mut mirror = DrawCounts::default();
        for m in &self.mirrors {
            mirror += m.draws.counts();
        }
        vec![
            (ShadowMapPass::NAME, shadow),
            (PlanarReflectionPass::NAME, mirror),
            (ForwardPass::NAME, self.camera_draws.counts()),
        ]
    }

    /// The planar views rendered, in layer order.
    pub(super) fn planar_view_stats(&self) -> Vec<PlanarViewStats> {
        self.mirrors
            .iter()
            .map(|m| PlanarViewStats {
                reflector: m.reflector,
                layer: m.layer,
                weight: m.weight,
                texels: (m.rect.size.x, m.rect.size.y),
                draws: m.draws.counts(),
            })
            .collect()
    }
}

/// A frame as step 1 leaves it (`Renderer::prepare`): what it draws, the camera view's
/// targets and its uniforms' binding, written. The later steps of `Renderer::render`
/// consume it.
pub(super) struct PreparedFrame {
    pub(super) inputs: FrameInputs,
    /// Of the size the scene is drawn at (`render.scale` of the output's): their `size`.
    pub(super) targets: FrameTargets,
    pub(super) view: ViewBinding,
}

impl PreparedFrame {
    /// What step 3 mirrors: the chosen reflectors' views, in this frame's variant.
    pub(super) fn mirrors(&self) -> FrameMirrors<'_> {
        FrameMirrors {
            views: &self.inputs.mirrors,
            variant: self.inputs.variant,
            layer_size: self.inputs.planar_layer_size,
            view_size: self.targets.size,
        }
    }

    /// Records in `cpu` what the frame drew: each pass's draws, the planar views, the
    /// size, the shadow pass's work and the shader variants the passes used.
    pub(super) fn record_stats(&self, cpu: &mut FrameCpuTimes, shadow: ShadowWork, variants_in_use: usize) {
        cpu.draws = self.inputs.draw_counts();
        cpu.planar_views = self.inputs.planar_view_stats();
        cpu.render_size = self.targets.size;
        cpu.draws_unneeded = self.inputs.unneeded;
        cpu.shadow = shadow;
        cpu.variants_in_use = variants_in_use;
    }
}
