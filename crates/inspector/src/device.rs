//! One wgpu device for egui and the passes: eframe (and the kittest harness) create the
//! device with the passes' features and limits (`proxygi_passes::gpu`), choosing an
//! adapter that can run them.

use std::sync::Arc;

use eframe::egui_wgpu::{self, WgpuSetup, WgpuSetupCreateNew};
use proxygi_passes::gpu;

/// Ranks adapters: real GPUs before software ones.
fn preference(adapter: &wgpu::Adapter) -> u8 {
    match adapter.get_info().device_type {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu | wgpu::DeviceType::Other => 2,
        wgpu::DeviceType::Cpu => 3,
    }
}

/// Picks the most preferred adapter that passes [`gpu::check_adapter`] (and can present
/// to `surface`, when given); the error lists why each adapter was rejected.
///
/// # Errors
/// When no adapter qualifies.
pub fn select_adapter(
    adapters: &[wgpu::Adapter],
    surface: Option<&wgpu::Surface<'_>>,
) -> Result<wgpu::Adapter, String> {
    let mut rejected = Vec::new();
    let mut usable: Vec<&wgpu::Adapter> = Vec::new();
    for adapter in adapters {
        if surface.is_some_and(|s| !adapter.is_surface_supported(s)) {
            rejected.push(format!("{} cannot present to the window", gpu::describe(&adapter.get_info())));
            continue;
        }
        match gpu::check_adapter(adapter) {
            Ok(()) => usable.push(adapter),
            Err(e) => rejected.push(e.to_string()),
        }
    }
    usable.sort_by_key(|a| preference(a));
    usable.first().map(|a| (*a).clone()).ok_or_else(|| {
        if rejected.is_empty() {
            gpu::GpuError::NoAdapter("no adapter enumerated".into()).to_string()
        } else {
            rejected.join("; ")
        }
    })
}

/// The wgpu setup for eframe and egui_kittest: backends and flags from the environment
/// (`WGPU_BACKEND`), the adapter from [`select_adapter`], the device from
/// [`gpu::device_descriptor`].
#[must_use]
pub fn wgpu_setup() -> WgpuSetup {
    let mut setup = WgpuSetupCreateNew::without_display_handle();
    setup.native_adapter_selector = Some(Arc::new(select_adapter));
    setup.device_descriptor = Arc::new(gpu::device_descriptor);
    WgpuSetup::CreateNew(setup)
}

/// eframe's wgpu configuration with [`wgpu_setup`].
#[must_use]
pub fn wgpu_configuration() -> egui_wgpu::WgpuConfiguration {
    egui_wgpu::WgpuConfiguration { wgpu_setup: wgpu_setup(), ..Default::default() }
}
