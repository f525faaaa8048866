//! GPU frames for the evaluation: one frame of the image-space renderer read back as layers,
//! and GPU timings over repeated frames of several subjects in turn (warm-up rounds first,
//! then per-pass timestamp times of each timed round; min and median of the frame total).
//!
//! A frame's GPU time is the sum of its passes' timestamp intervals (`PassTimer`): what the
//! GPU spends inside the passes, without CPU encoding or idle gaps between them. Its wall
//! time runs from the start of encoding to the moment the frame's timestamps are read back
//! (the GPU is idle then): CPU encoding and submission included. On lavapipe the timestamps of
//! compute passes miss the compute work (measured: shading 60,000 vertices against 33 proxies
//! adds about 250 ms of wall time and nothing to its pass's timestamps), so comparisons that
//! involve compute passes need the wall time there.
//!
//! Besides whole frames, [`AccumulationSubject`] times the proxy accumulation alone (raster
//! splatting or tiled compute into the coarse samples) on receivers rasterized once.

use std::time::Instant;

use anyhow::Context;
use proxygi_core::ShadingTables;
use proxygi_passes::accumulate::{Accumulation, AccumulationFrame, AccumulationMode, ProxyAccumulation};
use proxygi_passes::composite::{CompositeFrame, CompositeSettings, CompositeTargets, EnvironmentTexture};
use proxygi_passes::renderer::{RenderSettings, Renderer};
pub use proxygi_passes::timing::median;
use proxygi_passes::timing::PassTimer;
use proxygi_passes::vertex_baseline::VertexBaseline;
use proxygi_passes::view::FrameView;
use proxygi_passes::{Capture, Gpu};
use proxygi_scene::layers::FrameLayers;
use proxygi_scene::{Camera, Scene, ScenePose};
use serde::Serialize;

/// Per-pass and whole-frame GPU times of repeated frames.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FrameTiming {
    /// Median milliseconds of each pass, in pass order.
    pub passes_ms: Vec<(String, f64)>,
    /// Fastest frame, milliseconds.
    pub frame_ms_min: f64,
    /// Median frame, milliseconds.
    pub frame_ms_median: f64,
    /// Fastest frame by wall time (encode, submit, wait), milliseconds.
    pub wall_ms_min: f64,
    /// Median frame by wall time, milliseconds.
    pub wall_ms_median: f64,
    /// Frames timed (after warm-up).
    pub frames: usize,
}

/// How many frames to discard and to time.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Repetitions {
    pub warmup: u32,
    pub timed: u32,
}

/// Folds the per-frame pass times and wall times into a [`FrameTiming`].
fn summarize(frames: &[Vec<(String, f64)>], wall: &[f64]) -> FrameTiming {
    let totals: Vec<f64> = frames.iter().map(|f| f.iter().map(|(_, ms)| ms).sum()).collect();
    let mut names: Vec<String> = Vec::new();
    for frame in frames {
        for (name, _) in frame {
            if !names.contains(name) {
                names.push(name.clone());
            }
        }
    }
    let passes_ms = names
        .into_iter()
        .map(|name| {
            let times: Vec<f64> =
                frames.iter().map(|f| f.iter().filter(|(n, _)| *n == name).map(|(_, ms)| ms).sum()).collect();
            let m = median(&times);
            (name, m)
        })
        .collect();
    FrameTiming {
        passes_ms,
        frame_ms_min: totals.iter().copied().fold(f64::INFINITY, f64::min),
        frame_ms_median: median(&totals),
        wall_ms_min: wall.iter().copied().fold(f64::INFINITY, f64::min),
        wall_ms_median: median(wall),
        frames: frames.len(),
    }
}

/// Something that renders one frame and returns its per-pass GPU times once the GPU is done.
pub trait TimedSubject {
    /// Renders and submits one frame, then blocks until its timestamps are read.
    ///
    /// # Errors
    /// The frame fails.
    fn frame(&mut self, gpu: &Gpu) -> anyhow::Result<Vec<(String, f64)>>;
}

/// The image-space renderer drawing a fixed pose through the scene camera.
pub struct ImageSpaceSubject<'a> {
    pub renderer: Renderer,
    pub scene: &'a Scene,
    pub pose: ScenePose,
}

impl<'a> ImageSpaceSubject<'a> {
    /// A renderer for `scene` at its own time with `settings`.
    ///
    /// # Errors
    /// Renderer creation fails.
    pub fn new(gpu: &Gpu, scene: &'a Scene, settings: &RenderSettings) -> anyhow::Result<Self> {
        let renderer =
            Renderer::new(&gpu.device, &gpu.queue, scene, settings).context("creating the renderer")?;
        Ok(Self { renderer, scene, pose: scene.pose_at(scene.time) })
    }

    /// Renders one more frame with capture on (timed frames write only the final image) and
    /// reads its layers back.
    ///
    /// # Errors
    /// The frame or the read-back fails.
    pub fn read_layers(&mut self, gpu: &Gpu) -> anyhow::Result<FrameLayers> {
        let layers = capture(gpu, &mut self.renderer, &self.pose, &self.scene.camera);
        self.renderer.set_capture(Capture::Off);
        layers
    }
}

impl TimedSubject for ImageSpaceSubject<'_> {
    fn frame(&mut self, gpu: &Gpu) -> anyhow::Result<Vec<(String, f64)>> {
        self.renderer
            .render(&gpu.device, &gpu.queue, &self.pose, &self.scene.camera)
            .context("rendering a timed frame")?;
        Ok(self.renderer.wait_timings(&gpu.device))
    }
}

/// The vertex baseline shading a fixed pose's proxies through a fixed view.
pub struct VertexSubject {
    pub baseline: VertexBaseline,
    pub pose: ScenePose,
    pub view: FrameView,
}

impl TimedSubject for VertexSubject {
    fn frame(&mut self, gpu: &Gpu) -> anyhow::Result<Vec<(String, f64)>> {
        self.baseline
            .render(&gpu.device, &gpu.queue, &self.pose.proxies, &self.view)
            .context("rendering a vertex-baseline frame")?;
        Ok(self.baseline.wait_timings(&gpu.device))
    }
}

/// A scene's receivers rasterized once (one frame of a renderer), and what an accumulation
/// frame reads beside them, for [`AccumulationSubject`]s to accumulate into again and again.
pub struct ReceiverSnapshot {
    renderer: Renderer,
    settings: RenderSettings,
    pose: ScenePose,
    view: FrameView,
    environment: EnvironmentTexture,
    targets: CompositeTargets,
    composite: CompositeSettings,
}

impl ReceiverSnapshot {
    /// Renders one frame of `scene` at its own time with `settings` and keeps its receivers.
    ///
    /// # Errors
    /// Renderer creation, the camera or the frame fails.
    pub fn new(gpu: &Gpu, scene: &Scene, settings: &RenderSettings) -> anyhow::Result<Self> {
        let (device, queue) = (&gpu.device, &gpu.queue);
        let mut renderer = Renderer::new(device, queue, scene, settings).context("creating the renderer")?;
        let pose = scene.pose_at(scene.time);
        renderer.render(device, queue, &pose, &scene.camera).context("rasterizing the receivers")?;
        renderer.wait_timings(device);
        Ok(Self {
            view: FrameView::new(&scene.camera, settings.size()).context("the scene camera")?,
            environment: EnvironmentTexture::new(device, queue, &scene.environment),
            targets: CompositeTargets::new(device, settings.size()),
            composite: settings.composite(),
            renderer,
            settings: *settings,
            pose,
        })
    }

    /// The proxies accumulated.
    #[must_use]
    pub fn proxies(&self) -> usize {
        self.pose.proxies.len()
    }

    /// The settings of the frame the receivers come from.
    #[must_use]
    pub fn settings(&self) -> &RenderSettings {
        &self.settings
    }
}

/// The accumulation passes alone ([`ProxyAccumulation::encode_coarse`]: the raster splats,
/// exponentiation and coarse shading, or the tiled pass) into a snapshot's receivers: a frame
/// encodes them, submits, and waits for their timestamps.
pub struct AccumulationSubject<'s> {
    snapshot: &'s ReceiverSnapshot,
    accumulation: ProxyAccumulation,
    timer: PassTimer,
}

impl<'s> AccumulationSubject<'s> {
    /// `method` accumulating into `snapshot`'s receivers with its settings' parameters;
    /// `tables` are the unclamped shading tables (`proxygi_tables::generate`).
    #[must_use]
    pub fn new(
        gpu: &Gpu,
        snapshot: &'s ReceiverSnapshot,
        tables: &ShadingTables,
        method: Accumulation,
    ) -> Self {
        let (device, queue) = (&gpu.device, &gpu.queue);
        let settings = &snapshot.settings;
        let mut accumulation = ProxyAccumulation::new(device, queue, tables);
        let renderer = &snapshot.renderer;
        accumulation.resize(device, renderer.coarse_receivers().size, renderer.display_receivers().size);
        let mode = AccumulationMode {
            accumulation: method,
            ..AccumulationMode::new(settings.upsample, settings.fallback)
        };
        accumulation.set_params(device, queue, &settings.params, renderer.lighting(), &mode);
        Self { snapshot, accumulation, timer: PassTimer::new(device, queue) }
    }
}

impl TimedSubject for AccumulationSubject<'_> {
    fn frame(&mut self, gpu: &Gpu) -> anyhow::Result<Vec<(String, f64)>> {
        let (device, queue) = (&gpu.device, &gpu.queue);
        let s = self.snapshot;
        let frame = AccumulationFrame {
            coarse: s.renderer.coarse_receivers(),
            display: s.renderer.display_receivers(),
            proxies: &s.pose.proxies,
            planes: s.renderer.blocking_planes(),
            composite: CompositeFrame {
                view: &s.view,
                environment: &s.environment,
                sh: s.renderer.lighting().sh(),
                settings: &s.composite,
                targets: &s.targets,
            },
        };
        let mut encoder = device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("bench::accumulation") });
        self.accumulation
            .encode_coarse(device, queue, &mut encoder, &frame, &mut self.timer)
            .context("encoding the accumulation passes")?;
        self.timer.resolve(&mut encoder);
        queue.submit([encoder.finish()]);
        Ok(self.timer.read_ms(device))
    }
}

/// Times several subjects frame by frame in turn (round robin: warm-up rounds, then timed
/// rounds), so that whatever else loads the machine while they run weighs on all of them
/// alike. One [`FrameTiming`] per subject, in order.
///
/// # Errors
/// A frame fails, or the device records no timestamps.
pub fn time_interleaved(
    gpu: &Gpu,
    subjects: &mut [&mut dyn TimedSubject],
    reps: Repetitions,
) -> anyhow::Result<Vec<FrameTiming>> {
    let mut frames: Vec<Vec<Vec<(String, f64)>>> = vec![Vec::new(); subjects.len()];
    let mut wall: Vec<Vec<f64>> = vec![Vec::new(); subjects.len()];
    for round in 0..reps.warmup + reps.timed {
        for (k, subject) in subjects.iter_mut().enumerate() {
            let start = Instant::now();
            let times = subject.frame(gpu)?;
            if round >= reps.warmup {
                anyhow::ensure!(!times.is_empty(), "the device recorded no GPU timestamps (TIMESTAMP_QUERY)");
                frames[k].push(times);
                wall[k].push(start.elapsed().as_secs_f64() * 1e3);
            }
        }
    }
    Ok(frames.iter().zip(&wall).map(|(f, w)| summarize(f, w)).collect())
}

/// One image-space frame of `scene` at `time` with `settings`: its layers, its tone-mapped
/// sRGB image (RGB, row 0 at the top) and its pass times.
pub struct RenderedFrame {
    pub layers: FrameLayers,
    pub rgb8: Vec<u8>,
    pub timings: Vec<(String, f64)>,
    /// The receiver samples the frame shaded, over every level of the pyramid.
    pub samples_shaded: u64,
}

/// Renders one captured frame of `pose` with `renderer` and reads every layer back: what
/// each comparison of the evaluation starts from.
///
/// # Errors
/// The frame or the read-back fails.
pub fn capture(
    gpu: &Gpu,
    renderer: &mut Renderer,
    pose: &ScenePose,
    camera: &Camera,
) -> anyhow::Result<FrameLayers> {
    let (device, queue) = (&gpu.device, &gpu.queue);
    renderer.set_capture(Capture::Layers);
    renderer.render(device, queue, pose, camera).context("rendering a captured frame")?;
    renderer.wait_timings(device);
    renderer.read_layers(device, queue).context("reading the frame's layers")
}

/// Renders one frame with a fresh renderer.
///
/// # Errors
/// Renderer creation, the frame or the read-back fails.
pub fn render_frame(
    gpu: &Gpu,
    scene: &Scene,
    time: f32,
    settings: &RenderSettings,
) -> anyhow::Result<RenderedFrame> {
    let (device, queue) = (&gpu.device, &gpu.queue);
    let mut renderer = Renderer::new(device, queue, scene, settings).context("creating the renderer")?;
    let layers = capture(gpu, &mut renderer, &scene.pose_at(time), &scene.camera)?;
    let timings = renderer.timings();
    let rgba = renderer.read_rgba8(device, queue).context("reading the frame's image")?;
    let rgb8 = rgba.chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect();
    let samples_shaded =
        renderer.samples_shaded(device, queue).context("reading the samples shaded")?.total();
    Ok(RenderedFrame { layers, rgb8, timings, samples_shaded })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn medians_and_summaries() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[4.0, 1.0, 2.0, 3.0]), 2.5);
        assert!(median(&[]).is_nan());
        let f = |a: f64, b: f64| vec![("a".to_owned(), a), ("b".to_owned(), b)];
        let t = summarize(&[f(1.0, 2.0), f(3.0, 1.0), f(2.0, 5.0)], &[9.0, 7.0, 8.0]);
        assert_eq!(t.passes_ms, vec![("a".to_owned(), 2.0), ("b".to_owned(), 2.0)]);
        assert_eq!(t.frame_ms_min, 3.0);
        assert_eq!(t.frame_ms_median, 4.0);
        assert_eq!((t.wall_ms_min, t.wall_ms_median), (7.0, 8.0));
        assert_eq!(t.frames, 3);
    }
}
