//! The one error type of the crate: every variant names the file (or in-memory source)
//! it is about and says what is wrong with it.

use std::path::{Path, PathBuf};

/// Why a scene, model, environment map or rig could not be loaded or edited.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The file could not be opened or read.
    #[error("{}: cannot read: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The file is not valid JSON or does not have the expected shape (unknown field, wrong type).
    #[error("{}: line {line} column {column}: {message}", path.display())]
    Json { path: PathBuf, line: usize, column: usize, message: String },
    /// A value is out of range or inconsistent: `field` locates it in the file.
    #[error("{}: {field}: {problem}", path.display())]
    Invalid { path: PathBuf, field: String, problem: String },
    /// The glTF document or its binary data is malformed or unsupported.
    #[error("{}: invalid glTF: {problem}", path.display())]
    Gltf { path: PathBuf, problem: String },
    /// The OBJ file is malformed.
    #[error("{}: invalid OBJ: {problem}", path.display())]
    Obj { path: PathBuf, problem: String },
    /// The EXR or Radiance HDR image, or a texture, could not be decoded.
    #[error("{}: cannot decode image: {problem}", path.display())]
    Image { path: PathBuf, problem: String },
    /// A declared size exceeds the crate's limits; nothing was allocated for it.
    #[error("{}: {what} is {size}, over the limit of {limit}", path.display())]
    TooLarge { path: PathBuf, what: String, size: u64, limit: u64 },
    /// The file extension names no format this crate reads.
    #[error("{}: unsupported file type (expected {expected})", path.display())]
    UnsupportedFormat { path: PathBuf, expected: &'static str },
    /// A third-party decoder panicked on this input; the panic was caught.
    #[error("{}: decoder panicked: {message}", path.display())]
    Panic { path: PathBuf, message: String },
}

impl SceneError {
    /// The file (or in-memory source name) this error is about.
    #[must_use]
    pub fn path(&self) -> &Path {
        match self {
            Self::Io { path, .. }
            | Self::Json { path, .. }
            | Self::Invalid { path, .. }
            | Self::Gltf { path, .. }
            | Self::Obj { path, .. }
            | Self::Image { path, .. }
            | Self::TooLarge { path, .. }
            | Self::UnsupportedFormat { path, .. }
            | Self::Panic { path, .. } => path,
        }
    }

    pub(crate) fn invalid(path: &Path, field: impl Into<String>, problem: impl Into<String>) -> Self {
        Self::Invalid { path: path.to_path_buf(), field: field.into(), problem: problem.into() }
    }

    pub(crate) fn gltf(path: &Path, problem: impl Into<String>) -> Self {
        Self::Gltf { path: path.to_path_buf(), problem: problem.into() }
    }

    pub(crate) fn image(path: &Path, problem: impl std::fmt::Display) -> Self {
        Self::Image { path: path.to_path_buf(), problem: problem.to_string() }
    }

    pub(crate) fn json(path: &Path, err: &serde_json::Error) -> Self {
        let (line, column) = (err.line(), err.column());
        // serde_json's Display appends the position; it is shown from the fields instead.
        let full = err.to_string();
        let suffix = format!(" at line {line} column {column}");
        let message = full.strip_suffix(&suffix).unwrap_or(&full).to_string();
        Self::Json { path: path.to_path_buf(), line, column, message }
    }

    pub(crate) fn io(path: &Path, source: std::io::Error) -> Self {
        Self::Io { path: path.to_path_buf(), source }
    }
}
