//! The egui inspector: the live viewport of the PG07 pipeline on one shared wgpu device,
//! every intermediate buffer, the technique's parameters, the scene, timings, the SH
//! glyph of a pixel, and exports.
//!
//! [`run`] opens the window (eframe with the wgpu renderer, the device created with
//! `proxygi_passes::gpu`'s features and limits so egui and the passes share it).
//! [`InspectorApp`] is the whole UI; it draws into any `egui::Ui` given the wgpu render
//! state, so the kittest harness drives it without a window, and the web build
//! (`crates/web`) runs it in eframe's web runner.

pub mod app;
pub mod buffer_browser;
pub mod colormap;
// Native only: in a browser `crates/web` makes the device (`requirements.rs`).
#[cfg(not(target_arch = "wasm32"))]
pub mod device;
pub mod errors;
#[cfg(not(target_arch = "wasm32"))]
pub mod export;
#[cfg(not(target_arch = "wasm32"))]
pub mod file_browser;
#[cfg(target_arch = "wasm32")]
pub mod file_picker;
pub mod files;
pub mod frame;
#[cfg(not(target_arch = "wasm32"))]
pub mod frame_report;
pub mod glyph;
pub mod navigation;
pub mod orbit;
pub mod overlay;
pub mod parameters;
pub mod preview;
pub mod readback;
pub mod scene_panel;
#[cfg(not(target_arch = "wasm32"))]
pub mod screenshot;
pub mod settings;
pub mod texel_format;
pub mod timings;
pub mod viewport;
pub mod visualize;

use std::path::PathBuf;
#[cfg(not(target_arch = "wasm32"))]
use std::sync::{Arc, Mutex};

#[cfg(not(target_arch = "wasm32"))]
use anyhow::{anyhow, Context as _};

pub use app::InspectorApp;

/// What the command line asks of the inspector.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct InspectorOptions {
    /// Scene, glTF or OBJ file to open instead of the embedded default scene.
    pub scene: Option<PathBuf>,
    /// Save a PNG of the whole window here and exit.
    pub screenshot: Option<PathBuf>,
    /// Draw this many frames, then (after the screenshot, if any) exit.
    pub quit_after_frames: Option<u32>,
    /// Write what the frames cost against headless frames of the same settings here
    /// (JSON, [`frame_report`]) before exiting.
    pub frame_report: Option<PathBuf>,
    /// Without saved settings, choose the accumulation by a timed trial on this device
    /// (cached per adapter, `proxygi_passes::accumulation_trial`) instead of the library
    /// default.
    pub choose_accumulation: bool,
}

impl InspectorOptions {
    /// Whether this is an automated run (screenshot or frame limit): it neither reads nor
    /// writes the saved settings, so its output does not depend on earlier sessions.
    #[must_use]
    pub fn is_automated(&self) -> bool {
        self.screenshot.is_some() || self.quit_after_frames.is_some() || self.frame_report.is_some()
    }
}

/// Opens the inspector window and runs it until it is closed (or, with
/// `quit_after_frames`, until the frames are drawn and the screenshot is saved).
///
/// # Errors
/// When no suitable GPU exists, the window cannot be created, the scene given for an
/// automated run cannot be loaded, or the screenshot cannot be written.
#[cfg(not(target_arch = "wasm32"))]
pub fn run(options: InspectorOptions) -> anyhow::Result<()> {
    let outcome: Arc<Mutex<Option<anyhow::Result<()>>>> = Arc::new(Mutex::new(None));
    let startup_scene = scene_panel::startup_scene(&options)?;
    let native_options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("proxygi inspector")
            .with_app_id("proxygi")
            .with_inner_size([1480.0, 900.0]),
        wgpu_options: device::wgpu_configuration(),
        persist_window: !options.is_automated(),
        ..Default::default()
    };
    let app_outcome = Arc::clone(&outcome);
    let app_options = options.clone();
    eframe::run_native(
        "proxygi",
        native_options,
        Box::new(move |cc| {
            let render_state = cc
                .wgpu_render_state
                .clone()
                .ok_or_else(|| anyhow!("eframe started without the wgpu renderer"))?;
            let storage = if app_options.is_automated() { None } else { cc.storage };
            let app = InspectorApp::new(render_state, storage, &app_options, startup_scene, app_outcome)?;
            Ok(Box::new(app))
        }),
    )
    .map_err(|e| anyhow!("the inspector window failed: {e}"))?;
    let result = outcome.lock().map_err(|_| anyhow!("the inspector panicked"))?.take();
    match (result, &options.screenshot) {
        (Some(result), _) => result,
        (None, Some(path)) => Err(anyhow!("the window closed before the screenshot was taken"))
            .context(path.display().to_string()),
        (None, None) => Ok(()),
    }
}
