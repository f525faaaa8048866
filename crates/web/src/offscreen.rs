//! `?render=WxH`: the default scene's final image rendered offscreen at a fixed size, as
//! `proxygi render --width W --height H` renders it natively, for the tests' comparison of
//! two WebGPU implementations (the browser's and lavapipe). The frame is rendered `reps`
//! times after a warm-up (which compiles the pipelines); each is timed from submission to
//! the queue's report that its work is done. Results go on `<body>`: `data-render-ms` (the
//! median), then `data-render` (the image as a PNG data URL). Nothing blocks: the read-back
//! arrives through `map_async` while the inspector keeps drawing.

use std::sync::{Arc, Mutex, PoisonError};

use glam::UVec2;
use proxygi_passes::readback::TextureCopy;
use proxygi_passes::renderer::{RenderSettings, Renderer};
use proxygi_scene::Scene;
use web_time::Instant;

use crate::page;

/// Timed frames after the warm-up, unless `?reps=N` says otherwise.
pub const DEFAULT_REPS: u32 = 3;

/// `proxygi render`'s receiver scale (its `--receiver-scale` default).
const RECEIVER_SCALE: u32 = 4;

/// A callback's result, shared with it (wgpu's callbacks are `Send`).
type Slot<T> = Arc<Mutex<Option<T>>>;

/// Where the offscreen render is.
enum Stage {
    /// Not started.
    Start,
    /// A frame is on the GPU; `rep` 0 is the warm-up.
    Rendering { rep: u32, submitted: Instant, done: Slot<Instant> },
    /// The final image is being mapped.
    Reading { copy: TextureCopy, mapped: Slot<Result<(), wgpu::BufferAsyncError>> },
    /// Finished (or failed, reported on the page).
    Done,
}

/// The offscreen render of `?render=WxH`.
pub struct Offscreen {
    size: UVec2,
    reps: u32,
    scene: Scene,
    renderer: Option<Renderer>,
    stage: Stage,
    times_ms: Vec<f64>,
}

/// Parses `WxH` (both at least 1).
///
/// # Errors
/// A message naming the parameter.
pub fn parse_size(text: &str) -> Result<UVec2, String> {
    let parsed = text.split_once('x').and_then(|(w, h)| Some(UVec2::new(w.parse().ok()?, h.parse().ok()?)));
    parsed
        .filter(|s| s.min_element() >= 1)
        .ok_or_else(|| format!("?render={text}: expected WIDTHxHEIGHT, e.g. 256x256"))
}

impl Offscreen {
    pub fn new(size: UVec2, reps: u32) -> Self {
        Self {
            size,
            reps,
            scene: Scene::default_scene(),
            renderer: None,
            stage: Stage::Start,
            times_ms: Vec::new(),
        }
    }

    /// Advances the render; returns whether it is still under way (the caller keeps
    /// drawing frames so the browser delivers the callbacks).
    pub fn step(&mut self, device: &wgpu::Device, queue: &wgpu::Queue) -> bool {
        match self.advance(device, queue) {
            Ok(busy) => busy,
            Err(message) => {
                page::error(&format!("the offscreen render failed: {message}"));
                self.stage = Stage::Done;
                false
            }
        }
    }

    fn advance(&mut self, device: &wgpu::Device, queue: &wgpu::Queue) -> Result<bool, String> {
        match &self.stage {
            Stage::Start => {
                let settings = RenderSettings {
                    width: self.size.x,
                    height: self.size.y,
                    receiver_scale: RECEIVER_SCALE,
                    ..RenderSettings::default()
                };
                let renderer =
                    Renderer::new(device, queue, &self.scene, &settings).map_err(|e| e.to_string())?;
                self.renderer = Some(renderer);
                self.stage = self.render(device, queue, 0)?;
            }
            Stage::Rendering { rep, submitted, done } => {
                let Some(finished) = *done.lock().unwrap_or_else(PoisonError::into_inner) else {
                    return Ok(true);
                };
                let (rep, submitted) = (*rep, *submitted);
                if rep > 0 {
                    self.times_ms.push(finished.duration_since(submitted).as_secs_f64() * 1e3);
                }
                self.stage = if rep < self.reps {
                    self.render(device, queue, rep + 1)?
                } else {
                    self.read(device, queue)?
                };
            }
            Stage::Reading { copy, mapped } => {
                let Some(result) = mapped.lock().unwrap_or_else(PoisonError::into_inner).take() else {
                    return Ok(true);
                };
                result.map_err(|e| format!("mapping the final image: {e}"))?;
                let bytes = copy.buffer.slice(..).get_mapped_range().map_err(|e| e.to_string())?.to_vec();
                let rgba = copy.unpack(&bytes);
                copy.buffer.unmap();
                self.publish(&rgba)?;
                self.stage = Stage::Done;
            }
            Stage::Done => return Ok(false),
        }
        Ok(true)
    }

    /// Renders the default scene at its own time and camera; `rep` 0 is the warm-up.
    fn render(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, rep: u32) -> Result<Stage, String> {
        let renderer = self.renderer.as_mut().ok_or("no renderer")?;
        let pose = self.scene.pose_at(self.scene.time);
        let submitted = Instant::now();
        renderer.render(device, queue, &pose, &self.scene.camera).map_err(|e| e.to_string())?;
        let done: Slot<Instant> = Arc::default();
        let slot = Arc::clone(&done);
        queue.on_submitted_work_done(move || {
            *slot.lock().unwrap_or_else(PoisonError::into_inner) = Some(Instant::now());
        });
        Ok(Stage::Rendering { rep, submitted, done })
    }

    /// Copies the final image into a buffer and starts mapping it.
    fn read(&self, device: &wgpu::Device, queue: &wgpu::Queue) -> Result<Stage, String> {
        let renderer = self.renderer.as_ref().ok_or("no renderer")?;
        let mut encoder = device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("offscreen::readback") });
        let copy = TextureCopy::encode(device, &mut encoder, renderer.final_texture(), "the final image")
            .map_err(|e| e.to_string())?;
        queue.submit([encoder.finish()]);
        let mapped: Slot<Result<(), wgpu::BufferAsyncError>> = Arc::default();
        let slot = Arc::clone(&mapped);
        copy.buffer.slice(..).map_async(wgpu::MapMode::Read, move |result| {
            *slot.lock().unwrap_or_else(PoisonError::into_inner) = Some(result);
        });
        Ok(Stage::Reading { copy, mapped })
    }

    /// Puts the median frame time and the PNG on the page.
    fn publish(&mut self, rgba: &[u8]) -> Result<(), String> {
        use image::ImageEncoder as _;
        self.times_ms.sort_by(f64::total_cmp);
        let median = self.times_ms.get(self.times_ms.len() / 2).copied().unwrap_or(f64::NAN);
        log::info!("offscreen {}x{}: frame times {:?} ms", self.size.x, self.size.y, self.times_ms);
        page::set_data("render-ms", &format!("{median:.2}"));
        let mut png = Vec::new();
        image::codecs::png::PngEncoder::new(&mut png)
            .write_image(rgba, self.size.x, self.size.y, image::ExtendedColorType::Rgba8)
            .map_err(|e| format!("encoding the PNG: {e}"))?;
        page::set_data("render", &format!("data:image/png;base64,{}", base64::encode(&png)));
        Ok(())
    }
}
