//! The page around the canvas: the status line and progress bar (`#lc-status`,
//! `#lc-progress`), start-up errors shown in words
//! (`#lc-error`, never a blank canvas), HTTP fetches, the console logger (which also
//! keeps the errors for `lcReport`), and the scripted run's `window.lcReport` and
//! `window.lcFramePng`.

use anyhow::{anyhow, Result};
use std::sync::Mutex;
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;
use wasm_bindgen_futures::JsFuture;

/// What to do when the browser offers no WebGPU adapter.
pub const WEBGPU_HELP: &str = "this page needs WebGPU: use a current Chrome or Edge (desktop or Android), or \
Safari 26; on Linux start Chrome with --enable-unsafe-webgpu (or enable chrome://flags/#enable-unsafe-webgpu)";

/// Errors logged so far (wgpu's uncaptured errors among them), for `lcReport.errors`.
static ERRORS: Mutex<Vec<String>> = Mutex::new(Vec::new());

pub fn errors() -> Vec<String> {
    ERRORS.lock().map(|e| e.clone()).unwrap_or_default()
}

struct ConsoleLogger;

impl log::Log for ConsoleLogger {
    fn enabled(&self, metadata: &log::Metadata) -> bool {
        metadata.level() <= log::Level::Info && !metadata.target().starts_with("wgpu")
            || metadata.level() <= log::Level::Warn
    }
    fn log(&self, record: &log::Record) {
        if !self.enabled(record.metadata()) {
            return;
        }
        let text = format!("{}: {}", record.target(), record.args());
        match record.level() {
            log::Level::Error => {
                if let Ok(mut e) = ERRORS.lock() {
                    e.push(text.clone());
                }
                web_sys::console::error_1(&text.into());
            }
            log::Level::Warn => web_sys::console::warn_1(&text.into()),
            _ => web_sys::console::log_1(&text.into()),
        }
    }
    fn flush(&self) {}
}

pub fn install_logger() {
    static LOGGER: ConsoleLogger = ConsoleLogger;
    if log::set_logger(&LOGGER).is_ok() {
        log::set_max_level(log::LevelFilter::Info);
    }
}

pub fn js_error(v: JsValue) -> anyhow::Error {
    let text = v
        .dyn_ref::<js_sys::Error>()
        .map(|e| String::from(e.message()))
        .or_else(|| v.as_string())
        .unwrap_or_else(|| format!("{v:?}"));
    anyhow!(text)
}

pub fn window() -> Result<web_sys::Window> {
    web_sys::window().ok_or_else(|| anyhow!("no window"))
}

fn element(id: &str) -> Option<web_sys::HtmlElement> {
    web_sys::window()?
        .document()?
        .get_element_by_id(id)?
        .dyn_into::<web_sys::HtmlElement>()
        .ok()
}

pub fn canvas() -> Result<web_sys::HtmlCanvasElement> {
    element("lc-canvas")
        .and_then(|e| e.dyn_into().ok())
        .ok_or_else(|| anyhow!("the page has no <canvas id=\"lc-canvas\">"))
}

/// Sizes the canvas's drawing buffer to its CSS size times the device pixel ratio (a
/// resize or an orientation change shows here on the next frame). Returns the size.
pub fn fit_canvas(canvas: &web_sys::HtmlCanvasElement) -> (u32, u32) {
    let ratio = device_pixel_ratio();
    let w = ((canvas.client_width() as f64 * ratio).round() as u32).clamp(1, 4096);
    let h = ((canvas.client_height() as f64 * ratio).round() as u32).clamp(1, 4096);
    if canvas.width() != w || canvas.height() != h {
        canvas.set_width(w);
        canvas.set_height(h);
    }
    (w, h)
}

/// The status line and the progress bar (0..1; None hides it). An empty text hides both.
pub fn status(text: &str, progress: Option<f64>) {
    if let Some(e) = element("lc-status") {
        e.set_inner_text(text);
        let _ = e
            .style()
            .set_property("display", if text.is_empty() { "none" } else { "block" });
    }
    if let Some(bar) = element("lc-progress") {
        match progress {
            Some(p) => {
                let _ = bar.style().set_property("display", "block");
                let _ = bar.style().set_property("width", &format!("{:.1}%", p * 100.0));
            }
            None => {
                let _ = bar.style().set_property("display", "none");
            }
        }
    }
}

pub fn device_pixel_ratio() -> f64 {
    web_sys::window().map_or(1.0, |w| w.device_pixel_ratio())
}

/// Shows a start-up or frame error on the page (and in the console), and reports it to
/// a scripted run.
pub fn fail(message: &str) {
    log::error!("{message}");
    status("", None);
    if let Some(e) = element("lc-error") {
        e.set_inner_text(message);
        let _ = e.style().set_property("display", "block");
    }
    let report = serde_json::json!({"frames": 0, "errors": errors()});
    let _ = publish_report(&report);
}

pub async fn fetch_bytes(url: &str) -> Result<Vec<u8>> {
    let response: web_sys::Response = JsFuture::from(window()?.fetch_with_str(url))
        .await
        .map_err(|e| anyhow!("fetching {url}: {}", js_error(e)))?
        .dyn_into()
        .map_err(js_error)?;
    if !response.ok() {
        return Err(anyhow!("fetching {url}: HTTP {}", response.status()));
    }
    let buffer = JsFuture::from(response.array_buffer().map_err(js_error)?)
        .await
        .map_err(js_error)?;
    Ok(js_sys::Uint8Array::new(&buffer).to_vec())
}

/// Resolves on the next animation frame: lets the page draw (a progress bar) between
/// long steps.
pub async fn next_frame() {
    let promise = js_sys::Promise::new(&mut |resolve, _| {
        if let Some(w) = web_sys::window() {
            let _ = w.request_animation_frame(&resolve);
        }
    });
    let _ = JsFuture::from(promise).await;
}

pub fn request_frame(callback: &Closure<dyn FnMut()>) {
    if let Some(w) = web_sys::window() {
        let _ = w.request_animation_frame(callback.as_ref().unchecked_ref());
    }
}

fn set_global(name: &str, value: &JsValue) -> Result<()> {
    set_global_on(&window()?, name, value)
}

/// Whether the page's main pointer is coarse (a finger): a touch screen, known before
/// its first touch.
pub fn coarse_pointer() -> bool {
    web_sys::window()
        .and_then(|w| w.match_media("(pointer: coarse)").ok().flatten())
        .is_some_and(|m| m.matches())
}

/// Shows the touch screen's action button (`#lc-action`) labelled `label`, or hides it.
pub fn show_action(label: Option<&str>) {
    let Some(button) = element("lc-action") else { return };
    match label {
        Some(label) => {
            if button.inner_text() != label {
                button.set_inner_text(label);
            }
            let _ = button.style().set_property("display", "block");
        }
        None => {
            let _ = button.style().set_property("display", "none");
        }
    }
}

/// `window.lcHud`: this frame's HUD report (what the HUD shows and for which input), new
/// every frame, for a test that plays the page.
pub fn publish_hud(report: &serde_json::Value) -> Result<()> {
    let value = js_sys::JSON::parse(&report.to_string()).map_err(js_error)?;
    set_global("lcHud", &value)
}

pub fn publish_report(report: &serde_json::Value) -> Result<()> {
    let value = js_sys::JSON::parse(&report.to_string()).map_err(js_error)?;
    set_global("lcReport", &value)
}

/// `window.lcFramePng`: the image as a PNG data URL.
pub fn publish_frame_png(image: &image::RgbaImage) -> Result<()> {
    use base64::Engine;
    let mut png = Vec::new();
    image::DynamicImage::ImageRgba8(image.clone())
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .map_err(|e| anyhow!("encoding the frame: {e}"))?;
    let url = format!(
        "data:image/png;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(&png)
    );
    set_global("lcFramePng", &url.into())
}

/// `window.lcPlayer`: where the player is and looks (for tests of the touch controls).
pub fn publish_player(position: glam::Vec3, yaw: f32, pitch: f32) {
    let value = js_sys::Object::new();
    let array = js_sys::Array::of3(&position.x.into(), &position.y.into(), &position.z.into());
    let _ = js_sys::Reflect::set(&value, &"position".into(), &array);
    let _ = js_sys::Reflect::set(&value, &"yaw".into(), &yaw.into());
    let _ = js_sys::Reflect::set(&value, &"pitch".into(), &pitch.into());
    if let Ok(w) = window() {
        let _ = set_global_on(&w, "lcPlayer", &value);
    }
}

/// Lets the pointer go (flying needs the cursor free, as natively).
pub fn exit_pointer_lock() {
    if let Some(document) = window().ok().and_then(|w| w.document()) {
        document.exit_pointer_lock();
    }
}

fn set_global_on(w: &web_sys::Window, name: &str, value: &JsValue) -> Result<()> {
    js_sys::Reflect::set(w, &name.into(), value).map_err(js_error)?;
    Ok(())
}

/// The adapter's name: wgpu's, or what the page read from the browser's adapter info
/// (`window.lcAdapterInfo`, e.g. "google swiftshader"), which is all WebGPU tells.
pub fn adapter_name(info: &wgpu::AdapterInfo) -> String {
    if !info.name.is_empty() {
        return info.name.clone();
    }
    web_sys::window()
        .and_then(|w| js_sys::Reflect::get(&w, &"lcAdapterInfo".into()).ok())
        .and_then(|v| v.as_string())
        .filter(|s| !s.is_empty())
        .unwrap_or_else(|| "unknown".into())
}
