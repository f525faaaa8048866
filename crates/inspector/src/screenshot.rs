//! Window screenshots (`ViewportCommand::Screenshot`, the whole window with its panels)
//! written as PNG, and the automated run of `proxygi --screenshot out.png
//! --quit-after-frames N`: draw N frames, save the window, close.

use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use anyhow::anyhow;

use super::export::{write_png, ExportError};
use super::frame_report::FrameReporter;
use super::InspectorOptions;

/// Frames an automated screenshot waits for when no frame count was given.
pub const DEFAULT_SCREENSHOT_FRAMES: u32 = 10;
/// Frames to wait for a requested screenshot before giving up.
const SCREENSHOT_TIMEOUT_FRAMES: u32 = 240;

/// A requested screenshot on its way to a PNG file.
pub struct PendingScreenshot {
    path: PathBuf,
    image: Arc<Mutex<Option<Arc<egui::ColorImage>>>>,
    waited: u32,
}

/// What became of a pending screenshot this frame.
#[derive(Debug)]
pub enum ScreenshotStatus {
    /// Not here yet.
    Waiting,
    /// Written to this file.
    Saved(PathBuf),
    /// Writing failed.
    Failed(ExportError),
    /// The integration never delivered an image.
    TimedOut,
}

impl PendingScreenshot {
    /// Asks egui for a screenshot of the next frame, to be saved at `path`.
    #[must_use]
    pub fn request(ctx: &egui::Context, path: PathBuf) -> Self {
        let image = Arc::new(Mutex::new(None));
        let slot = Arc::clone(&image);
        let repaint = ctx.clone();
        ctx.request_screenshot(move |shot| {
            if let Ok(mut slot) = slot.lock() {
                *slot = Some(shot);
            }
            repaint.request_repaint();
        });
        Self { path, image, waited: 0 }
    }

    /// Checks once per frame; writes the PNG (atomically) when the image has arrived.
    pub fn poll(&mut self) -> ScreenshotStatus {
        let arrived = self.image.lock().ok().and_then(|mut slot| slot.take());
        match arrived {
            Some(image) => match write_png(&image, &self.path) {
                Ok(()) => ScreenshotStatus::Saved(self.path.clone()),
                Err(e) => ScreenshotStatus::Failed(e),
            },
            None if self.waited >= SCREENSHOT_TIMEOUT_FRAMES => ScreenshotStatus::TimedOut,
            None => {
                self.waited += 1;
                ScreenshotStatus::Waiting
            }
        }
    }
}

/// The `--screenshot` / `--quit-after-frames` run.
pub struct AutomatedRun {
    screenshot: Option<PathBuf>,
    frames: u32,
    drawn: u32,
    pending: Option<PendingScreenshot>,
    /// `--frame-report`'s samples, written when the run finishes.
    report: Option<FrameReporter>,
    finished: bool,
    outcome: Arc<Mutex<Option<anyhow::Result<()>>>>,
}

impl AutomatedRun {
    /// The run the options ask for, if any; its result goes to `outcome`.
    #[must_use]
    pub fn new(options: &InspectorOptions, outcome: Arc<Mutex<Option<anyhow::Result<()>>>>) -> Option<Self> {
        if !options.is_automated() {
            return None;
        }
        let frames = options.quit_after_frames.unwrap_or(DEFAULT_SCREENSHOT_FRAMES).max(1);
        Some(Self {
            screenshot: options.screenshot.clone(),
            frames,
            drawn: 0,
            pending: None,
            report: options.frame_report.clone().map(FrameReporter::new),
            finished: false,
            outcome,
        })
    }

    /// Frames drawn so far.
    #[must_use]
    pub fn frames_drawn(&self) -> u32 {
        self.drawn
    }

    /// `--frame-report`'s collector, when asked for.
    pub fn report_mut(&mut self) -> Option<&mut FrameReporter> {
        self.report.as_mut().filter(|_| !self.finished)
    }

    fn finish(&mut self, ctx: &egui::Context, result: anyhow::Result<()>) {
        let result = result.and_then(|()| self.report.as_ref().map_or(Ok(()), FrameReporter::write));
        if let Ok(mut slot) = self.outcome.lock() {
            *slot = Some(result);
        }
        self.finished = true;
        ctx.send_viewport_cmd(egui::ViewportCommand::Close);
    }

    /// Call once per drawn frame.
    pub fn step(&mut self, ctx: &egui::Context) {
        if self.finished {
            return;
        }
        self.drawn += 1;
        if let Some(pending) = &mut self.pending {
            match pending.poll() {
                ScreenshotStatus::Waiting => {}
                ScreenshotStatus::Saved(_) => self.finish(ctx, Ok(())),
                ScreenshotStatus::Failed(e) => self.finish(ctx, Err(e.into())),
                ScreenshotStatus::TimedOut => {
                    self.finish(
                        ctx,
                        Err(anyhow!("no screenshot arrived within {SCREENSHOT_TIMEOUT_FRAMES} frames")),
                    );
                }
            }
            return;
        }
        if self.drawn >= self.frames {
            match self.screenshot.clone() {
                Some(path) => self.pending = Some(PendingScreenshot::request(ctx, path)),
                None => self.finish(ctx, Ok(())),
            }
        }
    }
}
