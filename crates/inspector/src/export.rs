//! Exports: PNG screenshots of the whole window (from eframe's screenshot callback) and,
//! through the renderer, EXR frames with every layer; [`ExportPanel`] is their panel.
//!
//! Files are written atomically: into a temporary file beside the target, then renamed,
//! so a crash or a full disk never leaves a truncated image under the requested name.

use std::path::{Path, PathBuf};

use proxygi_passes::Renderer;

use super::errors::ErrorLog;
use super::screenshot::{PendingScreenshot, ScreenshotStatus};

/// The export panel: the two file names, the screenshot on its way, the last result.
pub struct ExportPanel {
    png_path: String,
    exr_path: String,
    pending: Option<PendingScreenshot>,
    /// An EXR to write from the next captured frame (the shown frame may hold only its
    /// final image: `Renderer::set_capture`).
    pending_exr: Option<PathBuf>,
    status: Option<String>,
}

impl Default for ExportPanel {
    fn default() -> Self {
        Self {
            png_path: "proxygi-screenshot.png".into(),
            exr_path: "proxygi-frame.exr".into(),
            pending: None,
            pending_exr: None,
            status: None,
        }
    }
}

impl ExportPanel {
    /// Whether a screenshot is on its way.
    #[must_use]
    pub fn busy(&self) -> bool {
        self.pending.is_some()
    }

    /// Draws the panel; "Save EXR" asks for a captured frame, which [`Self::save_exr`]
    /// writes.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            ui.add(egui::TextEdit::singleline(&mut self.png_path).desired_width(200.0));
            if ui.button("Save PNG (window)").clicked() && self.pending.is_none() {
                let path = PathBuf::from(self.png_path.trim());
                self.pending = Some(PendingScreenshot::request(ui.ctx(), path));
            }
        });
        ui.horizontal(|ui| {
            ui.add(egui::TextEdit::singleline(&mut self.exr_path).desired_width(200.0));
            if ui.button("Save EXR (all layers)").clicked() {
                self.pending_exr = Some(PathBuf::from(self.exr_path.trim()));
            }
        });
        if let Some(status) = &self.status {
            ui.weak(status);
        }
    }

    /// Whether an EXR waits for a captured frame.
    #[must_use]
    pub fn wants_capture(&self) -> bool {
        self.pending_exr.is_some()
    }

    /// Writes the requested EXR from `renderer`'s latest frame once that frame was captured.
    pub fn save_exr(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        renderer: &Renderer,
        errors: &mut ErrorLog,
    ) {
        if !renderer.captured().layers() {
            return;
        }
        let Some(path) = self.pending_exr.take() else { return };
        let result = renderer
            .read_layers(device, queue)
            .map_err(anyhow::Error::from)
            .and_then(|layers| layers.write_exr(&path).map_err(anyhow::Error::from));
        match result {
            Ok(()) => self.status = Some(format!("Saved {}", path.display())),
            Err(e) => errors.report("Saving the EXR", Some(path), &*e),
        }
    }

    /// Finishes a requested screenshot once the window delivered it.
    pub fn poll(&mut self, errors: &mut ErrorLog) {
        let Some(pending) = &mut self.pending else { return };
        match pending.poll() {
            ScreenshotStatus::Waiting => return,
            ScreenshotStatus::Saved(path) => self.status = Some(format!("Saved {}", path.display())),
            ScreenshotStatus::Failed(e) => errors.report("Saving the screenshot", None, &e),
            ScreenshotStatus::TimedOut => {
                errors.report_message("Saving the screenshot", None, "no screenshot arrived from the window");
            }
        }
        self.pending = None;
    }
}

/// Why an export failed.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// Encoding or writing the PNG failed.
    #[error("{path}: {source}")]
    Png { path: PathBuf, source: image::ImageError },
    /// The file system refused (temporary file, rename).
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    /// The screenshot's size does not match its pixel count.
    #[error("screenshot of {width}x{height} holds {len} pixels")]
    Size { width: usize, height: usize, len: usize },
}

/// A temporary path in `path`'s folder (same file system, so the rename is atomic).
fn temporary_path(path: &Path) -> PathBuf {
    let name = path.file_name().map_or_else(|| "export".into(), |n| n.to_string_lossy().into_owned());
    path.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

/// Writes `image` (sRGB, as egui delivers screenshots) to `path` as an RGBA8 PNG,
/// atomically.
///
/// # Errors
/// [`ExportError`] when encoding, writing or renaming fails.
pub fn write_png(image: &egui::ColorImage, path: &Path) -> Result<(), ExportError> {
    let [width, height] = image.size;
    if image.pixels.len() != width * height {
        return Err(ExportError::Size { width, height, len: image.pixels.len() });
    }
    let rgba: Vec<u8> = image.pixels.iter().flat_map(|c| c.to_srgba_unmultiplied()).collect();
    let buffer = image::RgbaImage::from_raw(width as u32, height as u32, rgba).ok_or(ExportError::Size {
        width,
        height,
        len: image.pixels.len(),
    })?;
    let tmp = temporary_path(path);
    let written = buffer
        .save_with_format(&tmp, image::ImageFormat::Png)
        .map_err(|source| ExportError::Png { path: path.to_owned(), source });
    let renamed = written.and_then(|()| {
        std::fs::rename(&tmp, path).map_err(|source| ExportError::Io { path: path.to_owned(), source })
    });
    if renamed.is_err() {
        // Best effort: the temporary file may not exist when encoding failed early.
        let _ = std::fs::remove_file(&tmp);
    }
    renamed
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("proxygi-export-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        dir.join(name)
    }

    #[test]
    fn png_round_trips_pixels_and_leaves_no_temporary_file() {
        let pixels = vec![
            egui::Color32::from_rgb(255, 0, 0),
            egui::Color32::from_rgb(0, 128, 0),
            egui::Color32::from_rgba_unmultiplied(0, 0, 255, 128),
            egui::Color32::WHITE,
            egui::Color32::BLACK,
            egui::Color32::from_gray(77),
        ];
        let image = egui::ColorImage::new([3, 2], pixels.clone());
        let path = scratch("round_trip.png");
        write_png(&image, &path).expect("write");
        let read = image::open(&path).expect("read").to_rgba8();
        assert_eq!(read.dimensions(), (3, 2));
        for (got, want) in read.pixels().zip(&pixels) {
            assert_eq!(got.0, want.to_srgba_unmultiplied());
        }
        let leftovers: Vec<_> = std::fs::read_dir(path.parent().expect("dir"))
            .expect("list")
            .filter_map(Result::ok)
            .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
            .collect();
        assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
    }

    #[test]
    fn unwritable_paths_are_errors() {
        let image = egui::ColorImage::new([1, 1], vec![egui::Color32::WHITE]);
        let path = scratch("no_such_dir").join("x.png");
        assert!(write_png(&image, &path).is_err());
        let bad = egui::ColorImage { size: [2, 2], ..image };
        assert!(matches!(write_png(&bad, &scratch("bad.png")), Err(ExportError::Size { .. })));
    }
}
