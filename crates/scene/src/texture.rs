//! Decoding of base-colour textures (PNG, JPEG) to RGBA8, with the size checked from the
//! header before any pixel memory is allocated.

use std::io::Cursor;
use std::path::Path;

use glam::{Vec2, Vec3};
use image::{ImageReader, Limits};

use crate::limits::{self, MAX_BYTES, MAX_IMAGE_SIDE};
use crate::model::Texture;
use crate::SceneError;

/// Decodes a PNG or JPEG (format guessed from the bytes) to sRGB RGBA8.
pub fn decode_texture(bytes: &[u8], path: &Path) -> Result<Texture, SceneError> {
    limits::catch_panics(path, || {
        let reader = || {
            ImageReader::new(Cursor::new(bytes)).with_guessed_format().map_err(|e| SceneError::image(path, e))
        };
        let (width, height) = reader()?.into_dimensions().map_err(|e| SceneError::image(path, e))?;
        limits::check_image_size(path, u64::from(width), u64::from(height))?;
        let mut decoder = reader()?;
        let mut lim = Limits::default();
        lim.max_image_width = Some(MAX_IMAGE_SIDE as u32);
        lim.max_image_height = Some(MAX_IMAGE_SIDE as u32);
        lim.max_alloc = Some(MAX_BYTES);
        decoder.limits(lim);
        let rgba = decoder.decode().map_err(|e| SceneError::image(path, e))?.to_rgba8();
        Ok(Texture { width: rgba.width(), height: rgba.height(), rgba8: rgba.into_raw() })
    })
}

/// sRGB transfer function, decoding: 8-bit code to linear [0, 1].
#[must_use]
pub fn srgb_to_linear(c: u8) -> f32 {
    let c = f32::from(c) / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

impl Texture {
    /// Linear RGB at texture coordinate `uv` (nearest texel, wrapping); white for an empty
    /// or inconsistent texture.
    #[must_use]
    pub fn sample_linear_rgb(&self, uv: Vec2) -> Vec3 {
        let (w, h) = (self.width as usize, self.height as usize);
        if w == 0 || h == 0 || self.rgba8.len() != 4 * w * h {
            return Vec3::ONE;
        }
        let wrap = |x: f32, n: usize| -> usize {
            let i = (x.rem_euclid(1.0) * n as f32) as usize;
            i.min(n - 1)
        };
        let uv = if uv.is_finite() { uv } else { Vec2::ZERO };
        let k = 4 * (wrap(uv.y, h) * w + wrap(uv.x, w));
        Vec3::new(
            srgb_to_linear(self.rgba8[k]),
            srgb_to_linear(self.rgba8[k + 1]),
            srgb_to_linear(self.rgba8[k + 2]),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_decoding_matches_the_standard_at_its_anchors() {
        // IEC 61966-2-1: code 0 -> 0, 255 -> 1, and 0.5 linear is code 187.5 (0.7354 encoded).
        assert_eq!(srgb_to_linear(0), 0.0);
        assert!((srgb_to_linear(255) - 1.0).abs() < 1e-6);
        assert!((srgb_to_linear(188) - 0.5029).abs() < 1e-3);
    }

    #[test]
    fn garbage_bytes_are_an_error_naming_the_texture() {
        let err = decode_texture(b"not an image at all", Path::new("skin.png")).unwrap_err();
        assert!(err.to_string().contains("skin.png"), "{err}");
    }
}
