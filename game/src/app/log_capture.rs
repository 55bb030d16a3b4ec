//! The game's logger: env_logger's output, plus a capture of the warnings emitted while a
//! closure runs, so `game check` can tell whether a scene loads clean.

use std::sync::Mutex;

struct Logger {
    inner: env_logger::Logger,
}

/// The warnings of the capture in progress, if one is.
static CAPTURED: Mutex<Option<Vec<String>>> = Mutex::new(None);

impl log::Log for Logger {
    fn enabled(&self, metadata: &log::Metadata) -> bool {
        metadata.level() <= log::Level::Warn || self.inner.enabled(metadata)
    }

    fn log(&self, record: &log::Record) {
        if record.level() <= log::Level::Warn {
            if let Some(captured) = CAPTURED.lock().unwrap_or_else(|e| e.into_inner()).as_mut() {
                captured.push(record.args().to_string());
            }
        }
        if self.inner.matches(record) {
            self.inner.log(record);
        }
    }

    fn flush(&self) {
        self.inner.flush();
    }
}

/// Installs the logger (`RUST_LOG` filters what is printed, warnings by default).
pub fn init() {
    let inner = env_logger::Builder::from_env(
        env_logger::Env::default().default_filter_or("warn,naga=error,wgpu_hal=error,wgpu_core=error"),
    )
    .build();
    let max = inner.filter().max(log::LevelFilter::Warn);
    if log::set_boxed_logger(Box::new(Logger { inner })).is_ok() {
        log::set_max_level(max);
    }
}

/// Runs `f` and returns what it returned with the warnings and errors logged meanwhile.
pub fn capture_warnings<T>(f: impl FnOnce() -> T) -> (T, Vec<String>) {
    *CAPTURED.lock().unwrap_or_else(|e| e.into_inner()) = Some(Vec::new());
    let out = f();
    let warnings = CAPTURED
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .take()
        .unwrap_or_default();
    (out, warnings)
}
