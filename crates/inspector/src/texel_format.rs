//! Decoding read-back texels: the byte layout of each texture format the probes read, and
//! its values as one `f32` per channel (IEEE 754 halves expanded exactly).

use super::readback::{ProbeError, TexelValue};

/// Scalar encodings of the formats the probe decodes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Scalar {
    F32,
    F16,
    Unorm8,
    U32,
    I32,
}

/// `(bytes per texel, channels, scalar)` of a decodable format.
fn texel_layout(format: wgpu::TextureFormat) -> Option<(u32, usize, Scalar)> {
    use wgpu::TextureFormat as F;
    Some(match format {
        F::R32Float | F::Depth32Float => (4, 1, Scalar::F32),
        F::Rg32Float => (8, 2, Scalar::F32),
        F::Rgba32Float => (16, 4, Scalar::F32),
        F::R16Float => (2, 1, Scalar::F16),
        F::Rg16Float => (4, 2, Scalar::F16),
        F::Rgba16Float => (8, 4, Scalar::F16),
        F::R8Unorm => (1, 1, Scalar::Unorm8),
        F::Rg8Unorm => (2, 2, Scalar::Unorm8),
        F::Rgba8Unorm | F::Rgba8UnormSrgb | F::Bgra8Unorm | F::Bgra8UnormSrgb => (4, 4, Scalar::Unorm8),
        F::R32Uint => (4, 1, Scalar::U32),
        F::Rg32Uint => (8, 2, Scalar::U32),
        F::Rgba32Uint => (16, 4, Scalar::U32),
        F::R32Sint => (4, 1, Scalar::I32),
        F::Rgba32Sint => (16, 4, Scalar::I32),
        _ => return None,
    })
}

/// `(bytes per texel, channels)` of a format [`decode_texel`] decodes.
#[must_use]
pub fn texel_size(format: wgpu::TextureFormat) -> Option<(u32, usize)> {
    texel_layout(format).map(|(bytes, channels, _)| (bytes, channels))
}

/// Decodes the first texel of `bytes` in `format` into one `f32` per channel (stored
/// values: sRGB formats are not linearized, BGRA is reordered to RGBA).
///
/// # Errors
/// [`ProbeError::Format`] for formats without a decoder or too few bytes.
pub fn decode_texel(format: wgpu::TextureFormat, bytes: &[u8]) -> TexelValue {
    let (size, channels, scalar) = texel_layout(format).ok_or(ProbeError::Format(format))?;
    let bytes = bytes.get(..size as usize).ok_or(ProbeError::Format(format))?;
    let width = size as usize / channels;
    let mut values: Vec<f32> = bytes
        .chunks_exact(width)
        .map(|c| match scalar {
            Scalar::F32 => f32::from_le_bytes([c[0], c[1], c[2], c[3]]),
            Scalar::F16 => f16_to_f32(u16::from_le_bytes([c[0], c[1]])),
            Scalar::Unorm8 => f32::from(c[0]) / 255.0,
            Scalar::U32 => u32::from_le_bytes([c[0], c[1], c[2], c[3]]) as f32,
            Scalar::I32 => i32::from_le_bytes([c[0], c[1], c[2], c[3]]) as f32,
        })
        .collect();
    if matches!(format, wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb) {
        values.swap(0, 2);
    }
    Ok(values)
}

/// IEEE 754 binary16 to binary32 (exact: every half is a float).
fn f16_to_f32(bits: u16) -> f32 {
    let sign = if bits & 0x8000 != 0 { -1.0 } else { 1.0 };
    let exponent = i32::from((bits >> 10) & 0x1f);
    let mantissa = f32::from(bits & 0x3ff);
    match exponent {
        0 => sign * mantissa * 2f32.powi(-24),
        31 if mantissa == 0.0 => sign * f32::INFINITY,
        31 => f32::NAN,
        e => sign * (1.0 + mantissa / 1024.0) * 2f32.powi(e - 15),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn halves_decode_exactly() {
        // Bit patterns from the IEEE 754 binary16 definition.
        assert_eq!(f16_to_f32(0x3c00), 1.0);
        assert_eq!(f16_to_f32(0xc000), -2.0);
        assert_eq!(f16_to_f32(0x3555), 0.333_251_95);
        assert_eq!(f16_to_f32(0x0001), 2f32.powi(-24), "smallest subnormal");
        assert_eq!(f16_to_f32(0x7bff), 65504.0, "largest finite");
        assert_eq!(f16_to_f32(0x7c00), f32::INFINITY);
        assert!(f16_to_f32(0x7e00).is_nan());
    }

    #[test]
    fn texels_decode_per_format() {
        let mut bytes = Vec::new();
        for v in [1.5f32, -2.0, 0.25, 8.0] {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
        assert_eq!(decode_texel(wgpu::TextureFormat::Rgba32Float, &bytes), Ok(vec![1.5, -2.0, 0.25, 8.0]));
        assert_eq!(decode_texel(wgpu::TextureFormat::R32Float, &bytes), Ok(vec![1.5]));
        assert_eq!(
            decode_texel(wgpu::TextureFormat::Bgra8Unorm, &[0, 51, 255, 255]),
            Ok(vec![1.0, 0.2, 0.0, 1.0])
        );
        assert_eq!(
            decode_texel(wgpu::TextureFormat::Rgba16Float, &[0, 0x3c, 0, 0xc0, 0, 0, 0, 0x3c]),
            Ok(vec![1.0, -2.0, 0.0, 1.0])
        );
        assert_eq!(
            decode_texel(wgpu::TextureFormat::Depth24Plus, &bytes),
            Err(ProbeError::Format(wgpu::TextureFormat::Depth24Plus))
        );
    }
}
