//! Environment maps: decoding equirectangular EXR (exr crate, every compression including
//! DWAB) and Radiance `.hdr` (image crate) images, and their projection to SH order 4.
//!
//! Equirect mapping (project-wide): direction `d` sits at `u = 0.5 + atan2(d.x, -d.z)/(2 pi)`,
//! `v = acos(d.y)/pi`, row 0 at the top (+Y). The SH convention is the core's (real,
//! orthonormal, Condon-Shortley phase, index `l*l + l + m`, docs/method.md section 2); the
//! projection itself, with solid-angle weights per texel, is `proxygi_core::project`.
//!
//! Rotation: `rotation_y_deg = a` turns the environment by the right-handed rotation
//! `R_y(a)` about +Y, so the radiance arriving from `d` is `intensity * L_src(R_y(-a) d)`.
//! [`Environment::sh`] has intensity and rotation applied; [`Environment::image`] is the
//! unscaled, unrotated source, and [`Environment::image_radiance`] applies both.

use std::f32::consts::PI;
use std::io::Cursor;
use std::path::Path;
use std::sync::Arc;

use glam::{DMat3, DVec3, Quat, Vec2, Vec3};
use image::ImageDecoder;
use proxygi_core::ground::{GroundModel, GroundPlane};
use proxygi_core::lit_cosine::{LitCosine, TransferModel};
use proxygi_core::shader::Lighting;
use proxygi_core::ShadeParams;

use crate::limits::{self, check_image_size};
use crate::model::{EnvImage, Environment};
use crate::SceneError;

/// SH order of the stored environment (16 coefficients).
pub const ENV_SH_ORDER: usize = 4;

const EXR_MAGIC: [u8; 4] = [0x76, 0x2f, 0x31, 0x01];

/// Unit direction at equirect coordinates `(u, v)` in [0, 1]^2 (the inverse of [`equirect_uv`]).
#[must_use]
pub fn equirect_direction(uv: Vec2) -> Vec3 {
    let theta = uv.y * PI;
    let phi = (uv.x - 0.5) * 2.0 * PI;
    Vec3::new(theta.sin() * phi.sin(), theta.cos(), -theta.sin() * phi.cos())
}

/// Equirect coordinates of unit direction `d` (the project's mapping, see module docs).
#[must_use]
pub fn equirect_uv(d: Vec3) -> Vec2 {
    Vec2::new(0.5 + d.x.atan2(-d.z) / (2.0 * PI), d.y.clamp(-1.0, 1.0).acos() / PI)
}

/// Loads an equirect `.exr` or `.hdr`, projects it to SH order 4 with `intensity` and a
/// rotation of `rotation_y_deg` about +Y applied (see the module docs).
pub fn load_environment(path: &Path, intensity: f32, rotation_y_deg: f32) -> Result<Environment, SceneError> {
    let image = load_env_image(path)?;
    environment_from_image(Arc::new(image), intensity, rotation_y_deg, path)
}

/// Reads and decodes an `.exr` or `.hdr` file (format chosen by its first bytes).
pub fn load_env_image(path: &Path) -> Result<EnvImage, SceneError> {
    let bytes = limits::read_file(path)?;
    decode_env_image(&bytes, path)
}

/// Decodes an EXR or Radiance HDR from memory, telling them apart by their magic bytes;
/// `path` names the source in errors.
pub fn decode_env_image(bytes: &[u8], path: &Path) -> Result<EnvImage, SceneError> {
    if bytes.starts_with(&EXR_MAGIC) {
        decode_exr(bytes, path)
    } else if bytes.starts_with(b"#?") {
        decode_hdr(bytes, path)
    } else {
        Err(SceneError::UnsupportedFormat { path: path.to_path_buf(), expected: "OpenEXR or Radiance HDR" })
    }
}

/// Decodes the first valid layer of an OpenEXR image (R, G, B required, A ignored) at its
/// largest resolution level. The header's size is checked before the pixels are read.
pub fn decode_exr(bytes: &[u8], path: &Path) -> Result<EnvImage, SceneError> {
    use exr::prelude::traits::{ReadChannels as _, ReadLayers as _};
    limits::catch_panics(path, || {
        let meta = exr::meta::MetaData::read_from_buffered(Cursor::new(bytes), false)
            .map_err(|e| SceneError::image(path, e))?;
        if meta.headers.is_empty() {
            return Err(SceneError::image(path, "EXR has no layers"));
        }
        for header in meta.headers.iter() {
            check_image_size(path, header.layer_size.width() as u64, header.layer_size.height() as u64)?;
        }
        let image = exr::prelude::read()
            .no_deep_data()
            .largest_resolution_level()
            .rgba_channels(
                |size, _| EnvImage {
                    width: size.width() as u32,
                    height: size.height() as u32,
                    pixels: vec![[0.0; 3]; size.width() * size.height()],
                },
                |img: &mut EnvImage, pos, (r, g, b, _a): (f32, f32, f32, f32)| {
                    img.pixels[pos.y() * img.width as usize + pos.x()] = [r, g, b];
                },
            )
            .first_valid_layer()
            .all_attributes()
            .from_buffered(Cursor::new(bytes))
            .map_err(|e| SceneError::image(path, e))?;
        validate_pixels(image.layer_data.channel_data.pixels, path)
    })
}

/// Decodes a Radiance RGBE `.hdr` image; the header's size is checked before decoding.
pub fn decode_hdr(bytes: &[u8], path: &Path) -> Result<EnvImage, SceneError> {
    limits::catch_panics(path, || {
        let decoder = image::codecs::hdr::HdrDecoder::new(Cursor::new(bytes))
            .map_err(|e| SceneError::image(path, e))?;
        let (width, height) = decoder.dimensions();
        check_image_size(path, u64::from(width), u64::from(height))?;
        let rgb =
            image::DynamicImage::from_decoder(decoder).map_err(|e| SceneError::image(path, e))?.into_rgb32f();
        let pixels = rgb.pixels().map(|p| p.0).collect();
        validate_pixels(EnvImage { width, height, pixels }, path)
    })
}

/// Rejects non-finite texels and clamps negative ones (radiance is never negative).
fn validate_pixels(mut image: EnvImage, path: &Path) -> Result<EnvImage, SceneError> {
    let w = image.width as usize;
    for (i, p) in image.pixels.iter_mut().enumerate() {
        if !p.iter().all(|c| c.is_finite()) {
            return Err(SceneError::image(
                path,
                format!("texel ({}, {}) is not finite: {p:?}", i % w, i / w),
            ));
        }
        *p = p.map(|c| c.max(0.0));
    }
    Ok(image)
}

/// Builds an [`Environment`] from an equirect image: projects `intensity * L(R_y(-a) d)` to
/// SH order 4 and splits its sun off ([`crate::sun`]). `path` names the source in errors.
pub fn environment_from_image(
    image: Arc<EnvImage>,
    intensity: f32,
    rotation_y_deg: f32,
    path: &Path,
) -> Result<Environment, SceneError> {
    check_intensity_rotation(intensity, rotation_y_deg, path)?;
    let (w, h) = (image.width as usize, image.height as usize);
    if w == 0 || h == 0 || image.pixels.len() != w * h {
        return Err(SceneError::image(path, format!("{w} x {h} image with {} texels", image.pixels.len())));
    }
    // Rotating about +Y shifts longitude: output texel x reads the source at
    // x + a/360 * width (continuous texel coordinates), interpolated linearly along the row.
    let shift = (rotation_y_deg / 360.0).rem_euclid(1.0) * w as f32;
    let coeffs = proxygi_core::project::project_equirect(ENV_SH_ORDER, w, h, |x, y| {
        let xs = x as f32 + shift;
        let x0 = xs.floor();
        let f = xs - x0;
        let i0 = (x0 as usize) % w;
        let i1 = (i0 + 1) % w;
        let (a, b) = (image.pixels[y * w + i0], image.pixels[y * w + i1]);
        [0, 1, 2].map(|c| intensity * (a[c] + f * (b[c] - a[c])))
    });
    let mut sh = [Vec3::ZERO; 16];
    for (s, c) in sh.iter_mut().zip(coeffs) {
        *s = c.as_vec3();
    }
    let turn = glam::DMat3::from_rotation_y(f64::from(rotation_y_deg).to_radians());
    let sun = crate::sun::extract_sun(&image).map(|sun| sun.scaled(intensity).rotated(turn));
    Ok(Environment { sh, image: Some(image), sun, intensity, rotation_y_deg })
}

/// Builds an [`Environment`] from 9 or 16 RGB SH coefficients in the project's convention
/// (missing band-3 coefficients are zero). `path` names the source in errors.
pub fn environment_from_sh(coeffs: &[[f32; 3]], path: &Path) -> Result<Environment, SceneError> {
    if coeffs.len() != 9 && coeffs.len() != 16 {
        return Err(SceneError::invalid(
            path,
            "environment.sh",
            format!("need 9 or 16 RGB coefficients (SH order 3 or 4), got {}", coeffs.len()),
        ));
    }
    if let Some(i) = coeffs.iter().position(|c| !c.iter().all(|x| x.is_finite())) {
        return Err(SceneError::invalid(path, format!("environment.sh[{i}]"), "not finite"));
    }
    let mut sh = [Vec3::ZERO; 16];
    for (s, c) in sh.iter_mut().zip(coeffs) {
        *s = Vec3::from(*c);
    }
    Ok(Environment { sh, image: None, sun: None, intensity: 1.0, rotation_y_deg: 0.0 })
}

fn check_intensity_rotation(intensity: f32, rotation_y_deg: f32, path: &Path) -> Result<(), SceneError> {
    if !(intensity.is_finite() && intensity >= 0.0) {
        return Err(SceneError::invalid(
            path,
            "environment.intensity",
            format!("must be finite and >= 0, got {intensity}"),
        ));
    }
    if !rotation_y_deg.is_finite() {
        return Err(SceneError::invalid(path, "environment.rotation_y_deg", "must be finite"));
    }
    Ok(())
}

impl EnvImage {
    /// Bilinear lookup at equirect coordinates (wrapping in `u`, clamped in `v`); black for
    /// an empty or inconsistent image.
    #[must_use]
    pub fn sample(&self, uv: Vec2) -> Vec3 {
        let (w, h) = (self.width as usize, self.height as usize);
        if w == 0 || h == 0 || self.pixels.len() != w * h {
            return Vec3::ZERO;
        }
        let x = uv.x.rem_euclid(1.0) * w as f32 - 0.5;
        let y = (uv.y.clamp(0.0, 1.0) * h as f32 - 0.5).clamp(0.0, (h - 1) as f32);
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let xi = |dx: i64| ((x0 as i64 + dx).rem_euclid(w as i64)) as usize;
        let yi = |dy: usize| (y0 as usize + dy).min(h - 1);
        let p = |xx: usize, yy: usize| Vec3::from(self.pixels[yy * w + xx]);
        let top = p(xi(0), yi(0)).lerp(p(xi(1), yi(0)), fx);
        let bottom = p(xi(0), yi(1)).lerp(p(xi(1), yi(1)), fx);
        top.lerp(bottom, fy)
    }
}

/// Cells around the equator of [`Environment::light_samples`]; half as many from pole to pole.
pub const LIGHT_SAMPLE_GRID: usize = 128;

impl Environment {
    /// The image as directional samples for [`LitCosine`]: texels summed into cells of a
    /// [`LIGHT_SAMPLE_GRID`] x `LIGHT_SAMPLE_GRID / 2` grid, each its power `sum L dw` (exact
    /// texel solid angles) at its power-weighted mean direction, so a sun keeps its power and
    /// direction; intensity and rotation applied. `None` for SH-only environments.
    #[must_use]
    pub fn light_samples(&self) -> Option<Vec<(DVec3, DVec3)>> {
        let image = self.image.as_ref()?;
        let (w, h) = (image.width as usize, image.height as usize);
        let (cw, ch) = (LIGHT_SAMPLE_GRID.min(w), (LIGHT_SAMPLE_GRID / 2).min(h));
        let turn = DMat3::from_rotation_y(f64::from(self.rotation_y_deg).to_radians());
        let mut cells = vec![(DVec3::ZERO, DVec3::ZERO, DVec3::ZERO); cw * ch];
        let dphi = std::f64::consts::TAU / w as f64;
        for row in 0..h {
            let cos = |r: usize| (std::f64::consts::PI * r as f64 / h as f64).cos();
            let omega = dphi * (cos(row) - cos(row + 1));
            let v = (row as f64 + 0.5) / h as f64;
            for col in 0..w {
                let d = proxygi_core::project::equirect_direction((col as f64 + 0.5) / w as f64, v);
                let l = Vec3::from(image.pixels[row * w + col]).as_dvec3() * omega;
                let cell = &mut cells[(row * ch / h) * cw + col * cw / w];
                cell.0 += l;
                cell.1 += d * (l.x + l.y + l.z);
                cell.2 += d;
            }
        }
        let scale = f64::from(self.intensity);
        Some(
            cells
                .into_iter()
                .filter(|(power, _, _)| power.max_element() > 0.0)
                .map(|(power, weighted, mean)| {
                    let d = weighted.try_normalize().or_else(|| mean.try_normalize()).unwrap_or(DVec3::Y);
                    (turn * d, power * scale)
                })
                .collect(),
        )
    }

    /// The shading lighting of this environment for `params`: its SH, its sun split off
    /// under `SunModel::Directional`, and its exact transfer ([`LitCosine`]) under
    /// `TransferModel::Exact` (docs/method.md section 5).
    /// With a `ground` under `GroundModel::Reflecting`, seen from above it
    /// (`Lighting::of_environment`): the transfer made from the samples above its horizon, the
    /// ground lit by the whole sky (exactly from the image's samples, else from the SH).
    #[must_use]
    pub fn lighting(&self, params: &ShadeParams, ground: Option<&GroundPlane>) -> Lighting {
        let ground = ground.filter(|_| params.ground == GroundModel::Reflecting);
        let samples = self.light_samples();
        let light = ground.map(|g| {
            g.light(
                samples
                    .as_ref()
                    .map_or_else(|| g.irradiance_from_sh(&self.sh), |s| g.irradiance_from_samples(s)),
            )
        });
        let lit = (params.transfer == TransferModel::Exact).then_some(samples).flatten().map(|samples| {
            let above = ground.map(|g| g.samples_above(&samples));
            Arc::new(LitCosine::from_samples(above.as_deref().unwrap_or(&samples)))
        });
        Lighting::of_environment(self.sh, self.sun.as_ref(), lit, params, light)
    }

    /// Radiance arriving from unit direction `d` according to the source image, with
    /// intensity and rotation applied; `None` for SH-only environments.
    #[must_use]
    pub fn image_radiance(&self, d: Vec3) -> Option<Vec3> {
        let image = self.image.as_ref()?;
        let src = Quat::from_rotation_y(-self.rotation_y_deg.to_radians()) * d;
        Some(self.intensity * image.sample(equirect_uv(src)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equirect_mapping_matches_the_project_convention() {
        // +Y is the top row (any u), -Z the centre column, +X a quarter turn right of it.
        let close = |a: Vec2, b: Vec2| (a - b).length() < 1e-6;
        assert!(equirect_uv(Vec3::Y).y.abs() < 1e-6 && (equirect_uv(-Vec3::Y).y - 1.0).abs() < 1e-6);
        assert!(close(equirect_uv(-Vec3::Z), Vec2::new(0.5, 0.5)));
        assert!(close(equirect_uv(Vec3::X), Vec2::new(0.75, 0.5)));
        for uv in [Vec2::new(0.1, 0.3), Vec2::new(0.8, 0.9)] {
            assert!(close(equirect_uv(equirect_direction(uv)), uv));
        }
    }

    /// Direction of the band-1 SH vector: `y_1,-1 = -c y`, `y_1,0 = c z`, `y_1,1 = -c x`.
    fn band1_direction(sh: &[Vec3; 16]) -> Vec3 {
        Vec3::new(-sh[3].x, -sh[1].x, sh[2].x).normalize()
    }

    fn spot_image() -> EnvImage {
        let (w, h) = (64usize, 32usize);
        let mut pixels = vec![[0.01; 3]; w * h];
        for y in 11..14 {
            for x in 17..20 {
                pixels[y * w + x] = [50.0; 3];
            }
        }
        EnvImage { width: w as u32, height: h as u32, pixels }
    }

    #[test]
    fn rotation_about_y_turns_the_lighting_by_r_y() {
        let image = Arc::new(spot_image());
        let p = Path::new("spot");
        let base = band1_direction(&environment_from_image(image.clone(), 1.0, 0.0, p).unwrap().sh);
        // 90 degrees is a shift by exactly 16 texels: the rotated projection is exact.
        let turned = band1_direction(&environment_from_image(image.clone(), 1.0, 90.0, p).unwrap().sh);
        let expected = Quat::from_rotation_y(90f32.to_radians()) * base;
        assert!((turned - expected).length() < 1e-4, "{turned} vs {expected}");
        // 50 degrees shifts by 8.9 texels with linear interpolation, which blurs the spot
        // slightly but keeps its centroid: allow 0.01 rad.
        let turned = band1_direction(&environment_from_image(image.clone(), 1.0, 50.0, p).unwrap().sh);
        let expected = Quat::from_rotation_y(50f32.to_radians()) * base;
        assert!((turned - expected).length() < 1e-2, "{turned} vs {expected}");
        // The image lookup applies the same rotation: the spot's own direction, turned.
        let env = environment_from_image(image, 2.0, 90.0, p).unwrap();
        let spot = equirect_direction(Vec2::new(18.5 / 64.0, 12.5 / 32.0));
        let seen = env.image_radiance(Quat::from_rotation_y(90f32.to_radians()) * spot).unwrap();
        assert!((seen - Vec3::splat(100.0)).length() < 1e-3, "{seen}");
    }

    #[test]
    fn sh_coefficient_counts_other_than_9_or_16_are_rejected() {
        let err = environment_from_sh(&[[0.0; 3]; 15], Path::new("s.json")).unwrap_err();
        let text = err.to_string();
        assert!(text.contains("s.json") && text.contains("got 15"), "{text}");
        assert_eq!(environment_from_sh(&[[1.0; 3]; 9], Path::new("s.json")).unwrap().sh[9], Vec3::ZERO);
    }

    #[test]
    fn not_an_image_is_an_unsupported_format() {
        let err = decode_env_image(b"P6 not hdr", Path::new("x.bin")).unwrap_err();
        assert!(matches!(err, SceneError::UnsupportedFormat { .. }), "{err}");
    }

    /// The light samples keep the image's power (`sum power = int L = sqrt(4 pi) c_00`) and
    /// turn with the environment: the spot's samples (their power-weighted centroid) move by the
    /// rotation.
    #[test]
    fn light_samples_keep_the_power_and_turn() {
        let image = Arc::new(spot_image());
        let p = Path::new("spot.exr");
        for rotation in [0.0, 90.0] {
            let env = environment_from_image(image.clone(), 2.0, rotation, p).unwrap();
            let samples = env.light_samples().unwrap();
            let power: DVec3 = samples.iter().map(|(_, p)| *p).sum();
            let projected = env.sh[0].as_dvec3() * (4.0 * std::f64::consts::PI).sqrt();
            assert!(
                (power - projected).abs().max_element() < 1e-4 * projected.max_element(),
                "{power} vs {projected}"
            );
            let peak = samples.iter().map(|(_, p)| p.x).fold(0.0, f64::max);
            let brightest: DVec3 = samples
                .iter()
                .filter(|(_, p)| p.x > 0.5 * peak)
                .map(|(d, p)| *d * p.x)
                .sum::<DVec3>()
                .normalize();
            let spot = equirect_direction(Vec2::new(18.5 / 64.0, 12.5 / 32.0)).as_dvec3();
            let turned = DMat3::from_rotation_y(f64::from(rotation).to_radians()) * spot;
            assert!(brightest.dot(turned) > 0.999, "rotation {rotation}: {brightest} vs {turned}");
        }
        let sh_only = environment_from_sh(&[[1.0; 3]; 9], p).unwrap();
        assert!(sh_only.light_samples().is_none());
    }

    /// Which lighting a scene's environment gives: the sun split off and the exact transfer
    /// under the defaults, neither under PG07's settings, and the product for SH-only
    /// environments whatever the settings say.
    #[test]
    fn the_lighting_follows_the_settings_and_the_environment() {
        let sky = crate::sky::Sky::default().environment(Path::new("sky")).unwrap();
        let defaults = sky.lighting(&ShadeParams::default(), None);
        assert_eq!(defaults.transfer(), TransferModel::Exact);
        assert!(defaults.sun().is_some());
        assert_eq!(defaults.sh(), &sky.sh, "the indirect light sees the whole sky");
        let paper = sky.lighting(&ShadeParams::paper(), None);
        assert_eq!(paper.transfer(), TransferModel::Product);
        assert!(paper.sun().is_none());
        let sh_only = environment_from_sh(&[[1.0; 3]; 9], Path::new("s.json")).unwrap();
        assert_eq!(sh_only.lighting(&ShadeParams::default(), None).transfer(), TransferModel::Product);
    }
}
