//! Device creation: the features and limits the passes need, a headless device for the
//! command line and tests, and the descriptor the app hands to eframe so that egui and the
//! passes share one device.
//!
//! Everything the main path uses is available on WebGPU: `float32-blendable` (additive
//! accumulation into `Rgba32Float`, PG07 section 4), `float32-filterable` (showing float
//! buffers through egui) and `timestamp-query` (per-pass timings, at pass boundaries only)
//! are optional WebGPU features, and the raised limits stay within what WebGPU adapters
//! may offer.

use std::sync::atomic::{AtomicU64, Ordering};

use thiserror::Error;

/// Colour-attachment bytes per sample for four `Rgba32Float` targets (16 SH coefficients
/// accumulated in one pass); the WebGPU default is 32.
pub const COLOR_ATTACHMENT_BYTES: u32 = 64;

/// Errors creating or checking a device.
#[derive(Debug, Error)]
pub enum GpuError {
    /// No adapter at all.
    #[error(
        "no GPU adapter found; for the software Vulkan driver (lavapipe) install the Debian \
         packages `mesa-vulkan-drivers libvulkan1` and set WGPU_BACKEND=vulkan ({0})"
    )]
    NoAdapter(String),
    /// An adapter exists but lacks what the passes need.
    #[error(
        "GPU adapter {adapter} cannot run proxygi: {missing}; on a machine without a suitable \
         GPU install `mesa-vulkan-drivers libvulkan1` (lavapipe) and set WGPU_BACKEND=vulkan"
    )]
    Unsupported {
        /// Adapter name and backend.
        adapter: String,
        /// Each missing feature and limit, comma-separated.
        missing: String,
    },
    /// `request_device` failed.
    #[error("creating the device on {adapter} failed: {source}")]
    RequestDevice {
        adapter: String,
        #[source]
        source: wgpu::RequestDeviceError,
    },
}

/// Features the passes require.
#[must_use]
pub fn required_features() -> wgpu::Features {
    wgpu::Features::FLOAT32_BLENDABLE | wgpu::Features::FLOAT32_FILTERABLE | wgpu::Features::TIMESTAMP_QUERY
}

/// Limits to request from an adapter with `adapter_limits`: the WebGPU defaults, with
/// [`COLOR_ATTACHMENT_BYTES`] colour-attachment bytes per sample, the adapter's largest 2D
/// texture (for large offline renders), and its largest buffer and storage binding (the
/// coarse samples of full-resolution frames: 128 bytes per pixel).
#[must_use]
pub fn required_limits(adapter_limits: &wgpu::Limits) -> wgpu::Limits {
    let defaults = wgpu::Limits::default();
    wgpu::Limits {
        max_color_attachment_bytes_per_sample: COLOR_ATTACHMENT_BYTES,
        max_texture_dimension_2d: adapter_limits
            .max_texture_dimension_2d
            .max(defaults.max_texture_dimension_2d),
        max_storage_buffer_binding_size: adapter_limits
            .max_storage_buffer_binding_size
            .max(defaults.max_storage_buffer_binding_size),
        max_buffer_size: adapter_limits.max_buffer_size.max(defaults.max_buffer_size),
        ..defaults
    }
}

/// Each feature and limit of [`required_features`] / [`required_limits`] that `features`
/// and `limits` lack, described ("feature FLOAT32_BLENDABLE", "limit ... = 64 (adapter
/// offers 32)"); empty when everything is there.
#[must_use]
pub fn missing_requirements(features: wgpu::Features, limits: &wgpu::Limits) -> Vec<String> {
    let mut missing: Vec<String> = required_features()
        .difference(features)
        .iter_names()
        .map(|(name, _)| format!("feature {name}"))
        .collect();
    required_limits(limits).check_limits_with_fail_fn(limits, false, |name, want, have| {
        missing.push(format!("limit {name} = {want} (adapter offers {have})"));
    });
    missing
}

/// Checks that `adapter` offers [`required_features`] and [`required_limits`]; the error
/// names every missing feature and limit.
///
/// # Errors
/// [`GpuError::Unsupported`] listing what is missing.
pub fn check_adapter(adapter: &wgpu::Adapter) -> Result<(), GpuError> {
    let missing = missing_requirements(adapter.features(), &adapter.limits());
    if missing.is_empty() {
        Ok(())
    } else {
        Err(GpuError::Unsupported { adapter: describe(&adapter.get_info()), missing: missing.join(", ") })
    }
}

/// The device descriptor for `adapter`: [`required_features`] and [`required_limits`].
/// The app passes it to eframe so egui renders with the same device as the passes.
#[must_use]
pub fn device_descriptor(adapter: &wgpu::Adapter) -> wgpu::DeviceDescriptor<'static> {
    wgpu::DeviceDescriptor {
        label: Some("proxygi::device"),
        required_features: required_features(),
        required_limits: required_limits(&adapter.limits()),
        experimental_features: wgpu::ExperimentalFeatures::disabled(),
        memory_hints: wgpu::MemoryHints::Performance,
        trace: wgpu::Trace::Off,
    }
}

/// Routes uncaptured errors to the log instead of wgpu's default panic. User-caused work
/// (scene uploads, resizes) is additionally wrapped in error scopes that turn errors into
/// `Result`s; this handler catches the rest.
pub fn install_error_handler(device: &wgpu::Device) {
    device.on_uncaptured_error(std::sync::Arc::new(|error: wgpu::Error| {
        log::error!("uncaptured wgpu error: {error}");
    }));
}

/// "llvmpipe (LLVM 15.0.6, 256 bits) on Vulkan"; browsers name no adapter: "an unnamed Cpu
/// adapter on BrowserWebGpu".
#[must_use]
pub fn describe(info: &wgpu::AdapterInfo) -> String {
    if info.name.is_empty() {
        format!("an unnamed {:?} adapter on {:?}", info.device_type, info.backend)
    } else {
        format!("{} on {:?}", info.name, info.backend)
    }
}

/// A colour attachment of `view` that clears to zero and keeps what the pass writes.
#[must_use]
pub fn clear_attachment(view: &wgpu::TextureView) -> wgpu::RenderPassColorAttachment<'_> {
    wgpu::RenderPassColorAttachment {
        view,
        depth_slice: None,
        resolve_target: None,
        ops: wgpu::Operations {
            load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
            store: wgpu::StoreOp::Store,
        },
    }
}

/// A single-level, single-sample 2D texture of `size` texels.
#[must_use]
pub fn texture_2d(
    device: &wgpu::Device,
    label: &str,
    size: glam::UVec2,
    format: wgpu::TextureFormat,
    usage: wgpu::TextureUsages,
    view_formats: &[wgpu::TextureFormat],
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d { width: size.x, height: size.y, depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats,
    })
}

/// GPU bytes of `texture` (all mips and layers; block-compressed formats by block).
#[must_use]
pub fn texture_bytes(texture: &wgpu::Texture) -> u64 {
    let format = texture.format();
    let (bw, bh) = format.block_dimensions();
    let block_bytes = format
        .block_copy_size(None)
        .or_else(|| format.block_copy_size(Some(wgpu::TextureAspect::DepthOnly)))
        .unwrap_or(4);
    let size = texture.size();
    (0..texture.mip_level_count())
        .map(|mip| {
            let w = (size.width >> mip).max(1).div_ceil(bw);
            let h = (size.height >> mip).max(1).div_ceil(bh);
            u64::from(w) * u64::from(h) * u64::from(size.depth_or_array_layers)
        })
        .sum::<u64>()
        * u64::from(block_bytes)
        * u64::from(texture.sample_count())
}

/// Render and compute pipelines created through [`create_render_pipeline`] and
/// [`create_compute_pipeline`] in this process (for tests that check that settings changes
/// do not rebuild pipelines).
static PIPELINES_CREATED: AtomicU64 = AtomicU64::new(0);

/// `device.create_render_pipeline`, counted in [`pipelines_created`].
#[must_use]
pub fn create_render_pipeline(
    device: &wgpu::Device,
    desc: &wgpu::RenderPipelineDescriptor<'_>,
) -> wgpu::RenderPipeline {
    PIPELINES_CREATED.fetch_add(1, Ordering::Relaxed);
    device.create_render_pipeline(desc)
}

/// `device.create_compute_pipeline`, counted in [`pipelines_created`].
#[must_use]
pub fn create_compute_pipeline(
    device: &wgpu::Device,
    desc: &wgpu::ComputePipelineDescriptor<'_>,
) -> wgpu::ComputePipeline {
    PIPELINES_CREATED.fetch_add(1, Ordering::Relaxed);
    device.create_compute_pipeline(desc)
}

/// A compute pipeline of `module`'s `entry_point` with the pipeline-overridable `constants`,
/// through [`create_compute_pipeline`] (counted).
pub(crate) fn compute_pipeline(
    device: &wgpu::Device,
    label: &str,
    layout: &wgpu::PipelineLayout,
    module: &wgpu::ShaderModule,
    entry_point: &str,
    constants: &[(&str, f64)],
) -> wgpu::ComputePipeline {
    create_compute_pipeline(
        device,
        &wgpu::ComputePipelineDescriptor {
            label: Some(label),
            layout: Some(layout),
            module,
            entry_point: Some(entry_point),
            compilation_options: wgpu::PipelineCompilationOptions { constants, ..Default::default() },
            cache: None,
        },
    )
}

/// How many pipelines this process created through the functions above.
#[must_use]
pub fn pipelines_created() -> u64 {
    PIPELINES_CREATED.load(Ordering::Relaxed)
}

/// A device for headless rendering, with its instance and adapter.
#[derive(Debug)]
pub struct Gpu {
    pub instance: wgpu::Instance,
    pub adapter: wgpu::Adapter,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
}

impl Gpu {
    /// Creates a device without a window. The backend follows `WGPU_BACKEND` (set it to
    /// `vulkan` on machines whose only GPU is lavapipe). Installs the logging
    /// uncaptured-error handler.
    ///
    /// # Errors
    /// [`GpuError::NoAdapter`] when no adapter exists, [`GpuError::Unsupported`] when it
    /// lacks a feature or limit, [`GpuError::RequestDevice`] when creation fails.
    pub fn new_headless() -> Result<Self, GpuError> {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: false,
            compatible_surface: None,
            apply_limit_buckets: false,
        }))
        .map_err(|err| GpuError::NoAdapter(err.to_string()))?;
        check_adapter(&adapter)?;
        let info = adapter.get_info();
        let (device, queue) = pollster::block_on(adapter.request_device(&device_descriptor(&adapter)))
            .map_err(|source| GpuError::RequestDevice { adapter: describe(&info), source })?;
        install_error_handler(&device);
        Ok(Self { instance, adapter, device, queue, info })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn required_limits_raise_attachment_bytes_and_keep_webgpu_defaults() {
        let adapter = wgpu::Limits {
            max_texture_dimension_2d: 16384,
            max_storage_buffer_binding_size: 1 << 31,
            ..wgpu::Limits::default()
        };
        let limits = required_limits(&adapter);
        assert_eq!(limits.max_color_attachment_bytes_per_sample, 64);
        assert_eq!(limits.max_texture_dimension_2d, 16384);
        assert_eq!(limits.max_storage_buffer_binding_size, 1 << 31);
        assert_eq!(limits.max_bind_groups, wgpu::Limits::default().max_bind_groups);
    }
}
