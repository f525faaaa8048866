//! The frame layout shared by `proxygi render` (GPU) and `proxygi reference` (CPU Monte
//! Carlo): one linear EXR file per frame with the shaded result and the quantities it is
//! made of, so the two renderers can be compared channel by channel.
//!
//! The layers are PG07 eq. 10's terms at each pixel: `direct` is the shadowed
//! environment irradiance `O_p . Ltilde(N_p)`, `indirect` the proxies' re-radiated
//! irradiance `I_p . H(N_p)`, `irradiance` their sum, and `beauty` the outgoing radiance
//! `albedo / pi * irradiance` (before tone mapping; the environment's radiance where no
//! surface covers the pixel).
//!
//! File layout: one part, no layer name, `f32` samples, lossless ZIP compression, row 0
//! at the top. The channels are `R, G, B, A` (beauty and coverage) and
//! `irradiance.{R,G,B}`, `direct.{R,G,B}`, `indirect.{R,G,B}`, `position.{X,Y,Z}`,
//! `normal.{X,Y,Z}`; the EXR format stores channels sorted by name, so that is the
//! order a reader lists them in. Beauty is not premultiplied by coverage in the
//! background (OpenEXR's "emitting" pixels: `A = 0` with non-zero colour).

use std::fs;
use std::path::{Path, PathBuf};

use exr::prelude::{
    AnyChannel, AnyChannels, Encoding, FlatSamples, Image, Layer, LayerAttributes, ReadChannels as _,
    ReadLayers as _, SmallVec, WritableImage as _,
};
use glam::Vec3;

/// Errors writing or reading a layers file.
#[derive(Debug, thiserror::Error)]
pub enum LayersError {
    /// The layer vectors do not all hold `width * height` values.
    #[error("layer `{layer}` holds {len} values, the {width}x{height} frame needs {expected}")]
    Size { layer: &'static str, len: usize, width: u32, height: u32, expected: usize },
    /// The frame has no pixels.
    #[error("a layers file needs at least one pixel, got {width}x{height}")]
    Empty { width: u32, height: u32 },
    /// The file system refused (temporary file, rename).
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    /// The exr crate could not encode or decode the file.
    #[error("{path}: {source}")]
    Exr { path: PathBuf, source: exr::error::Error },
    /// The file lacks one of the channels of the layout.
    #[error("{path}: missing channel `{channel}`")]
    MissingChannel { path: PathBuf, channel: &'static str },
    /// The file has a layout this module does not write (several parts, odd data window).
    #[error("{path}: {reason}")]
    Layout { path: PathBuf, reason: String },
}

/// Names of the vector channels, in the order [`FrameLayers::vector_layers`] lists them.
const VECTOR_CHANNELS: [[&str; 3]; VECTOR_LAYER_COUNT] = [
    ["R", "G", "B"],
    ["irradiance.R", "irradiance.G", "irradiance.B"],
    ["direct.R", "direct.G", "direct.B"],
    ["indirect.R", "indirect.G", "indirect.B"],
    ["position.X", "position.Y", "position.Z"],
    ["normal.X", "normal.Y", "normal.Z"],
];

/// Name of the coverage channel.
const ALPHA_CHANNEL: &str = "A";

/// Number of vector layers (beauty, irradiance, direct, indirect, position, normal).
const VECTOR_LAYER_COUNT: usize = 6;

/// Every channel name of the layout, in the order of the brief (`R, G, B, A, ...`).
#[must_use]
pub fn channel_names() -> Vec<&'static str> {
    let mut names = Vec::with_capacity(VECTOR_LAYER_COUNT * 3 + 1);
    names.extend_from_slice(&VECTOR_CHANNELS[0]);
    names.push(ALPHA_CHANNEL);
    for triple in &VECTOR_CHANNELS[1..] {
        names.extend_from_slice(triple);
    }
    names
}

/// One rendered frame, split into the layers both renderers produce.
///
/// Every vector holds `width * height` values, row-major, row 0 at the top of the image.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameLayers {
    pub width: u32,
    pub height: u32,
    /// Outgoing radiance `albedo / pi * irradiance`, linear, before tone mapping; the
    /// environment's radiance where `alpha = 0`.
    pub beauty: Vec<Vec3>,
    /// `direct + indirect`.
    pub irradiance: Vec<Vec3>,
    /// Shadowed environment irradiance.
    pub direct: Vec<Vec3>,
    /// Irradiance re-radiated by other surfaces (one bounce).
    pub indirect: Vec<Vec3>,
    /// World-space position of the visible surface.
    pub position: Vec<Vec3>,
    /// World-space unit shading normal of the visible surface, facing the viewer.
    pub normal: Vec<Vec3>,
    /// 1 where a surface covers the pixel, 0 on the background.
    pub alpha: Vec<f32>,
}

impl FrameLayers {
    /// A frame of the given size with every layer zero (all background, black).
    #[must_use]
    pub fn zeroed(width: u32, height: u32) -> Self {
        let n = width as usize * height as usize;
        Self {
            width,
            height,
            beauty: vec![Vec3::ZERO; n],
            irradiance: vec![Vec3::ZERO; n],
            direct: vec![Vec3::ZERO; n],
            indirect: vec![Vec3::ZERO; n],
            position: vec![Vec3::ZERO; n],
            normal: vec![Vec3::ZERO; n],
            alpha: vec![0.0; n],
        }
    }

    /// Number of pixels, `width * height`.
    #[must_use]
    pub fn pixel_count(&self) -> usize {
        self.width as usize * self.height as usize
    }

    /// Row-major index of pixel `(x, y)`, `y = 0` at the top.
    #[must_use]
    pub fn index(&self, x: u32, y: u32) -> usize {
        y as usize * self.width as usize + x as usize
    }

    /// The vector layers with their names, in file-layout order.
    fn vector_layers(&self) -> [(&'static str, &Vec<Vec3>); VECTOR_LAYER_COUNT] {
        [
            ("beauty", &self.beauty),
            ("irradiance", &self.irradiance),
            ("direct", &self.direct),
            ("indirect", &self.indirect),
            ("position", &self.position),
            ("normal", &self.normal),
        ]
    }

    /// Number of NaN or infinite samples over all layers (all components of every
    /// vector layer, plus alpha). Files are written as they are; callers report this.
    #[must_use]
    pub fn non_finite_count(&self) -> usize {
        let vectors: usize = self
            .vector_layers()
            .iter()
            .map(|(_, layer)| layer.iter().flat_map(|v| v.to_array()).filter(|c| !c.is_finite()).count())
            .sum();
        vectors + self.alpha.iter().filter(|a| !a.is_finite()).count()
    }

    /// Checks that every layer holds `width * height` values and the frame is not empty.
    ///
    /// # Errors
    /// [`LayersError::Empty`] or [`LayersError::Size`].
    pub fn validate(&self) -> Result<(), LayersError> {
        let (width, height) = (self.width, self.height);
        let expected = self.pixel_count();
        if expected == 0 {
            return Err(LayersError::Empty { width, height });
        }
        for (layer, values) in self.vector_layers() {
            if values.len() != expected {
                return Err(LayersError::Size { layer, len: values.len(), width, height, expected });
            }
        }
        if self.alpha.len() != expected {
            let len = self.alpha.len();
            return Err(LayersError::Size { layer: "alpha", len, width, height, expected });
        }
        Ok(())
    }

    /// Writes the frame as one linear `f32` EXR file (layout in the module docs).
    ///
    /// Atomic: the image goes to a temporary file in the destination's folder, which is
    /// then renamed over `path`; on any failure the temporary file is removed and `path`
    /// is left as it was.
    ///
    /// # Errors
    /// Inconsistent layer sizes, or the file system / encoder failing.
    pub fn write_exr(&self, path: &Path) -> Result<(), LayersError> {
        self.validate()?;
        let mut channels = SmallVec::new();
        for ((_, values), names) in self.vector_layers().iter().zip(&VECTOR_CHANNELS) {
            for (axis, name) in names.iter().enumerate() {
                let samples: Vec<f32> = values.iter().map(|v| v[axis]).collect();
                channels.push(AnyChannel::new(*name, FlatSamples::F32(samples)));
            }
        }
        channels.push(AnyChannel::new(ALPHA_CHANNEL, FlatSamples::F32(self.alpha.clone())));
        let size = (self.width as usize, self.height as usize);
        let layer = Layer::new(
            size,
            LayerAttributes::default(),
            Encoding::SMALL_LOSSLESS,
            AnyChannels::sort(channels),
        );
        let image = Image::from_layer(layer);

        let temp = temporary_path(path);
        let written = image.write().to_file(&temp);
        if let Err(source) = written {
            remove_quietly(&temp);
            return Err(LayersError::Exr { path: path.to_path_buf(), source });
        }
        fs::rename(&temp, path).map_err(|source| {
            remove_quietly(&temp);
            LayersError::Io { path: path.to_path_buf(), source }
        })
    }

    /// Reads a file written by [`FrameLayers::write_exr`] (or any single-part EXR with
    /// the same channel names; samples of any type are converted to `f32`).
    ///
    /// # Errors
    /// Unreadable file, missing channel, or more than one part.
    pub fn read_exr(path: &Path) -> Result<Self, LayersError> {
        let exr_error = |source| LayersError::Exr { path: path.to_path_buf(), source };
        let image = exr::prelude::read()
            .no_deep_data()
            .largest_resolution_level()
            .all_channels()
            .all_layers()
            .all_attributes()
            .from_file(path)
            .map_err(exr_error)?;
        let layout = |reason: String| LayersError::Layout { path: path.to_path_buf(), reason };
        let [layer] = image.layer_data.as_slice() else {
            return Err(layout(format!("expected one part, found {}", image.layer_data.len())));
        };
        let width = u32::try_from(layer.size.width()).map_err(|_| layout("width too large".into()))?;
        let height = u32::try_from(layer.size.height()).map_err(|_| layout("height too large".into()))?;
        let channel = |name: &'static str| -> Result<Vec<f32>, LayersError> {
            layer
                .channel_data
                .list
                .iter()
                .find(|c| c.name.eq(name))
                .map(|c| c.sample_data.values_as_f32().collect())
                .ok_or(LayersError::MissingChannel { path: path.to_path_buf(), channel: name })
        };
        let vector = |names: &[&'static str; 3]| -> Result<Vec<Vec3>, LayersError> {
            let [x, y, z] = [channel(names[0])?, channel(names[1])?, channel(names[2])?];
            Ok(x.iter().zip(&y).zip(&z).map(|((&x, &y), &z)| Vec3::new(x, y, z)).collect())
        };
        let frame = Self {
            width,
            height,
            beauty: vector(&VECTOR_CHANNELS[0])?,
            irradiance: vector(&VECTOR_CHANNELS[1])?,
            direct: vector(&VECTOR_CHANNELS[2])?,
            indirect: vector(&VECTOR_CHANNELS[3])?,
            position: vector(&VECTOR_CHANNELS[4])?,
            normal: vector(&VECTOR_CHANNELS[5])?,
            alpha: channel(ALPHA_CHANNEL)?,
        };
        frame.validate().map_err(|e| layout(e.to_string()))?;
        Ok(frame)
    }
}

/// A hidden sibling of `path` in the same folder, unique to this process and call, so
/// the final rename stays on one file system and concurrent writers do not collide.
fn temporary_path(path: &Path) -> PathBuf {
    use std::sync::atomic::{AtomicU64, Ordering};
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let name = path.file_name().map_or_else(|| "layers".into(), |n| n.to_string_lossy().into_owned());
    path.with_file_name(format!(".{name}.{}.{n}.tmp", std::process::id()))
}

/// Best-effort clean-up of a temporary file after a failure already being reported.
fn remove_quietly(path: &Path) {
    // The original error is the one worth reporting; a temp file that was never
    // created (the usual case) makes this fail harmlessly.
    let _ = fs::remove_file(path);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch_dir(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("proxygi-layers-{name}-{}", std::process::id()));
        // A leftover from an earlier run would not change the outcome; start clean anyway.
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn sample_frame() -> FrameLayers {
        let (w, h) = (5u32, 3u32);
        let mut f = FrameLayers::zeroed(w, h);
        for i in 0..f.pixel_count() {
            let k = i as f32;
            f.beauty[i] = Vec3::new(k, 1e-3 * k, -k);
            f.irradiance[i] = Vec3::new(1.5 * k, 2.0, 3.0);
            f.direct[i] = Vec3::new(k, 1.0, 1.0e6);
            f.indirect[i] = Vec3::new(0.5 * k, 1.0, 1.0e-6);
            f.position[i] = Vec3::new(-k, k * k, 0.125);
            f.normal[i] = Vec3::new(0.0, 1.0, 0.0);
            f.alpha[i] = (i % 2) as f32;
        }
        f
    }

    /// Bit-exact round trip of every layer (f32 channels, lossless compression), the
    /// exact channel set, row 0 at the top, and no temporary file left behind.
    #[test]
    fn round_trip_is_exact() {
        let dir = scratch_dir("roundtrip");
        let path = dir.join("frame.exr");
        let frame = sample_frame();
        frame.write_exr(&path).unwrap();
        let back = FrameLayers::read_exr(&path).unwrap();
        assert_eq!(back, frame);
        let files: Vec<_> = fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(files, vec![std::ffi::OsString::from("frame.exr")]);

        let meta = exr::meta::MetaData::read_from_file(&path, false).unwrap();
        let [header] = meta.headers.as_slice() else { panic!("one part expected") };
        let mut names: Vec<String> = header.channels.list.iter().map(|c| c.name.to_string()).collect();
        assert!(header.channels.list.iter().all(|c| c.sample_type == exr::meta::attribute::SampleType::F32));
        let mut expected: Vec<String> = channel_names().iter().map(|s| s.to_string()).collect();
        assert_eq!(expected.len(), 19);
        assert_eq!(&expected[..5], ["R", "G", "B", "A", "irradiance.R"]);
        names.sort();
        expected.sort();
        assert_eq!(names, expected);

        // Overwriting an existing file works (rename replaces it).
        let mut second = frame.clone();
        second.alpha[0] = 0.25;
        second.write_exr(&path).unwrap();
        assert_eq!(FrameLayers::read_exr(&path).unwrap().alpha[0], 0.25);
        fs::remove_dir_all(&dir).unwrap();
    }

    /// Writing into a folder that does not exist fails and creates nothing.
    #[test]
    fn failed_write_leaves_nothing() {
        let dir = scratch_dir("failure");
        let missing = dir.join("no-such-folder");
        let err = sample_frame().write_exr(&missing.join("frame.exr")).unwrap_err();
        assert!(matches!(err, LayersError::Exr { .. } | LayersError::Io { .. }), "{err}");
        assert!(!missing.exists());
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 0);
        fs::remove_dir_all(&dir).unwrap();
    }

    /// An existing file survives a failed write (inconsistent layers are refused before
    /// anything is written).
    #[test]
    fn invalid_frame_keeps_the_old_file() {
        let dir = scratch_dir("invalid");
        let path = dir.join("frame.exr");
        let frame = sample_frame();
        frame.write_exr(&path).unwrap();
        let mut bad = frame.clone();
        bad.normal.pop();
        assert!(matches!(bad.write_exr(&path), Err(LayersError::Size { layer: "normal", .. })));
        assert!(matches!(FrameLayers::zeroed(0, 4).write_exr(&path), Err(LayersError::Empty { .. })));
        assert_eq!(FrameLayers::read_exr(&path).unwrap(), frame);
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 1);
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn counts_non_finite_values() {
        let mut frame = sample_frame();
        assert_eq!(frame.non_finite_count(), 0);
        frame.direct[2].y = f32::NAN;
        frame.normal[0].x = f32::INFINITY;
        frame.alpha[1] = f32::NEG_INFINITY;
        assert_eq!(frame.non_finite_count(), 3);
        // Written as they are: NaN survives the round trip.
        let dir = scratch_dir("nonfinite");
        let path = dir.join("nan.exr");
        frame.write_exr(&path).unwrap();
        let back = FrameLayers::read_exr(&path).unwrap();
        assert!(back.direct[2].y.is_nan() && back.normal[0].x == f32::INFINITY);
        assert_eq!(back.non_finite_count(), 3);
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn missing_channel_is_reported() {
        let dir = scratch_dir("missing");
        let path = dir.join("rgba.exr");
        let channels = SmallVec::from_vec(
            ["R", "G", "B", "A"].map(|n| AnyChannel::new(n, FlatSamples::F32(vec![0.5; 4]))).to_vec(),
        );
        let layer = Layer::new(
            (2, 2),
            LayerAttributes::default(),
            Encoding::UNCOMPRESSED,
            AnyChannels::sort(channels),
        );
        Image::from_layer(layer).write().to_file(&path).unwrap();
        let err = FrameLayers::read_exr(&path).unwrap_err();
        assert!(matches!(err, LayersError::MissingChannel { channel: "irradiance.R", .. }), "{err}");
        fs::remove_dir_all(&dir).unwrap();
    }
}
