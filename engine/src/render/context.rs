//! What every pass records with, gathered once per frame (or per bake step) so a pass's
//! `record` takes it and its own inputs only: the device and queue, the GPU profiler
//! (none in bakes), the scene's GPU data with the draws and lights of this frame, and
//! the render settings. Output: nothing; a pass reads it.

use super::gpu_scene::{DrawItem, GpuScene};
use super::uniforms::GpuLight;
use crate::settings::RenderSettings;
use wgpu_profiler::{GpuProfiler, GpuProfilerQuery};

#[derive(Clone, Copy)]
pub struct PassContext<'a> {
    pub device: &'a wgpu::Device,
    pub queue: &'a wgpu::Queue,
    /// GPU timestamps per pass, when the frame is profiled.
    pub profiler: Option<&'a GpuProfiler>,
    pub scene: &'a GpuScene,
    pub draws: &'a [DrawItem],
    pub lights: &'a [GpuLight],
    pub settings: &'a RenderSettings,
}

impl PassContext<'_> {
    /// Starts the GPU timestamp query of pass `label`, when profiling.
    pub fn begin_query(&self, label: &str, encoder: &mut wgpu::CommandEncoder) -> Option<GpuProfilerQuery> {
        self.profiler.map(|p| p.begin_pass_query(label, encoder))
    }

    /// Ends a query [`PassContext::begin_query`] started.
    pub fn end_query(&self, encoder: &mut wgpu::CommandEncoder, query: Option<GpuProfilerQuery>) {
        if let (Some(profiler), Some(query)) = (self.profiler, query) {
            profiler.end_query(encoder, query);
        }
    }
}
