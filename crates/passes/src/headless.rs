//! Rendering one frame to a file without a window (`proxygi render`): an EXR with every
//! layer of [`FrameLayers`](proxygi_scene::layers::FrameLayers) or a PNG of the tone-mapped
//! image, chosen by the extension.
//! Files are written atomically (a temporary file in the same folder, then a rename).

use std::path::{Path, PathBuf};

use proxygi_scene::Scene;

use crate::accumulate::Capture;
use crate::error::{OutputError, RenderError};
use crate::gpu::{self, Gpu};
use crate::renderer::{RenderSettings, Renderer};
use crate::timing::median;

/// The output formats, by file extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputFormat {
    /// `.exr`: linear layers (beauty, irradiance, direct, indirect, position, normal, A).
    Exr,
    /// `.png`: the exposed, tone-mapped sRGB image.
    Png,
}

impl OutputFormat {
    /// The format named by `path`'s extension (case-insensitive).
    ///
    /// # Errors
    /// [`OutputError::UnknownOutputFormat`] for any other extension.
    pub fn from_path(path: &Path) -> Result<Self, OutputError> {
        let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("exr") => Ok(Self::Exr),
            Some("png") => Ok(Self::Png),
            _ => Err(OutputError::UnknownOutputFormat { path: path.to_path_buf() }),
        }
    }
}

/// What [`render_to_file`] did.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderSummary {
    /// The file written.
    pub path: PathBuf,
    pub format: OutputFormat,
    pub width: u32,
    pub height: u32,
    /// The adapter ("llvmpipe (LLVM 15.0.6, 256 bits) on Vulkan").
    pub adapter: String,
    /// Per-pass GPU milliseconds: of the frame, or their medians over the timed frames.
    pub timings: Vec<(String, f64)>,
    /// Frames timed: 1 (the frame written), or `frames` after one untimed warm-up frame.
    pub frames: u32,
    /// Median wall time of a timed frame (submission to its timestamps read back),
    /// milliseconds: on lavapipe it also counts what the compute timestamps miss.
    pub wall_ms: f64,
    /// GPU memory the renderer held, bytes.
    pub gpu_bytes: u64,
    /// The receiver samples the frame shaded, per level of the pyramid.
    pub samples_shaded: crate::accumulate::SamplesShaded,
    /// NaN or infinite samples over all layers (EXR only; 0 for PNG).
    pub non_finite: usize,
}

/// Renders `scene` at time `time` with its camera and writes `out` (`.exr` or `.png`).
/// The extension is checked before any GPU work.
///
/// # Errors
/// [`OutputError::UnknownOutputFormat`], device creation errors ([`RenderError::Gpu`]
/// naming the `mesa-vulkan-drivers` package when no adapter exists), the renderer's
/// errors, and write errors.
pub fn render_to_file(
    scene: &Scene,
    time: f32,
    settings: &RenderSettings,
    out: &Path,
    frames: u32,
) -> Result<RenderSummary, RenderError> {
    OutputFormat::from_path(out)?;
    let gpu = Gpu::new_headless()?;
    render_to_file_with(&gpu, scene, time, settings, out, frames)
}

/// [`render_to_file`] on an existing device.
///
/// # Errors
/// As [`render_to_file`].
pub fn render_to_file_with(
    gpu: &Gpu,
    scene: &Scene,
    time: f32,
    settings: &RenderSettings,
    out: &Path,
    frames: u32,
) -> Result<RenderSummary, RenderError> {
    let format = OutputFormat::from_path(out)?;
    let (device, queue) = (&gpu.device, &gpu.queue);
    let mut renderer = Renderer::new(device, queue, scene, settings)?;
    // The EXR holds every layer; a PNG needs only the final image.
    renderer.set_capture(if format == OutputFormat::Exr { Capture::Layers } else { Capture::Off });
    let pose = scene.pose_at(time);
    let frames = frames.max(1);
    if frames > 1 {
        renderer.render(device, queue, &pose, &scene.camera)?;
        renderer.wait_timings(device);
    }
    let mut samples = Vec::new();
    let mut walls = Vec::new();
    for _ in 0..frames {
        let start = std::time::Instant::now();
        renderer.render(device, queue, &pose, &scene.camera)?;
        samples.push(renderer.wait_timings(device));
        walls.push(start.elapsed().as_secs_f64() * 1e3);
    }
    let timings = median_timings(&samples);
    let non_finite = match format {
        OutputFormat::Exr => {
            let layers = renderer.read_layers(device, queue)?;
            layers.write_exr(out).map_err(OutputError::from)?;
            layers.non_finite_count()
        }
        OutputFormat::Png => {
            let rgba = renderer.read_rgba8(device, queue)?;
            write_png(out, settings.width, settings.height, rgba)?;
            0
        }
    };
    Ok(RenderSummary {
        path: out.to_path_buf(),
        format,
        width: settings.width,
        height: settings.height,
        adapter: gpu::describe(&gpu.info),
        timings,
        frames,
        wall_ms: median(&walls),
        gpu_bytes: renderer.gpu_bytes(),
        samples_shaded: renderer.samples_shaded(device, queue)?,
        non_finite,
    })
}

/// Each pass's median over `frames`' timings, in the first frame's order of passes.
fn median_timings(frames: &[Vec<(String, f64)>]) -> Vec<(String, f64)> {
    let Some(first) = frames.first() else { return Vec::new() };
    first
        .iter()
        .map(|(pass, _)| {
            let times: Vec<f64> =
                frames.iter().filter_map(|f| f.iter().find(|(p, _)| p == pass).map(|(_, ms)| *ms)).collect();
            (pass.clone(), median(&times))
        })
        .collect()
}

/// Writes an RGBA8 image (row 0 at the top) as PNG, atomically.
///
/// # Errors
/// [`OutputError::Write`] when encoding, writing or renaming fails.
pub fn write_png(path: &Path, width: u32, height: u32, rgba: Vec<u8>) -> Result<(), OutputError> {
    let fail = |message: String| OutputError::Write { path: path.to_path_buf(), message };
    let image = image::RgbaImage::from_raw(width, height, rgba)
        .ok_or_else(|| fail(format!("{width}x{height} RGBA needs {} bytes", 4 * width * height)))?;
    let temp = temporary_path(path);
    let result = image
        .save_with_format(&temp, image::ImageFormat::Png)
        .map_err(|err| fail(err.to_string()))
        .and_then(|()| std::fs::rename(&temp, path).map_err(|err| fail(err.to_string())));
    if result.is_err() {
        // The temporary file may not exist; nothing else to do about a failed removal.
        let _ = std::fs::remove_file(&temp);
    }
    result
}

/// `DIR/.NAME.tmp-PID` beside `path`, so the final rename stays on one file system.
fn temporary_path(path: &Path) -> PathBuf {
    let name = path.file_name().map_or_else(|| "output".into(), |n| n.to_string_lossy().into_owned());
    path.with_file_name(format!(".{name}.tmp-{}", std::process::id()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn output_format_follows_the_extension_case_insensitively() {
        assert_eq!(OutputFormat::from_path(Path::new("a/b.EXR")).ok(), Some(OutputFormat::Exr));
        assert_eq!(OutputFormat::from_path(Path::new("b.png")).ok(), Some(OutputFormat::Png));
        for bad in ["b.jpg", "b", "b.exr.txt"] {
            assert!(matches!(
                OutputFormat::from_path(Path::new(bad)),
                Err(OutputError::UnknownOutputFormat { .. })
            ));
        }
    }

    #[test]
    fn png_is_written_atomically_and_reads_back() {
        let dir = std::env::temp_dir().join(format!("proxygi-passes-png-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("t.png");
        let rgba: Vec<u8> = (0..2 * 3 * 4).map(|i| (i * 10) as u8).collect();
        write_png(&path, 2, 3, rgba.clone()).unwrap();
        let back = image::open(&path).unwrap().to_rgba8();
        assert_eq!(back.into_raw(), rgba);
        let leftovers: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(Result::ok)
            .filter(|e| e.file_name().to_string_lossy().contains(".tmp-"))
            .collect();
        assert!(leftovers.is_empty());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
