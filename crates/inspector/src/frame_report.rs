//! `--frame-report FILE` (with `--quit-after-frames`): what the inspector's frames cost
//! against the same renderer drawing the same frames headless, in the same run.
//!
//! Every inspector frame that renders is followed by one headless frame: the main
//! renderer draws the same scene, pose, camera, settings and viewport size again, with no
//! visualize pass and no UI, and the wall time from its submission to the GPU going idle
//! is taken (after waiting for the inspector's own work to drain, which stays the
//! inspector's). The headless frame's time is taken out of the inspector's frame interval,
//! so `frame_ms_median / headless_ms_median` is what the UI, the visualize pass, captures
//! and read-backs add to a frame: the hidden work issue 23 names.
//!
//! The JSON holds `viewport` (`width`, `height`), `settings` (the renderer's), `frames`
//! (how many inspector frames were timed), `frame_ms_median`, `headless_ms_median`,
//! `passes_ms` (per pass, the median over the frames of the GPU timestamps the timings panel
//! shows, the inspector's visualize pass included) and `accounted_ms`, their sum.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context as _;
use proxygi_passes::renderer::{RenderSettings, Renderer};
use proxygi_passes::Capture;
use proxygi_scene::{Camera, ScenePose};
use serde::Serialize;

/// The viewport's size in pixels.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Viewport {
    /// Pixels across.
    pub width: u32,
    /// Pixels down.
    pub height: u32,
}

/// The report written at the end of the run.
#[derive(Clone, Debug, Serialize)]
pub struct FrameReport {
    /// The machine (on lavapipe its CPU sets the timings).
    pub host: proxygi_passes::host::Host,
    /// The viewport of the last timed frame.
    pub viewport: Viewport,
    /// The renderer's settings of the last timed frame.
    pub settings: RenderSettings,
    /// Inspector frames timed.
    pub frames: usize,
    /// Median wall time of an inspector frame (the interval between frames, less the
    /// interleaved headless frame), milliseconds.
    pub frame_ms_median: f64,
    /// Median wall time of a headless frame of the same settings, milliseconds.
    pub headless_ms_median: f64,
    /// Per pass, the median GPU time over the frames, milliseconds.
    pub passes_ms: BTreeMap<String, f64>,
    /// The sum of `passes_ms`.
    pub accounted_ms: f64,
}

/// Collects the samples of a run with `--frame-report`.
#[derive(Debug)]
pub struct FrameReporter {
    path: PathBuf,
    frame_ms: Vec<f64>,
    headless_ms: Vec<f64>,
    passes: BTreeMap<String, Vec<f64>>,
    last: Option<(Viewport, RenderSettings)>,
}

/// The median of `values` (0 for none).
fn median(values: &[f64]) -> f64 {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    match sorted.len() {
        0 => 0.0,
        n if n % 2 == 1 => sorted[n / 2],
        n => 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]),
    }
}

impl FrameReporter {
    /// A reporter that writes to `path`.
    #[must_use]
    pub fn new(path: PathBuf) -> Self {
        Self { path, frame_ms: Vec::new(), headless_ms: Vec::new(), passes: BTreeMap::new(), last: None }
    }

    /// Records one inspector frame that rendered: its interval `frame_ms` (headless time
    /// already taken out) and the GPU `passes` the timings panel shows for it.
    pub fn record_frame(&mut self, frame_ms: f64, passes: &[(String, f64)]) {
        self.frame_ms.push(frame_ms);
        for (name, ms) in passes {
            self.passes.entry(name.clone()).or_default().push(*ms);
        }
    }

    /// Renders the frame `renderer` last drew again, headless: capture off, no visualize,
    /// no UI. Waits for the GPU to go idle first (the inspector's own work), then times
    /// submission to idle; returns the milliseconds spent in all, to be taken out of the
    /// inspector's next frame interval.
    ///
    /// # Errors
    /// The renderer's, for the frame.
    pub fn headless_frame(
        &mut self,
        (device, queue): (&wgpu::Device, &wgpu::Queue),
        renderer: &mut Renderer,
        (pose, camera): (&ScenePose, &Camera),
    ) -> anyhow::Result<f64> {
        let spent = Instant::now();
        let _ = device.poll(wgpu::PollType::wait_indefinitely());
        let capture = renderer.captured();
        renderer.set_capture(Capture::Off);
        let start = Instant::now();
        let rendered = renderer.render(device, queue, pose, camera);
        let _ = device.poll(wgpu::PollType::wait_indefinitely());
        let ms = start.elapsed().as_secs_f64() * 1e3;
        renderer.set_capture(capture);
        rendered.context("the headless frame of --frame-report")?;
        self.headless_ms.push(ms);
        let size = renderer.settings().size();
        self.last = Some((Viewport { width: size.x, height: size.y }, *renderer.settings()));
        Ok(spent.elapsed().as_secs_f64() * 1e3)
    }

    /// The report so far; `None` before any frame was timed.
    #[must_use]
    pub fn report(&self) -> Option<FrameReport> {
        let (viewport, settings) = self.last?;
        let passes_ms: BTreeMap<String, f64> =
            self.passes.iter().map(|(name, ms)| (name.clone(), median(ms))).collect();
        Some(FrameReport {
            host: proxygi_passes::host::Host::current(),
            viewport,
            settings,
            frames: self.frame_ms.len(),
            frame_ms_median: median(&self.frame_ms),
            headless_ms_median: median(&self.headless_ms),
            accounted_ms: passes_ms.values().sum(),
            passes_ms,
        })
    }

    /// Writes the report as JSON (whole or not at all: a temporary file renamed).
    ///
    /// # Errors
    /// When no frame was timed, or the file cannot be written.
    pub fn write(&self) -> anyhow::Result<()> {
        let report = self.report().context("no frame rendered to report on")?;
        write_json(&self.path, &report).with_context(|| format!("writing {}", self.path.display()))
    }
}

fn write_json(path: &Path, report: &FrameReport) -> anyhow::Result<()> {
    let temp = path.with_extension("json.part");
    std::fs::write(&temp, serde_json::to_string_pretty(report)? + "\n")?;
    std::fs::rename(&temp, path)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn medians_and_sums() {
        assert_eq!(median(&[]), 0.0);
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[4.0, 1.0, 3.0, 2.0]), 2.5);
        let mut r = FrameReporter::new(PathBuf::from("unused.json"));
        assert!(r.report().is_none());
        r.record_frame(10.0, &[("a".to_owned(), 2.0), ("b".to_owned(), 3.0)]);
        r.record_frame(12.0, &[("a".to_owned(), 4.0), ("b".to_owned(), 5.0)]);
        r.headless_ms = vec![8.0, 9.0];
        r.last = Some((Viewport { width: 3, height: 2 }, RenderSettings::default()));
        let report = r.report().unwrap();
        assert_eq!((report.frames, report.frame_ms_median, report.headless_ms_median), (2, 11.0, 8.5));
        assert_eq!(report.passes_ms["a"], 3.0);
        assert_eq!(report.accounted_ms, 7.0);
    }

    /// The file holds every field the issue names, whole (no `.part` left behind); with no
    /// frame timed nothing is written and the error says so.
    #[test]
    fn writes_the_report_whole_or_not_at_all() {
        let dir = std::env::temp_dir().join(format!("proxygi-frame-report-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("report.json");
        let mut r = FrameReporter::new(path.clone());
        let error = r.write().unwrap_err().to_string();
        assert!(error.contains("no frame"), "{error}");
        assert!(!path.exists());
        r.record_frame(10.0, &[("a".to_owned(), 2.0)]);
        r.headless_ms = vec![8.0];
        r.last = Some((Viewport { width: 3, height: 2 }, RenderSettings::default()));
        r.write().unwrap();
        let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        for key in [
            "viewport",
            "settings",
            "frames",
            "frame_ms_median",
            "headless_ms_median",
            "passes_ms",
            "accounted_ms",
        ] {
            assert!(json.get(key).is_some(), "{key} missing");
        }
        assert_eq!(json["viewport"]["width"], 3);
        assert!(!path.with_extension("json.part").exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
