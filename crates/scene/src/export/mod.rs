//! Scenes written for other renderers, as outside checks of the Monte Carlo reference:
//! [`mitsuba`] (Mitsuba 3's XML, binary PLY meshes and a lat-long EXR environment).
//!
//! Every file is written atomically (a temporary sibling renamed over the destination), and
//! every error names the file it is about.

pub mod mitsuba;
mod ply;

use std::fs;
use std::path::{Path, PathBuf};

/// Why an export could not be written.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// A folder of the export could not be created.
    #[error("{}: cannot create the folder: {source}", path.display())]
    CreateDir {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A file could not be written (or renamed into place).
    #[error("{}: cannot write: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The environment image could not be encoded.
    #[error("{}: cannot write the EXR: {source}", path.display())]
    Exr {
        path: PathBuf,
        #[source]
        source: exr::error::Error,
    },
}

/// Creates `dir` and its parents when missing.
fn create_dir(dir: &Path) -> Result<(), ExportError> {
    fs::create_dir_all(dir).map_err(|source| ExportError::CreateDir { path: dir.to_path_buf(), source })
}

/// A hidden sibling of `path` in the same folder, unique to this process and call, so the
/// final rename stays on one file system and concurrent writers do not collide.
fn temporary_path(path: &Path) -> PathBuf {
    use std::sync::atomic::{AtomicU64, Ordering};
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let name = path.file_name().map_or_else(|| "export".into(), |n| n.to_string_lossy().into_owned());
    path.with_file_name(format!(".{name}.{}.{n}.tmp", std::process::id()))
}

/// Renames the finished temporary file over `path`; on failure removes it.
fn commit(temp: &Path, path: &Path) -> Result<(), ExportError> {
    fs::rename(temp, path).map_err(|source| {
        remove_quietly(temp);
        ExportError::Io { path: path.to_path_buf(), source }
    })
}

/// Best-effort clean-up of a temporary file after a failure already being reported.
fn remove_quietly(path: &Path) {
    // The original error is the one worth reporting; a temporary file that was never
    // created makes this fail harmlessly.
    let _ = fs::remove_file(path);
}

/// Writes `bytes` to `path` atomically.
fn write_file(path: &Path, bytes: &[u8]) -> Result<(), ExportError> {
    let temp = temporary_path(path);
    if let Err(source) = fs::write(&temp, bytes) {
        remove_quietly(&temp);
        return Err(ExportError::Io { path: path.to_path_buf(), source });
    }
    commit(&temp, path)
}

/// Writes a linear RGB `f32` EXR of `width x height` texels (row-major, row 0 at the top,
/// lossless compression) to `path` atomically.
fn write_rgb_exr(path: &Path, width: usize, height: usize, pixels: &[[f32; 3]]) -> Result<(), ExportError> {
    use exr::prelude::{Encoding, Image, Layer, LayerAttributes, SpecificChannels, WritableImage as _};
    let channels = SpecificChannels::rgb(|pos: exr::math::Vec2<usize>| {
        let [r, g, b] = pixels[pos.y() * width + pos.x()];
        (r, g, b)
    });
    let layer = Layer::new((width, height), LayerAttributes::default(), Encoding::SMALL_LOSSLESS, channels);
    let temp = temporary_path(path);
    let written = Image::from_layer(layer).write().to_file(&temp);
    if let Err(source) = written {
        remove_quietly(&temp);
        return Err(ExportError::Exr { path: path.to_path_buf(), source });
    }
    commit(&temp, path)
}
