//! What the inspector needs from the browser, checked before eframe starts so that a
//! missing piece is named instead of failing inside the runner: a secure context, WebGPU
//! (`navigator.gpu`), an adapter, and the features and limits of
//! [`proxygi_passes::gpu::missing_requirements`] (the same list the native build checks).
//! The device is created here too, with [`proxygi_passes::gpu::device_descriptor`], and
//! handed to eframe, so egui and the passes share it as natively and the instance that
//! made it lives as long as the page (Dawn loses a device whose instance is dropped).

use eframe::egui_wgpu::WgpuSetupExisting;
use wasm_bindgen::JsValue;

/// How to get WebGPU where the browser has it off.
const ENABLE_WEBGPU: &str = "Chromium/Chrome 113+ has it on Windows, macOS and ChromeOS; on Linux \
     start it with --enable-unsafe-webgpu --enable-features=Vulkan; Firefox 141+ has it on Windows \
     (elsewhere set dom.webgpu.enabled in about:config); Safari 26+";

/// Checks the browser and its WebGPU adapter, and creates the device.
///
/// # Errors
/// A sentence naming what is missing, or why the device could not be created.
pub async fn device() -> Result<WgpuSetupExisting, String> {
    let window = web_sys::window().ok_or("no browser window")?;
    if !window.is_secure_context() {
        return Err(
            "WebGPU needs a secure context: open the page over https:// or from 127.0.0.1 / localhost \
                    (scripts/web.sh serve)"
                .into(),
        );
    }
    let gpu =
        js_sys::Reflect::get(&window.navigator(), &JsValue::from_str("gpu")).unwrap_or(JsValue::UNDEFINED);
    if gpu.is_undefined() || gpu.is_null() {
        return Err(format!("this browser has no WebGPU (navigator.gpu is missing). {ENABLE_WEBGPU}"));
    }
    let mut descriptor = wgpu::InstanceDescriptor::new_without_display_handle();
    descriptor.backends = wgpu::Backends::BROWSER_WEBGPU;
    let instance = wgpu::Instance::new(descriptor);
    let adapter = instance
        .request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: false,
            compatible_surface: None,
            apply_limit_buckets: false,
        })
        .await
        .map_err(|err| {
            log::error!("request_adapter: {err}");
            format!("this browser's WebGPU offers no adapter (WebGPU is off, or the GPU is blocklisted). {ENABLE_WEBGPU}")
        })?;
    let info = adapter.get_info();
    log::info!("WebGPU adapter: {info:?}; limits: {:?}", adapter.limits());
    let missing = proxygi_passes::gpu::missing_requirements(adapter.features(), &adapter.limits());
    if !missing.is_empty() {
        return Err(format!(
            "the WebGPU adapter ({}) cannot run proxygi: it lacks {}",
            proxygi_passes::gpu::describe(&info),
            missing.join(", ")
        ));
    }
    let (device, queue) = adapter
        .request_device(&proxygi_passes::gpu::device_descriptor(&adapter))
        .await
        .map_err(|err| format!("creating the WebGPU device failed: {err}"))?;
    Ok(WgpuSetupExisting { instance, adapter, device, queue })
}
