//! Asynchronous read-back of single texels, like RenderDoc's texture viewer: the hover
//! read-out of the buffer browser ([`Readouts`], with the range fitted to the shown buffer)
//! and the SH glyph's `O_p` at a picked pixel.
//!
//! A request copies one texel of each source texture into its own small mappable
//! buffer and maps them without waiting; [`TexelProbe::poll`] returns the decoded values
//! once every map has completed, a frame or two later. One request is in flight at a time,
//! so hovering never queues up work.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use super::buffer_browser::{BufferCatalog, CatalogEntry, EntryKind, HoverReadout};
use super::colormap::Colormap;
use super::errors::ErrorLog;
use super::settings::BufferView;
use super::texel_format::{decode_texel, texel_size};

/// One texture (and array layer) to read a texel from.
#[derive(Clone, Copy, Debug)]
pub struct TexelSource<'a> {
    /// The texture; needs `COPY_SRC`.
    pub texture: &'a wgpu::Texture,
    /// Array layer.
    pub layer: u32,
}

/// Why a texel could not be read.
#[derive(Clone, Debug, thiserror::Error, PartialEq, Eq)]
pub enum ProbeError {
    /// The texture was created without `COPY_SRC`.
    #[error("not copyable (no COPY_SRC usage)")]
    NotCopyable,
    /// The format is one the probe cannot decode or copy (e.g. `Depth24Plus`).
    #[error("format {0:?} cannot be read back")]
    Format(wgpu::TextureFormat),
    /// The texel lies outside the texture.
    #[error("({x}, {y}) is outside the {width}x{height} texture")]
    OutOfBounds { x: u32, y: u32, width: u32, height: u32 },
    /// Mapping the buffer failed.
    #[error("mapping failed: {0}")]
    Map(String),
}

/// Decoded values of one source: one `f32` per channel.
pub type TexelValue = Result<Vec<f32>, ProbeError>;

/// The values read for one request.
#[derive(Clone, Debug, PartialEq)]
pub struct ProbeResult {
    /// Caller's tag, to tell what was asked.
    pub tag: u64,
    /// Texel column.
    pub x: u32,
    /// Texel row.
    pub y: u32,
    /// One entry per source, in request order.
    pub values: Vec<TexelValue>,
}

enum Slot {
    Ready(TexelValue),
    Mapping { buffer: wgpu::Buffer, format: wgpu::TextureFormat },
}

struct Pending {
    tag: u64,
    x: u32,
    y: u32,
    slots: Vec<Slot>,
    /// Number of `map_async` callbacks still outstanding.
    outstanding: Arc<AtomicUsize>,
    /// Errors reported by the callbacks, by slot.
    map_errors: Arc<Mutex<Vec<(usize, String)>>>,
}

/// Reads single texels back from the GPU without stalling the frame.
#[derive(Default)]
pub struct TexelProbe {
    pending: Option<Pending>,
}

/// `bytes_per_row` of a one-texel copy (the copy alignment).
const ROW: u32 = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;

impl TexelProbe {
    /// Whether a request is in flight.
    #[must_use]
    pub fn busy(&self) -> bool {
        self.pending.is_some()
    }

    /// Starts reading texel `(x, y)` of every source; returns `false` (and does nothing)
    /// while an earlier request is in flight.
    pub fn request(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        tag: u64,
        x: u32,
        y: u32,
        sources: &[TexelSource<'_>],
    ) -> bool {
        if self.busy() {
            return false;
        }
        let mut encoder = device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("readback::texel_probe") });
        let mut slots = Vec::with_capacity(sources.len());
        for source in sources {
            slots.push(match copy_texel(device, &mut encoder, source, x, y) {
                Ok(buffer) => Slot::Mapping { buffer, format: source.texture.format() },
                Err(e) => Slot::Ready(Err(e)),
            });
        }
        queue.submit([encoder.finish()]);

        let mapping = slots.iter().filter(|s| matches!(s, Slot::Mapping { .. })).count();
        let outstanding = Arc::new(AtomicUsize::new(mapping));
        let map_errors = Arc::new(Mutex::new(Vec::new()));
        for (index, slot) in slots.iter().enumerate() {
            if let Slot::Mapping { buffer, .. } = slot {
                let outstanding = Arc::clone(&outstanding);
                let map_errors = Arc::clone(&map_errors);
                buffer.map_async(wgpu::MapMode::Read, .., move |result| {
                    if let Err(e) = result {
                        if let Ok(mut errors) = map_errors.lock() {
                            errors.push((index, e.to_string()));
                        }
                    }
                    outstanding.fetch_sub(1, Ordering::AcqRel);
                });
            }
        }
        self.pending = Some(Pending { tag, x, y, slots, outstanding, map_errors });
        true
    }

    /// Lets wgpu run completed callbacks; returns the request's values once all maps are
    /// done.
    pub fn poll(&mut self, device: &wgpu::Device) -> Option<ProbeResult> {
        // A poll error means the device is lost; the maps then never complete and the
        // next request replaces nothing, so there is nothing better to do than wait.
        let _ = device.poll(wgpu::PollType::Poll);
        let pending = self.pending.as_ref()?;
        if pending.outstanding.load(Ordering::Acquire) != 0 {
            return None;
        }
        let pending = self.pending.take()?;
        let map_errors = pending.map_errors.lock().map(|e| e.clone()).unwrap_or_default();
        let values = pending
            .slots
            .into_iter()
            .enumerate()
            .map(|(index, slot)| match slot {
                Slot::Ready(value) => value,
                Slot::Mapping { buffer, format } => {
                    if let Some((_, e)) = map_errors.iter().find(|(i, _)| *i == index) {
                        return Err(ProbeError::Map(e.clone()));
                    }
                    let value = buffer
                        .get_mapped_range(..)
                        .map_err(|e| ProbeError::Map(e.to_string()))
                        .and_then(|bytes| decode_texel(format, &bytes));
                    buffer.unmap();
                    value
                }
            })
            .collect();
        Some(ProbeResult { tag: pending.tag, x: pending.x, y: pending.y, values })
    }
}

fn copy_texel(
    device: &wgpu::Device,
    encoder: &mut wgpu::CommandEncoder,
    source: &TexelSource<'_>,
    x: u32,
    y: u32,
) -> Result<wgpu::Buffer, ProbeError> {
    let texture = source.texture;
    if !texture.usage().contains(wgpu::TextureUsages::COPY_SRC) {
        return Err(ProbeError::NotCopyable);
    }
    let (width, height) = (texture.width(), texture.height());
    if x >= width || y >= height || source.layer >= texture.depth_or_array_layers() {
        return Err(ProbeError::OutOfBounds { x, y, width, height });
    }
    let format = texture.format();
    let aspect =
        if format.has_depth_aspect() { wgpu::TextureAspect::DepthOnly } else { wgpu::TextureAspect::All };
    // Checked before copying, so an unsupported format never reaches wgpu validation.
    let texel_bytes = texel_size(format).ok_or(ProbeError::Format(format))?.0;
    if format.block_copy_size(Some(aspect)) != Some(texel_bytes) {
        return Err(ProbeError::Format(format));
    }
    let buffer = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback::texel"),
        size: u64::from(ROW),
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    encoder.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: 0,
            origin: wgpu::Origin3d { x, y, z: source.layer },
            aspect,
        },
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(ROW),
                rows_per_image: Some(1),
            },
        },
        wgpu::Extent3d { width: 1, height: 1, depth_or_array_layers: 1 },
    );
    Ok(buffer)
}

/// Reads a whole texture back asynchronously to fit a display range to its values
/// (the buffer browser's "auto" range). One read-back at a time.
#[derive(Default)]
pub struct RangeFit {
    pending: Option<PendingFit>,
}

struct PendingFit {
    tag: u64,
    buffer: wgpu::Buffer,
    format: wgpu::TextureFormat,
    width: u32,
    height: u32,
    padded_row: u32,
    status: Arc<Mutex<Option<Result<(), String>>>>,
}

/// Per-channel ranges of finite values of a texture.
#[derive(Clone, Debug, PartialEq)]
pub struct FittedRange {
    /// Caller's tag.
    pub tag: u64,
    /// `(min, max)` per channel over finite values; `None` for a channel without any.
    pub channels: Vec<Option<(f32, f32)>>,
}

impl RangeFit {
    /// Whether a read-back is in flight.
    #[must_use]
    pub fn busy(&self) -> bool {
        self.pending.is_some()
    }

    /// Starts reading layer `layer` of `texture`; returns `false` while busy.
    ///
    /// # Errors
    /// When the texture cannot be copied or decoded.
    pub fn request(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        tag: u64,
        texture: &wgpu::Texture,
        layer: u32,
    ) -> Result<bool, ProbeError> {
        if self.busy() {
            return Ok(false);
        }
        let format = texture.format();
        let (texel_bytes, _) = texel_size(format).ok_or(ProbeError::Format(format))?;
        if !texture.usage().contains(wgpu::TextureUsages::COPY_SRC) {
            return Err(ProbeError::NotCopyable);
        }
        let aspect =
            if format.has_depth_aspect() { wgpu::TextureAspect::DepthOnly } else { wgpu::TextureAspect::All };
        if format.block_copy_size(Some(aspect)) != Some(texel_bytes) {
            return Err(ProbeError::Format(format));
        }
        let (width, height) = (texture.width(), texture.height());
        let padded_row = (width * texel_bytes).div_ceil(ROW) * ROW;
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback::range_fit"),
            size: u64::from(padded_row) * u64::from(height),
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let mut encoder = device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("readback::range_fit") });
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture,
                mip_level: 0,
                origin: wgpu::Origin3d { x: 0, y: 0, z: layer },
                aspect,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded_row),
                    rows_per_image: Some(height),
                },
            },
            wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
        );
        queue.submit([encoder.finish()]);
        let status = Arc::new(Mutex::new(None));
        let done = Arc::clone(&status);
        buffer.map_async(wgpu::MapMode::Read, .., move |result| {
            if let Ok(mut slot) = done.lock() {
                *slot = Some(result.map_err(|e| e.to_string()));
            }
        });
        self.pending = Some(PendingFit { tag, buffer, format, width, height, padded_row, status });
        Ok(true)
    }

    /// Returns the ranges once the read-back has completed.
    pub fn poll(&mut self, device: &wgpu::Device) -> Option<Result<FittedRange, ProbeError>> {
        // See TexelProbe::poll on ignoring poll errors.
        let _ = device.poll(wgpu::PollType::Poll);
        let finished = self.pending.as_ref()?.status.lock().ok()?.clone()?;
        let pending = self.pending.take()?;
        if let Err(e) = finished {
            return Some(Err(ProbeError::Map(e)));
        }
        let result =
            pending.buffer.get_mapped_range(..).map_err(|e| ProbeError::Map(e.to_string())).and_then(
                |bytes| {
                    let (texel_bytes, channels) =
                        texel_size(pending.format).ok_or(ProbeError::Format(pending.format))?;
                    let mut ranges: Vec<Option<(f32, f32)>> = vec![None; channels];
                    for row in 0..pending.height as usize {
                        let start = row * pending.padded_row as usize;
                        let line = &bytes[start..start + (pending.width * texel_bytes) as usize];
                        for texel in line.chunks_exact(texel_bytes as usize) {
                            for (range, v) in ranges.iter_mut().zip(decode_texel(pending.format, texel)?) {
                                if v.is_finite() {
                                    *range = Some(range.map_or((v, v), |(lo, hi)| (lo.min(v), hi.max(v))));
                                }
                            }
                        }
                    }
                    Ok(FittedRange { tag: pending.tag, channels: ranges })
                },
            );
        pending.buffer.unmap();
        Some(result)
    }
}

/// The viewport's read-backs: the values of the hovered texel of the shown buffer, and
/// its display range fitted to its values (continuously with "auto", once with "Fit").
#[derive(Default)]
pub struct Readouts {
    hover_probe: TexelProbe,
    hover: Option<HoverReadout>,
    range_fit: RangeFit,
    fit_once: bool,
}

impl Readouts {
    /// Whether a read-back is in flight (the app keeps repainting until it lands).
    #[must_use]
    pub fn busy(&self) -> bool {
        self.hover_probe.busy() || self.range_fit.busy()
    }

    /// The hovered texel's values, as last read back.
    #[must_use]
    pub fn hover(&self) -> Option<&HoverReadout> {
        self.hover.as_ref()
    }

    /// Forgets the hovered values (another buffer is shown).
    pub fn clear_hover(&mut self) {
        self.hover = None;
    }

    /// Fits the range to the shown buffer once, on the next [`Self::poll`].
    pub fn fit_once(&mut self) {
        self.fit_once = true;
    }

    /// Starts reading the texel under viewport `uv` of the buffer `view` shows in
    /// `catalog` (nothing while a read is in flight).
    pub fn request_hover(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        catalog: &BufferCatalog,
        view: &BufferView,
        uv: egui::Vec2,
    ) {
        if self.hover_probe.busy() {
            return;
        }
        let Some(entry) = readout_entry(catalog, view) else { return };
        let textures: Vec<&wgpu::Texture> = match &entry.kind {
            EntryKind::Single(i) => vec![&catalog.buffers[*i].texture],
            EntryKind::Sh16(_) => catalog.sh_textures(entry).map(Vec::from).unwrap_or_default(),
        };
        let Some(first) = textures.first() else { return };
        let (x, y) = texel_at(uv, first.width(), first.height());
        let sources: Vec<TexelSource<'_>> =
            textures.iter().map(|t| TexelSource { texture: t, layer: 0 }).collect();
        self.hover_probe.request(device, queue, tag_of(&entry.name), x, y, &sources);
    }

    /// Collects finished read-backs of the main renderer's `catalog`, applies a fitted
    /// range to `view`, and starts the next fit when one is due.
    pub fn poll(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        catalog: &BufferCatalog,
        view: &mut BufferView,
        errors: &mut ErrorLog,
    ) {
        if let Some(result) = self.hover_probe.poll(device) {
            let entry = readout_entry(catalog, view).map(|e| e.name.clone());
            if let Some(name) = entry.filter(|n| tag_of(n) == result.tag) {
                self.hover = Some(HoverReadout {
                    entry: name,
                    texel: (result.x, result.y),
                    values: result.values.into_iter().map(|v| v.map_err(|e| e.to_string())).collect(),
                });
            }
        }
        if let Some(result) = self.range_fit.poll(device) {
            match result {
                Ok(fitted) if view.buffer.as_deref().map(tag_of) == Some(fitted.tag) => {
                    apply_fit(&fitted, view);
                }
                Ok(_) => {}
                Err(e) => errors.report("Fitting the range", None, &e),
            }
        }
        if !(view.auto_range || self.fit_once) || self.range_fit.busy() {
            return;
        }
        let Some(name) = view.buffer.clone() else { return };
        let Some(entry) = catalog.entry(&name) else { return };
        let (texture, _) = catalog.source(entry, view);
        self.fit_once = false;
        if let Err(e) = self.range_fit.request(device, queue, tag_of(&name), texture, 0) {
            view.auto_range = false;
            errors.report("Fitting the range", None, &e);
        }
    }
}

/// The entry whose values the hover read-out shows.
fn readout_entry<'a>(catalog: &'a BufferCatalog, view: &BufferView) -> Option<&'a CatalogEntry> {
    // On the final image the read-out shows its linear radiance, not the tone-mapped bytes.
    catalog.entry(view.buffer.clone().unwrap_or_else(|| proxygi_passes::buffers::BEAUTY.name()).as_str())
}

/// Sets `view`'s range to the fitted ranges of the channels it shows.
fn apply_fit(fitted: &FittedRange, view: &mut BufferView) {
    let channel = if view.rgb { None } else { Some((view.coefficient % 4) as usize) };
    let ranges: Vec<(f32, f32)> = match channel {
        Some(c) => fitted.channels.get(c).copied().flatten().into_iter().collect(),
        None => fitted.channels.iter().take(3).copied().flatten().collect(),
    };
    if let (Some(lo), Some(hi)) =
        (ranges.iter().map(|r| r.0).reduce(f32::min), ranges.iter().map(|r| r.1).reduce(f32::max))
    {
        (view.min, view.max) = fitted_range(lo, hi, view.colormap);
    }
}

/// The display range for values in `[lo, hi]`: a diverging map gets a range symmetric
/// about 0 when the values change sign (so 0 stays white); an empty range is widened.
fn fitted_range(lo: f32, hi: f32, colormap: Colormap) -> (f32, f32) {
    let (lo, hi) = if colormap == Colormap::Diverging && lo < 0.0 && hi > 0.0 {
        let m = lo.abs().max(hi);
        (-m, m)
    } else {
        (lo, hi)
    };
    if hi > lo {
        (lo, hi)
    } else {
        (lo, lo + 1e-6_f32.max(lo.abs() * 1e-6))
    }
}

/// Texel `(x, y)` under viewport uv in a `width` x `height` buffer.
#[must_use]
pub fn texel_at(uv: egui::Vec2, width: u32, height: u32) -> (u32, u32) {
    let x = (uv.x.clamp(0.0, 1.0) * width as f32) as u32;
    let y = (uv.y.clamp(0.0, 1.0) * height as f32) as u32;
    (x.min(width.saturating_sub(1)), y.min(height.saturating_sub(1)))
}

/// A stable tag for a buffer name (to match read-back results to requests).
#[must_use]
pub fn tag_of(name: &str) -> u64 {
    use std::hash::{Hash as _, Hasher as _};
    let mut hasher = std::collections::hash_map::DefaultHasher::new();
    name.hash(&mut hasher);
    hasher.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Polls until `f` returns a value (the maps complete within a few polls).
    fn wait<T>(device: &wgpu::Device, mut f: impl FnMut() -> Option<T>) -> T {
        for _ in 0..1000 {
            if let Some(v) = f() {
                return v;
            }
            device.poll(wgpu::PollType::wait_indefinitely()).expect("poll");
        }
        panic!("the read-back never completed");
    }

    #[test]
    fn gpu_probe_and_range_fit_read_what_was_uploaded() {
        use wgpu::util::DeviceExt as _;
        let gpu = proxygi_passes::Gpu::new_headless()
            .unwrap_or_else(|e| panic!("this test needs a wgpu device: {e}"));
        let (width, height) = (70u32, 3u32);
        let texels: Vec<[f32; 4]> = (0..width * height)
            .map(|i| [i as f32, -(i as f32) * 0.5, if i == 5 { f32::NAN } else { 1.0 }, 2.0])
            .collect();
        let texture = gpu.device.create_texture_with_data(
            &gpu.queue,
            &wgpu::TextureDescriptor {
                label: Some("readback::test"),
                size: wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::Rgba32Float,
                usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_SRC,
                view_formats: &[],
            },
            wgpu::util::TextureDataOrder::LayerMajor,
            bytemuck::cast_slice(&texels),
        );
        let mut probe = TexelProbe::default();
        let sources = [TexelSource { texture: &texture, layer: 0 }];
        assert!(probe.request(&gpu.device, &gpu.queue, 7, 12, 2, &sources));
        assert!(!probe.request(&gpu.device, &gpu.queue, 8, 0, 0, &sources), "one request at a time");
        let result = wait(&gpu.device, || probe.poll(&gpu.device));
        let i = (2 * width + 12) as f32;
        assert_eq!((result.tag, result.x, result.y), (7, 12, 2));
        assert_eq!(result.values, vec![Ok(vec![i, -i * 0.5, 1.0, 2.0])]);

        assert!(probe.request(&gpu.device, &gpu.queue, 9, width, 0, &sources));
        let outside = wait(&gpu.device, || probe.poll(&gpu.device));
        assert!(matches!(outside.values[0], Err(ProbeError::OutOfBounds { .. })));

        // Rows are padded to 256 bytes in the copy (70 texels = 1120 bytes): the fit must
        // skip the padding, and NaN.
        let mut fit = RangeFit::default();
        assert!(fit.request(&gpu.device, &gpu.queue, 3, &texture, 0).expect("copyable"));
        let ranges = wait(&gpu.device, || fit.poll(&gpu.device)).expect("fitted");
        let last = (width * height - 1) as f32;
        assert_eq!(ranges.tag, 3);
        assert_eq!(
            ranges.channels,
            vec![Some((0.0, last)), Some((-last * 0.5, 0.0)), Some((1.0, 1.0)), Some((2.0, 2.0))]
        );
    }

    #[test]
    fn fitted_ranges_are_symmetric_for_signed_diverging_views() {
        assert_eq!(fitted_range(-0.5, 2.0, Colormap::Diverging), (-2.0, 2.0));
        assert_eq!(fitted_range(0.5, 2.0, Colormap::Diverging), (0.5, 2.0), "one sign: as is");
        assert_eq!(fitted_range(-0.5, 2.0, Colormap::Viridis), (-0.5, 2.0));
        let (lo, hi) = fitted_range(3.0, 3.0, Colormap::Grey);
        assert!(lo == 3.0 && hi > lo, "a constant buffer still gets a range");
    }

    #[test]
    fn texels_under_the_cursor_stay_inside_the_buffer() {
        assert_eq!(texel_at(egui::vec2(0.0, 0.0), 10, 4), (0, 0));
        assert_eq!(texel_at(egui::vec2(0.55, 0.5), 10, 4), (5, 2));
        assert_eq!(texel_at(egui::vec2(1.0, 1.0), 10, 4), (9, 3), "the far edge maps to the last texel");
    }
}
