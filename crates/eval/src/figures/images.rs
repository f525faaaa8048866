//! The figures' images: tone mapping of linear layers, false-colour error maps, panels laid
//! side by side with captions, magnified crops, and atomic PNG writing.
//!
//! The tone map is the composite pass's (`crates/passes/src/composite/composite.wgsl`):
//! exposure, Stephen Hill's ACES fit ([`proxygi_core::tone_map::aces_fitted`]), sRGB
//! encoding, so figure images look like the renderer's output.

use std::path::Path;

use anyhow::Context;
use glam::Vec3;
use image::{Rgb, RgbImage};
use plotters::prelude::*;
use proxygi_core::tone_map::aces_fitted;

use super::plot::{ensure_font, FONT};

/// Background of panels and the gaps between them.
const PAPER: Rgb<u8> = Rgb([255, 255, 255]);
/// Where an image shows nothing that is compared (background, masked pixels).
pub const PAPER_GREY: Rgb<u8> = Rgb([200, 200, 200]);
/// Height of a panel's caption strip, pixels.
const CAPTION: u32 = 22;
/// Gap between panels, pixels.
const GAP: u32 = 6;

/// sRGB encoding of one linear channel in `[0, 1]`, to 8 bits.
#[must_use]
pub fn srgb8(linear: f32) -> u8 {
    let c = linear.clamp(0.0, 1.0);
    let s = if c <= 0.003_130_8 { 12.92 * c } else { 1.055 * c.powf(1.0 / 2.4) - 0.055 };
    (s * 255.0 + 0.5) as u8
}

/// Tone-maps linear `values` (row-major, `width x height`) times `exposure`; pixels outside
/// `mask` (when given) are drawn in `background`.
#[must_use]
pub fn tone_map(
    values: &[Vec3],
    width: u32,
    height: u32,
    exposure: f32,
    mask: Option<&[bool]>,
    background: Rgb<u8>,
) -> RgbImage {
    RgbImage::from_fn(width, height, |x, y| {
        let i = (y * width + x) as usize;
        if mask.is_some_and(|m| !m[i]) {
            return background;
        }
        let c = aces_fitted(values[i] * exposure);
        Rgb([srgb8(c.x), srgb8(c.y), srgb8(c.z)])
    })
}

/// The exposure that maps the `percentile` of the luminance of `values` over `mask` to the
/// tone curve's mid-range (0.8 before the ACES fit): a common exposure for images compared
/// side by side. 1 when nothing is covered.
#[must_use]
pub fn auto_exposure(values: &[Vec3], mask: &[bool], percentile: f64) -> f32 {
    let mut lum: Vec<f32> = values
        .iter()
        .zip(mask)
        .filter(|(_, m)| **m)
        .map(|(v, _)| v.dot(Vec3::new(0.2126, 0.7152, 0.0722)))
        .filter(|l| l.is_finite())
        .collect();
    if lum.is_empty() {
        return 1.0;
    }
    lum.sort_by(f32::total_cmp);
    let k = ((lum.len() - 1) as f64 * percentile.clamp(0.0, 1.0)).round() as usize;
    let level = lum[k];
    if level > 0.0 {
        0.8 / level
    } else {
        1.0
    }
}

/// A perceptually ordered false-colour map of `t` in `[0, 1]` (black, purple, orange,
/// yellow-white: the magma colormap's shape, as FLIP shows errors).
#[must_use]
pub fn heat(t: f32) -> Rgb<u8> {
    const STOPS: [(f32, [f32; 3]); 5] = [
        (0.0, [0.0, 0.0, 0.02]),
        (0.25, [0.32, 0.07, 0.50]),
        (0.5, [0.72, 0.21, 0.47]),
        (0.75, [0.98, 0.53, 0.38]),
        (1.0, [0.99, 0.99, 0.75]),
    ];
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 1.0 };
    let k = STOPS.iter().rposition(|(s, _)| *s <= t).unwrap_or(0).min(STOPS.len() - 2);
    let (s0, c0) = STOPS[k];
    let (s1, c1) = STOPS[k + 1];
    let f = (t - s0) / (s1 - s0);
    let c = |i: usize| ((c0[i] + (c1[i] - c0[i]) * f) * 255.0 + 0.5) as u8;
    Rgb([c(0), c(1), c(2)])
}

/// A false-colour map of per-pixel scalars `values / full_scale` (grey where `mask` is false).
#[must_use]
pub fn heat_map(values: &[f32], width: u32, height: u32, full_scale: f32, mask: Option<&[bool]>) -> RgbImage {
    RgbImage::from_fn(width, height, |x, y| {
        let i = (y * width + x) as usize;
        if mask.is_some_and(|m| !m[i]) {
            return Rgb([96, 96, 96]);
        }
        heat(values[i] / full_scale)
    })
}

/// `|a - b|` (RGB length) per pixel.
#[must_use]
pub fn difference(a: &[Vec3], b: &[Vec3]) -> Vec<f32> {
    a.iter().zip(b).map(|(x, y)| (*x - *y).length()).collect()
}

/// The `w x h` crop of `image` at `(x, y)`, magnified `zoom` times (nearest neighbour).
#[must_use]
pub fn crop_zoom(image: &RgbImage, x: u32, y: u32, w: u32, h: u32, zoom: u32) -> RgbImage {
    RgbImage::from_fn(w * zoom, h * zoom, |cx, cy| {
        let sx = (x + cx / zoom).min(image.width() - 1);
        let sy = (y + cy / zoom).min(image.height() - 1);
        *image.get_pixel(sx, sy)
    })
}

/// Draws the outline of the rectangle `(x, y, w, h)` into `image` (2 pixels wide).
pub fn outline(image: &mut RgbImage, x: u32, y: u32, w: u32, h: u32, colour: Rgb<u8>) {
    for t in 0..2 {
        for i in x..(x + w).min(image.width()) {
            for j in [y + t, (y + h).saturating_sub(1 + t)] {
                if j < image.height() {
                    image.put_pixel(i, j, colour);
                }
            }
        }
        for j in y..(y + h).min(image.height()) {
            for i in [x + t, (x + w).saturating_sub(1 + t)] {
                if i < image.width() {
                    image.put_pixel(i, j, colour);
                }
            }
        }
    }
}

/// One captioned panel of a figure.
pub struct Panel {
    pub image: RgbImage,
    pub caption: String,
}

impl Panel {
    /// `image` with `caption` under it.
    #[must_use]
    pub fn new(image: RgbImage, caption: impl Into<String>) -> Self {
        Self { image, caption: caption.into() }
    }
}

/// Lays `rows` of panels out on a white sheet, each with its caption underneath, and
/// writes the sheet as PNG.
///
/// # Errors
/// Drawing or writing fails.
pub fn write_sheet(path: &Path, rows: &[Vec<Panel>]) -> anyhow::Result<()> {
    let row_heights: Vec<u32> =
        rows.iter().map(|r| r.iter().map(|p| p.image.height()).max().unwrap_or(0) + CAPTION).collect();
    let width =
        rows.iter().map(|r| r.iter().map(|p| p.image.width() + GAP).sum::<u32>() + GAP).max().unwrap_or(GAP);
    let height = row_heights.iter().map(|h| h + GAP).sum::<u32>() + GAP;
    let mut sheet = RgbImage::from_pixel(width, height, PAPER);
    let mut captions = Vec::new();
    let mut y = GAP;
    for (row, row_height) in rows.iter().zip(&row_heights) {
        let mut x = GAP;
        for panel in row {
            image::imageops::replace(&mut sheet, &panel.image, i64::from(x), i64::from(y));
            // Small panels get smaller type, so captions do not run into their neighbours.
            let fit = (f64::from(panel.image.width() + GAP)
                / (0.5 * panel.caption.chars().count().max(1) as f64))
                .floor();
            captions.push((x, y + panel.image.height() + 3, fit.clamp(9.0, 15.0), panel.caption.clone()));
            x += panel.image.width() + GAP;
        }
        y += row_height + GAP;
    }
    ensure_font();
    {
        let buffer: &mut [u8] = &mut sheet;
        let root = BitMapBackend::with_buffer(buffer, (width, height)).into_drawing_area();
        for (x, y, size, text) in captions {
            let style = TextStyle::from((FONT, size).into_font()).color(&BLACK);
            root.draw_text(&text, &style, (x as i32, y as i32))
                .map_err(|e| anyhow::anyhow!("drawing a caption: {e}"))?;
        }
        root.present().map_err(|e| anyhow::anyhow!("drawing captions: {e}"))?;
    }
    write_png(path, &sheet)
}

/// Writes `image` as PNG atomically (a temporary file beside it, then a rename).
///
/// # Errors
/// Encoding or writing fails.
pub fn write_png(path: &Path, image: &RgbImage) -> anyhow::Result<()> {
    let name = path.file_name().map_or_else(|| "figure".into(), |n| n.to_string_lossy().into_owned());
    let temp = path.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
    image
        .save_with_format(&temp, image::ImageFormat::Png)
        .with_context(|| format!("cannot write {}", temp.display()))?;
    std::fs::rename(&temp, path)
        .with_context(|| format!("cannot rename {} to {}", temp.display(), path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tone_curve_is_monotone_and_bounded() {
        let mut last = 0.0;
        for i in 0..100 {
            let v = aces_fitted(Vec3::splat(i as f32 * 0.1)).x;
            assert!((0.0..=1.0).contains(&v) && v >= last);
            last = v;
        }
        assert_eq!(srgb8(0.0), 0);
        assert_eq!(srgb8(1.0), 255);
        // sRGB of 0.5 linear is 0.7354.
        assert_eq!(srgb8(0.5), 188);
    }

    #[test]
    fn heat_runs_dark_to_bright() {
        let lum = |c: Rgb<u8>| u32::from(c[0]) + u32::from(c[1]) + u32::from(c[2]);
        let mut last = 0;
        for i in 0..=20 {
            let l = lum(heat(i as f32 / 20.0));
            assert!(l >= last, "{i}");
            last = l;
        }
    }
}
