//! The GPU context: one instance, adapter, device and queue, created either headless
//! (tests, `render`, `bench`) or compatible with a window surface (`play`).

use crate::error::{EngineError, Result};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

const MAX_LOGGED_ERRORS: usize = 8;

pub struct Gpu {
    pub instance: wgpu::Instance,
    pub adapter: wgpu::Adapter,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
    /// The device can write timestamps around passes (per-pass GPU timing).
    pub has_timestamps: bool,
    /// Set by wgpu's device-lost callback: why the device was lost.
    lost: Arc<Mutex<Option<String>>>,
}

impl Gpu {
    /// An instance on the primary backends (Vulkan/Metal/DX12; `WGPU_BACKEND` overrides).
    /// GL is left out by default: wgpu's GL backend lacks the cube-map features the
    /// local-cubemap passes need.
    /// On the web the instance is the browser's WebGPU.
    pub fn new_instance() -> wgpu::Instance {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
        desc.backends = if cfg!(target_arch = "wasm32") {
            wgpu::Backends::BROWSER_WEBGPU
        } else {
            wgpu::Backends::PRIMARY
        };
        wgpu::Instance::new(desc.with_env())
    }

    /// A device with no surface, for offscreen rendering.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn headless() -> Result<Gpu> {
        Self::new(Self::new_instance(), None)
    }

    /// A device on `instance`, able to present to `surface` when one is given.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn new(instance: wgpu::Instance, surface: Option<&wgpu::Surface<'_>>) -> Result<Gpu> {
        pollster::block_on(Self::new_async(instance, surface))
    }

    /// [`Gpu::new`] for callers that cannot block (the web, where the browser answers
    /// adapter and device requests on its own event loop).
    pub async fn new_async(instance: wgpu::Instance, surface: Option<&wgpu::Surface<'_>>) -> Result<Gpu> {
        let adapter = instance
            .request_adapter(&wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::HighPerformance,
                force_fallback_adapter: false,
                compatible_surface: surface,
                apply_limit_buckets: false,
            })
            .await
            .map_err(|e| EngineError::NoAdapter(e.to_string()))?;
        let info = adapter.get_info();
        let available = adapter.features();
        // Timestamps for per-pass GPU times; BC compression so `bake.format` (`auto`,
        // `bc6h`) can store probes as BC6H where the adapter samples it.
        let wanted = wgpu::Features::TIMESTAMP_QUERY
            | wgpu::Features::TIMESTAMP_QUERY_INSIDE_ENCODERS
            | wgpu::Features::TEXTURE_COMPRESSION_BC;
        let required_features = available & wanted;
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("engine device"),
                required_features,
                required_limits: wgpu::Limits::default().using_resolution(adapter.limits()),
                experimental_features: wgpu::ExperimentalFeatures::disabled(),
                memory_hints: wgpu::MemoryHints::Performance,
                trace: wgpu::Trace::Off,
            })
            .await
            .map_err(|e| EngineError::Device(e.to_string()))?;
        // A validation error outside an error scope is a bug; log it loudly instead of
        // letting wgpu's default handler abort the process. A per-frame error would flood
        // the log, so only the first few are printed.
        let seen = AtomicUsize::new(0);
        device.on_uncaptured_error(Arc::new(move |e| match seen.fetch_add(1, Ordering::Relaxed) {
            n if n < MAX_LOGGED_ERRORS => log::error!("uncaptured wgpu error: {e}"),
            MAX_LOGGED_ERRORS => log::error!("further uncaptured wgpu errors are not logged"),
            _ => {}
        }));
        // A lost device (driver reset, GPU removed, or destroyed) makes every later call
        // a no-op or an error; remember why, so the frame loop can stop with a message.
        let lost = Arc::new(Mutex::new(None));
        let lost_in_callback = lost.clone();
        device.set_device_lost_callback(move |reason, message| {
            log::error!("GPU device lost: {reason:?}: {message}");
            if let Ok(mut slot) = lost_in_callback.lock() {
                *slot = Some(format!("{reason:?}: {message}"));
            }
        });
        log::info!("adapter: {} ({:?}, {:?})", info.name, info.backend, info.device_type);
        Ok(Gpu {
            instance,
            adapter,
            device,
            queue,
            info,
            has_timestamps: required_features.contains(wgpu::Features::TIMESTAMP_QUERY),
            lost,
        })
    }

    /// An error if the device has been lost (checked at the start of every frame and
    /// bake, so the caller stops with a clear message instead of drawing nothing).
    pub fn check_lost(&self) -> Result<()> {
        match self.lost.lock().ok().and_then(|slot| slot.clone()) {
            Some(reason) => Err(EngineError::DeviceLost(reason)),
            None => Ok(()),
        }
    }

    /// Blocks until all submitted work has finished.
    pub fn wait_idle(&self) {
        let _ = self.device.poll(wgpu::PollType::wait_indefinitely());
    }
}
