//! WGSL sources, embedded at compile time: the frame's passes and the shared pieces from
//! `shaders/`, the probe passes' from beside their Rust (`render/probes/`, named
//! `probes/NAME.wgsl`). WGSL has no include, so a line `//!include common/NAME.wgsl` is
//! replaced by that file (each file at most once per composed module). [`ENTRY_SHADERS`]
//! lists every shader a pipeline is built from; a CPU-only test validates each composed
//! module with naga.

use crate::error::{EngineError, Result};

/// Every WGSL file of the engine, by name ([`source_path`] says where each lives).
pub const FILES: &[(&str, &str)] = &[
    ("common/frame.wgsl", include_str!("../../shaders/common/frame.wgsl")),
    ("common/brdf.wgsl", include_str!("../../shaders/common/brdf.wgsl")),
    ("common/lights.wgsl", include_str!("../../shaders/common/lights.wgsl")),
    ("common/cube.wgsl", include_str!("../../shaders/common/cube.wgsl")),
    (
        "common/local_correction.wgsl",
        include_str!("../../shaders/common/local_correction.wgsl"),
    ),
    ("common/probes.wgsl", include_str!("../../shaders/common/probes.wgsl")),
    ("common/draw.wgsl", include_str!("../../shaders/common/draw.wgsl")),
    ("common/shadows.wgsl", include_str!("../../shaders/common/shadows.wgsl")),
    ("common/shading.wgsl", include_str!("../../shaders/common/shading.wgsl")),
    ("common/variant.wgsl", include_str!("../../shaders/common/variant.wgsl")),
    (
        "common/environment.wgsl",
        include_str!("../../shaders/common/environment.wgsl"),
    ),
    ("forward.wgsl", include_str!("../../shaders/forward.wgsl")),
    ("tonemap.wgsl", include_str!("../../shaders/tonemap.wgsl")),
    ("probes/prefilter.wgsl", include_str!("render/probes/prefilter.wgsl")),
    ("probes/store.wgsl", include_str!("render/probes/store.wgsl")),
    ("probes/relight.wgsl", include_str!("render/probes/relight.wgsl")),
    ("shadow_map.wgsl", include_str!("../../shaders/shadow_map.wgsl")),
];

/// Shaders that pipelines are built from (the rest are included pieces).
pub const ENTRY_SHADERS: &[&str] = &[
    "forward.wgsl",
    "tonemap.wgsl",
    "probes/prefilter.wgsl",
    "probes/store.wgsl",
    "probes/relight.wgsl",
    "shadow_map.wgsl",
];

/// Where shader `name` lives, relative to the repository root: `probes/` names beside
/// the probe passes, the others under `shaders/`.
pub fn source_path(name: &str) -> String {
    match name.strip_prefix("probes/") {
        Some(file) => format!("engine/src/render/probes/{file}"),
        None => format!("shaders/{name}"),
    }
}

fn file(name: &str) -> Option<&'static str> {
    FILES.iter().find(|(n, _)| *n == name).map(|(_, s)| *s)
}

/// The shader `name` with its includes resolved.
pub fn compose(name: &str) -> Result<String> {
    let mut out = String::new();
    let mut included = Vec::new();
    compose_into(name, &mut out, &mut included)?;
    Ok(out)
}

fn compose_into(name: &str, out: &mut String, included: &mut Vec<String>) -> Result<()> {
    let source = file(name).ok_or_else(|| EngineError::Shader {
        name: name.to_string(),
        message: "no such shader file".into(),
    })?;
    included.push(name.to_string());
    for line in source.lines() {
        if let Some(dep) = line.trim().strip_prefix("//!include ") {
            let dep = dep.trim();
            if !included.iter().any(|i| i == dep) {
                compose_into(dep, out, included).map_err(|e| EngineError::Shader {
                    name: name.to_string(),
                    message: format!("include: {e}"),
                })?;
            }
        } else {
            out.push_str(line);
            out.push('\n');
        }
    }
    Ok(())
}

/// Runs `create` (shader module or pipeline creation for shader `name`) inside a
/// validation error scope, turning a failure into an error that names the shader and
/// `what` was being built, instead of wgpu's default panic handler.
pub fn validated<T>(device: &wgpu::Device, name: &str, what: &str, create: impl FnOnce() -> T) -> Result<T> {
    // The browser answers an error scope on its own event loop, which a blocking wait
    // would never reach: there a failure goes to the device's uncaptured-error handler
    // (logged to the console) instead.
    if cfg!(target_arch = "wasm32") {
        return Ok(create());
    }
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let created = create();
    match pollster::block_on(scope.pop()) {
        Some(e) => Err(EngineError::Shader {
            name: name.to_string(),
            message: format!("{what}: {e}"),
        }),
        None => Ok(created),
    }
}

/// Compiles `name` on the device; a validation failure is an error naming the shader.
pub fn create_module(device: &wgpu::Device, name: &str) -> Result<wgpu::ShaderModule> {
    let source = compose(name)?;
    validated(device, name, "module", || {
        device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(name),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        })
    })
}
