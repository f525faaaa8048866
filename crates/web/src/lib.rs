//! proxygi's inspector in a browser: the same [`InspectorApp`] as the native window, run by
//! eframe's web runner on the browser's WebGPU (`scripts/web.sh` builds the static site).
//!
//! Before the runner starts, [`requirements::device`] asks the browser for an adapter,
//! names whatever WebGPU, feature or limit is missing, and creates the device. The
//! [`page`] shows every failure (a missing requirement, a GPU error, a lost device, a
//! panic) as a message and in `<body data-error>`, and keeps `<body data-frames>` (frames
//! drawn) and what the inspector shows (`WebApp::report_state`) up to date. With `?render=WxH` the page first
//! renders the default scene's final image offscreen at that size ([`offscreen`]), for the
//! tests' comparison with the native build on another WebGPU implementation.
//!
//! The crate is empty outside wasm32.
#![cfg(target_arch = "wasm32")]

mod offscreen;
mod page;
mod requirements;

use eframe::egui_wgpu::{RenderState, WgpuConfiguration, WgpuSetup};
use proxygi_inspector::InspectorApp;
use wasm_bindgen::prelude::wasm_bindgen;

use offscreen::Offscreen;

/// The wasm module's entry point (wasm-bindgen calls it when the page loads the module).
#[wasm_bindgen(start)]
pub fn start() {
    page::install_panic_hook();
    // A second logger cannot be installed; the first one stays.
    let _ = eframe::WebLogger::init(log::LevelFilter::Info);
    wasm_bindgen_futures::spawn_local(async {
        if let Err(message) = run().await {
            page::fatal(&message);
        }
    });
}

/// Checks the browser, then starts the inspector on the page's canvas.
async fn run() -> Result<(), String> {
    let canvas = page::canvas()?;
    let render = page::query("render").map(|size| offscreen::parse_size(&size)).transpose()?;
    let reps = page::query("reps").map_or(Ok(offscreen::DEFAULT_REPS), |n| {
        n.parse::<u32>().ok().filter(|&n| n >= 1).ok_or(format!("?reps={n}: expected a whole number >= 1"))
    })?;
    let setup = requirements::device().await?;
    let wgpu_options = WgpuConfiguration { wgpu_setup: WgpuSetup::Existing(setup), ..Default::default() };
    let options = eframe::WebOptions { wgpu_options, ..Default::default() };
    let runner = eframe::WebRunner::new();
    runner
        .start(
            canvas,
            options,
            Box::new(move |cc| {
                let gpu = cc.wgpu_render_state.clone().ok_or("eframe started without the wgpu renderer")?;
                let app = WebApp::new(gpu, cc.storage, render.map(|size| Offscreen::new(size, reps)))?;
                Ok(Box::new(app))
            }),
        )
        .await
        .map_err(|err| format!("the inspector could not start: {}", page::describe_js(&err)))
}

/// The inspector, plus what the page reports around it.
struct WebApp {
    inspector: InspectorApp,
    gpu: RenderState,
    frames: u64,
    offscreen: Option<Offscreen>,
}

impl WebApp {
    fn new(
        gpu: RenderState,
        storage: Option<&dyn eframe::Storage>,
        offscreen: Option<Offscreen>,
    ) -> anyhow::Result<Self> {
        // Everything the native build computes at startup is computed here too (the
        // shading tables, the default scene and its proxies, the pipelines): measured in
        // Chromium, it takes well under a second, so nothing is precomputed at build time.
        let start = web_time::Instant::now();
        let inspector = InspectorApp::in_browser(gpu.clone(), storage)?;
        log::info!("the inspector started in {:.0} ms", start.elapsed().as_secs_f64() * 1e3);
        // After the inspector's own (logging) handler: the page shows GPU errors.
        page::install_gpu_error_handler(&gpu.device);
        log::info!("proxygi on {}", proxygi_passes::gpu::describe(&gpu.adapter.get_info()));
        Ok(Self { inspector, gpu, frames: 0, offscreen })
    }
}

impl WebApp {
    /// What the inspector shows, on `<body>` for scripts and tests: `data-scene` (the scene's
    /// name), `data-environment` (the environment file's name, empty for the scene's own
    /// lighting), `data-picked` (the receiver texel whose `O_p` the SH glyph read back, once
    /// it arrived) and `data-problems` (the number of problems in the error banner, with the
    /// latest in `data-problem`).
    fn report_state(&self) {
        page::set_data("scene", &self.inspector.scene().name);
        let environment = self.inspector.environment_file().and_then(|p| p.file_name());
        page::set_data(
            "environment",
            &environment.map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
        );
        match self.inspector.picked_sh() {
            Some((_, (x, y))) => page::set_data("picked", &format!("{x},{y}")),
            None => page::remove_data("picked"),
        }
        let problems = self.inspector.errors().problems();
        page::set_data("problems", &problems.len().to_string());
        match problems.last() {
            Some(p) => {
                let path = p.path.as_ref().map_or_else(String::new, |path| format!(" {}", path.display()));
                page::set_data("problem", &format!("{}{path}: {}", p.action, p.message));
            }
            None => page::remove_data("problem"),
        }
    }
}

impl eframe::App for WebApp {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        let (device, queue) = (&self.gpu.device, &self.gpu.queue);
        let rendering = self.offscreen.as_mut().is_some_and(|offscreen| offscreen.step(device, queue));
        if rendering {
            // The inspector waits, so that the offscreen frames are timed alone on the GPU.
            ui.centered_and_justified(|ui| ui.heading("Rendering the default scene offscreen (?render)…"));
            ui.ctx().request_repaint();
        } else {
            eframe::App::ui(&mut self.inspector, ui, frame);
        }
        self.frames += 1;
        page::set_frames(self.frames);
        self.report_state();
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        eframe::App::save(&mut self.inspector, storage);
    }
}
