//! Engine errors. Every error that comes from user input names the file (and, where the
//! format has one, the line and column) and says what is wrong with it.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum EngineError {
    // The I/O error is in the message and not a `source`, so that printing the chain
    // (`{:#}`) does not say it twice.
    #[error("{path}: {error}")]
    Io { path: PathBuf, error: std::io::Error },

    #[error("{path}:{line}:{column}: {message}")]
    SceneSyntax {
        path: PathBuf,
        line: usize,
        column: usize,
        message: String,
    },

    #[error("{path}: {message}")]
    Scene { path: PathBuf, message: String },

    #[error("{path}: glTF: {message}")]
    Gltf { path: PathBuf, message: String },

    #[error("{path}: image: {message}")]
    Texture { path: PathBuf, message: String },

    #[error("setting `{key}`: {message}")]
    Setting { key: String, message: String },

    #[error("no GPU adapter found ({0}); install a Vulkan driver (e.g. Mesa's lavapipe: `apt-get install mesa-vulkan-drivers libvulkan1`)")]
    NoAdapter(String),

    #[error("GPU device request failed: {0}")]
    Device(String),

    #[error("the GPU device was lost ({0}); the driver reset or the GPU went away, so rendering cannot go on")]
    DeviceLost(String),

    #[error("window surface: {0}")]
    Surface(String),

    #[error("shader `{name}`: {message}")]
    Shader { name: String, message: String },

    #[error("{path}: probe bake: {message}")]
    Bake { path: PathBuf, message: String },

    /// A whole bake file, in another texel format than the one asked for (the formats'
    /// names: `cube_file::TexelFormat` as Debug prints it).
    #[error("{path}: probe bake stored as {stored}, expected {expected}")]
    BakeFormat {
        path: PathBuf,
        stored: String,
        expected: String,
    },

    #[error("GPU readback failed: {0}")]
    Readback(String),
}

pub type Result<T, E = EngineError> = std::result::Result<T, E>;

impl EngineError {
    pub fn io(path: impl Into<PathBuf>, error: std::io::Error) -> Self {
        EngineError::Io {
            path: path.into(),
            error,
        }
    }

    /// Whether the error is in what the user gave (a scene, a glTF file, a setting, a file
    /// named that is not there) rather than in doing the work: the command line's exit
    /// code 2 against 1.
    pub fn is_bad_input(&self) -> bool {
        match self {
            EngineError::SceneSyntax { .. }
            | EngineError::Scene { .. }
            | EngineError::Gltf { .. }
            | EngineError::Setting { .. } => true,
            EngineError::Io { error, .. } => error.kind() == std::io::ErrorKind::NotFound,
            _ => false,
        }
    }
}
