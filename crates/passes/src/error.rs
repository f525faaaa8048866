//! The passes' error types, one per kind of failure: the settings ([`SettingsError`]), the
//! scene and its pose ([`SceneError`]), a frame's other inputs ([`FrameError`]), reading and
//! writing results ([`OutputError`]), and the device's ([`crate::gpu::GpuError`] and
//! [`RenderError::Device`]). Functions that can fail in several ways return [`RenderError`],
//! which wraps each.

use std::path::PathBuf;

use thiserror::Error;

/// Settings outside the range the passes accept ([`crate::settings`]).
#[derive(Debug, Error)]
pub enum SettingsError {
    /// A frame size outside `1..=max` per axis.
    #[error("frame size {width}x{height} is outside 1..={max} per axis")]
    InvalidSize { width: u32, height: u32, max: u32 },
    /// A receiver scale of 0.
    #[error("receiver scale {scale} must be at least 1")]
    InvalidReceiverScale { scale: u32 },
    /// Another setting out of range.
    #[error("{name} must be {expected} (got {value})")]
    InvalidSetting { name: &'static str, value: String, expected: String },
}

/// A scene, or a pose of it, that cannot be uploaded.
#[derive(Debug, Error)]
pub enum SceneError {
    /// A mesh index refers past the mesh's vertices.
    #[error("mesh `{mesh}`: index {index} refers past its {vertex_count} vertices")]
    IndexOutOfRange { mesh: String, index: u32, vertex_count: usize },
    /// A mesh's index count is not a multiple of 3.
    #[error("mesh `{mesh}`: {count} indices do not form whole triangles")]
    PartialTriangle { mesh: String, count: usize },
    /// A vertex or its attributes are not finite.
    #[error("mesh `{mesh}`: vertex {vertex} has a non-finite position, normal, uv or weight")]
    NonFiniteVertex { mesh: String, vertex: usize },
    /// The pose lacks the palette a mesh is skinned by.
    #[error("mesh `{mesh}` is skinned by palette {palette}, the pose has {available}")]
    MissingPalette { mesh: String, palette: usize, available: usize },
    /// A vertex weights a joint past the end of its palette.
    #[error("mesh `{mesh}` uses joint {joint}, its palette {palette} has {len} matrices")]
    JointOutOfRange { mesh: String, joint: u32, palette: usize, len: usize },
    /// The scene is larger than one buffer may be on this device.
    #[error("{what} needs {bytes} bytes, more than this device's {max}-byte buffers")]
    TooLarge { what: &'static str, bytes: u64, max: u64 },
}

/// A frame's other inputs (camera, proxies, receiver buffer) that the passes cannot take.
#[derive(Debug, Error)]
pub enum FrameError {
    /// The camera cannot form a view.
    #[error("invalid camera: {reason}")]
    InvalidCamera { reason: &'static str },
    /// The proxy list does not fit one storage-buffer binding of the device.
    #[error("{count} proxies exceed the device's limit of {max} per frame")]
    TooManyProxies {
        /// Proxies given.
        count: usize,
        /// Proxies that fit.
        max: u64,
    },
    /// The coarse samples do not fit one storage-buffer binding of the device.
    #[error(
        "a receiver buffer of {texels} texels exceeds this device's limit of {max} coarse samples per \
         frame (its largest storage binding): use a larger receiver scale or a smaller frame"
    )]
    TooManySamples {
        /// Texels at the accumulation resolution.
        texels: u64,
        /// Samples that fit.
        max: u64,
    },
    /// A level of the adaptive pyramid has more 8 x 8 tiles than one indirect dispatch holds.
    #[error(
        "the adaptive pyramid's level at 1/{scale} has {tiles} tiles, over this device's limit of {max} \
         workgroups per dispatch: use a smaller frame or uniform sampling"
    )]
    TooManyTiles {
        /// Tiles of the level.
        tiles: u64,
        /// Workgroups per dispatch dimension.
        max: u64,
        /// The level's scale.
        scale: u32,
    },
}

/// Reading a frame back or writing it out failed.
#[derive(Debug, Error)]
pub enum OutputError {
    /// The layers of a frame rendered without capture were asked for.
    #[error("the latest frame was rendered without its layers: call `Renderer::set_capture(Capture::Layers)` before rendering it")]
    NotCaptured,
    /// Mapping a read-back buffer failed.
    #[error("reading {what} back from the GPU failed: {message}")]
    Readback { what: &'static str, message: String },
    /// The output file's extension is neither `.exr` nor `.png`.
    #[error("{path}: unknown output format, use a `.exr` or `.png` file name")]
    UnknownOutputFormat { path: PathBuf },
    /// Writing the output failed.
    #[error("{path}: {message}")]
    Write { path: PathBuf, message: String },
    /// The EXR layers could not be written.
    #[error(transparent)]
    Layers(#[from] proxygi_scene::layers::LayersError),
}

/// Errors of the renderer: any of the kinds above, or the device's.
#[derive(Debug, Error)]
pub enum RenderError {
    /// Creating or checking the device failed.
    #[error(transparent)]
    Gpu(#[from] crate::gpu::GpuError),
    /// wgpu reported a validation or out-of-memory error inside an error scope.
    #[error("GPU error while {during}: {message}")]
    Device { during: &'static str, message: String },
    /// Settings out of range.
    #[error(transparent)]
    Settings(#[from] SettingsError),
    /// A scene or pose that cannot be uploaded.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// A frame's camera, proxies or receiver buffer.
    #[error(transparent)]
    Frame(#[from] FrameError),
    /// Reading back or writing out.
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// Runs `work` inside validation and out-of-memory error scopes; an error becomes
/// [`RenderError::Device`].
#[cfg(not(target_arch = "wasm32"))]
pub(crate) fn scoped<T>(
    device: &wgpu::Device,
    during: &'static str,
    work: impl FnOnce() -> Result<T, RenderError>,
) -> Result<T, RenderError> {
    let oom = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
    let validation = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let result = work();
    let validation = pollster::block_on(validation.pop());
    let oom = pollster::block_on(oom.pop());
    let value = result?;
    match validation.or(oom) {
        Some(error) => Err(RenderError::Device { during, message: error.to_string() }),
        None => Ok(value),
    }
}

/// Runs `work`. On WebGPU an error scope's result arrives asynchronously and the page may
/// not block for it, so GPU errors reach the device's uncaptured-error handler
/// ([`crate::gpu::install_error_handler`], or the web page's own) instead of a `Result`.
#[cfg(target_arch = "wasm32")]
pub(crate) fn scoped<T>(
    _device: &wgpu::Device,
    _during: &'static str,
    work: impl FnOnce() -> Result<T, RenderError>,
) -> Result<T, RenderError> {
    work()
}
