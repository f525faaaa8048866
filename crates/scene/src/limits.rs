//! Size limits checked before anything is allocated, and the last line of defence against
//! panics inside third-party decoders.

use std::cell::{Cell, RefCell};
use std::fs;
use std::panic::{self, AssertUnwindSafe};
use std::path::Path;
use std::sync::Once;

use crate::SceneError;

/// Largest file, glTF buffer or decoded image this crate reads, in bytes (1 GiB).
pub const MAX_BYTES: u64 = 1 << 30;
/// Largest image width or height, texels (textures and environment maps).
pub const MAX_IMAGE_SIDE: u64 = 16384;
/// Largest image, texels (8192 x 4096, the largest equirect environment in common use).
/// A decoder allocates the whole image before it reads the pixels, so this bounds what a
/// small file can make it allocate: 384 MiB of f32 RGB for an environment map.
pub const MAX_IMAGE_TEXELS: u64 = 1 << 25;
/// Largest vertex or index count of one mesh primitive.
pub const MAX_ELEMENTS: u64 = 1 << 25;
/// Largest number of spheres, planes or mesh instances in one scene file.
pub const MAX_SCENE_OBJECTS: usize = 4096;

/// Errors out when `size` exceeds `limit`.
pub(crate) fn check_size(path: &Path, what: &str, size: u64, limit: u64) -> Result<(), SceneError> {
    if size > limit {
        return Err(SceneError::TooLarge { path: path.to_path_buf(), what: what.to_string(), size, limit });
    }
    Ok(())
}

/// Errors out when an image of `width` x `height` texels exceeds the limits.
pub(crate) fn check_image_size(path: &Path, width: u64, height: u64) -> Result<(), SceneError> {
    check_size(path, "image width", width, MAX_IMAGE_SIDE)?;
    check_size(path, "image height", height, MAX_IMAGE_SIDE)?;
    check_size(path, "image texel count", width * height, MAX_IMAGE_TEXELS)?;
    if width == 0 || height == 0 {
        return Err(SceneError::image(path, format!("image is empty ({width} x {height})")));
    }
    Ok(())
}

/// Reads a whole file after checking its size against [`MAX_BYTES`]; a file held in
/// [`crate::memory_files`] is read from there.
pub(crate) fn read_file(path: &Path) -> Result<Vec<u8>, SceneError> {
    if let Some(bytes) = crate::memory_files::get(path) {
        check_size(path, "file size", bytes.len() as u64, MAX_BYTES)?;
        return Ok(bytes.to_vec());
    }
    let meta = fs::metadata(path).map_err(|e| SceneError::io(path, e))?;
    check_size(path, "file size", meta.len(), MAX_BYTES)?;
    fs::read(path).map_err(|e| SceneError::io(path, e))
}

/// Runs a decoder, turning a panic inside it into [`SceneError::Panic`] naming `path`.
///
/// Our own code validates its inputs; this only guards against bugs in third-party crates.
/// While `decode` runs on this thread, a panic on it prints nothing: the process's panic
/// hook (the default one prints the message and a backtrace hint) is skipped for it, and the
/// panic's message and location end up in the error instead, which the caller prints as one
/// line. The hook is wrapped once per process and the quiet region is per thread, so panics
/// elsewhere (other threads, other tests running in parallel) are reported as before.
/// Panics on worker threads a decoder spawns are not quiet. Where panics abort (the web
/// build) nothing is caught, and the hook reports the panic as usual.
pub fn catch_panics<T>(path: &Path, decode: impl FnOnce() -> Result<T, SceneError>) -> Result<T, SceneError> {
    install_quiet_hook();
    let outer = QUIET.with(|q| q.replace(cfg!(panic = "unwind")));
    let result = panic::catch_unwind(AssertUnwindSafe(decode));
    QUIET.with(|q| q.set(outer));
    match result {
        Ok(result) => result,
        Err(payload) => {
            let message = payload
                .downcast_ref::<&str>()
                .map(|s| (*s).to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic payload".to_string());
            let message = match CAUGHT_AT.with(RefCell::take) {
                Some(location) => format!("{message} (at {location})"),
                None => message,
            };
            Err(SceneError::Panic { path: path.to_path_buf(), message })
        }
    }
}

thread_local! {
    /// Whether this thread is inside [`catch_panics`].
    static QUIET: Cell<bool> = const { Cell::new(false) };
    /// Where the last quiet panic on this thread happened.
    static CAUGHT_AT: RefCell<Option<String>> = const { RefCell::new(None) };
}

/// Wraps the process's panic hook (once): inside [`catch_panics`] it records the panic's
/// location instead of calling the previous hook.
fn install_quiet_hook() {
    static INSTALL: Once = Once::new();
    INSTALL.call_once(|| {
        let previous = panic::take_hook();
        panic::set_hook(Box::new(move |info| {
            if QUIET.with(Cell::get) {
                CAUGHT_AT.with(|at| *at.borrow_mut() = info.location().map(ToString::to_string));
            } else {
                previous(info);
            }
        }));
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_inside_a_decoder_becomes_an_error_naming_the_file() {
        let path = Path::new("broken.glb");
        let result: Result<(), _> = catch_panics(path, || panic!("index out of bounds"));
        let err = result.unwrap_err();
        assert!(matches!(err, SceneError::Panic { .. }));
        let text = err.to_string();
        assert!(text.contains("broken.glb") && text.contains("index out of bounds"), "{text}");
        // The panic's location is in the message (this file), and the error is one line.
        assert!(text.contains("limits.rs:") && !text.contains('\n'), "{text}");
    }

    #[test]
    fn the_quiet_region_ends_with_the_call_and_nests() {
        let path = Path::new("nested.glb");
        let result: Result<(), _> = catch_panics(path, || {
            let inner: Result<(), _> = catch_panics(path, || panic!("inner"));
            assert!(QUIET.with(Cell::get), "still quiet after the inner call");
            inner
        });
        assert!(result.unwrap_err().to_string().contains("inner"));
        assert!(!QUIET.with(Cell::get), "the quiet region ended");
    }

    #[test]
    fn sizes_over_the_limit_are_rejected_and_named() {
        let err = check_image_size(Path::new("huge.png"), 100_000, 100_000).unwrap_err();
        let text = err.to_string();
        assert!(text.contains("huge.png") && text.contains("100000") && text.contains("16384"), "{text}");
        assert!(check_image_size(Path::new("ok.png"), 8192, 4096).is_ok());
        assert!(check_image_size(Path::new("tall.png"), 2048, 16384).is_ok());
        let err = check_image_size(Path::new("big.png"), 16384, 8192).unwrap_err().to_string();
        assert!(err.contains("texel count") && err.contains("134217728"), "{err}");
    }
}
