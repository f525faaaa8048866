//! Renders the [`FrameLayers`] of a [`TraceScene`] seen through a [`Camera`]: one primary
//! ray through each pixel centre (no antialiasing, like the GPU's rasterisation), then
//! the per-point estimator at the visible surface. Rows run in parallel with rayon; each
//! pixel has its own seeded random stream, so the result does not depend on scheduling.

use std::f32::consts::PI;
use std::sync::atomic::{AtomicU32, Ordering};

use glam::Vec3;
use rayon::prelude::*;

use super::estimator::{irradiance_with_offset, Irradiance, TraceScene};
use super::sampling::item_rng;
use crate::layers::FrameLayers;
use crate::model::Camera;

/// Image size, sampling and seed of one reference render.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ImageSettings {
    pub width: u32,
    pub height: u32,
    /// Secondary rays per pixel (shared by the direct and indirect estimates).
    pub spp: u32,
    pub seed: u64,
}

/// The primary ray `(origin, unit direction)` through the centre of pixel `(x, y)` of a
/// `width x height` image (`y = 0` at the top), matching the GPU's projection
/// `Camera::clip_from_view(width / height, ..) * Camera::view_from_world()`: the pixel
/// centre is at NDC `(2 (x + 0.5) / W - 1, 1 - 2 (y + 0.5) / H)`.
#[must_use]
pub fn camera_ray(camera: &Camera, width: u32, height: u32, x: u32, y: u32) -> (Vec3, Vec3) {
    let aspect = width as f32 / height as f32;
    let tan_half = (camera.fov_y_deg.to_radians() * 0.5).tan();
    let ndc_x = 2.0 * (x as f32 + 0.5) / width as f32 - 1.0;
    let ndc_y = 1.0 - 2.0 * (y as f32 + 0.5) / height as f32;
    // perspective_rh maps view (x, y, z) to NDC (x / (-z tan_half aspect), y / (-z tan_half)).
    let dir_view = Vec3::new(ndc_x * tan_half * aspect, ndc_y * tan_half, -1.0);
    let world_from_view = camera.view_from_world().inverse();
    (camera.eye, world_from_view.transform_vector3(dir_view).normalize())
}

/// What one pixel contributes to the layers.
#[derive(Clone, Copy, Debug, Default)]
struct Pixel {
    beauty: Vec3,
    irradiance: Irradiance,
    position: Vec3,
    normal: Vec3,
    alpha: f32,
}

/// Renders the layers. `progress(done_rows, total_rows)` is called from worker threads
/// after each finished row. A zero-sized image gives empty layers.
pub fn render_layers(
    scene: &TraceScene,
    camera: &Camera,
    settings: &ImageSettings,
    progress: &(dyn Fn(u32, u32) + Sync),
) -> FrameLayers {
    let (width, height) = (settings.width, settings.height);
    let done = AtomicU32::new(0);
    let rows: Vec<Vec<Pixel>> = (0..height)
        .into_par_iter()
        .map(|y| {
            let row = (0..width).map(|x| shade_pixel(scene, camera, settings, x, y)).collect();
            progress(done.fetch_add(1, Ordering::Relaxed) + 1, height);
            row
        })
        .collect();
    let mut layers = FrameLayers::zeroed(width, height);
    for (i, pixel) in rows.into_iter().flatten().enumerate() {
        layers.beauty[i] = pixel.beauty;
        layers.direct[i] = pixel.irradiance.direct;
        layers.indirect[i] = pixel.irradiance.indirect;
        layers.irradiance[i] = pixel.irradiance.direct + pixel.irradiance.indirect;
        layers.position[i] = pixel.position;
        layers.normal[i] = pixel.normal;
        layers.alpha[i] = pixel.alpha;
    }
    layers
}

fn shade_pixel(scene: &TraceScene, camera: &Camera, settings: &ImageSettings, x: u32, y: u32) -> Pixel {
    let (origin, dir) = camera_ray(camera, settings.width, settings.height, x, y);
    let Some(hit) = scene.receivers.closest_hit(origin, dir, f32::INFINITY) else {
        return Pixel { beauty: scene.lighting.radiance(dir), ..Pixel::default() };
    };
    let item = u64::from(y) * u64::from(settings.width) + u64::from(x);
    let mut rng = item_rng(settings.seed, item);
    let irradiance = irradiance_with_offset(
        scene,
        hit.position,
        hit.shading_normal,
        hit.geometric_normal,
        settings.spp,
        &mut rng,
    );
    Pixel {
        beauty: hit.albedo / PI * (irradiance.direct + irradiance.indirect),
        irradiance,
        position: hit.position,
        normal: hit.shading_normal,
        alpha: 1.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::geometry::{Geometry, GeometryBuilder, Rect, Sphere};
    use crate::reference::lighting::Lighting;

    fn camera() -> Camera {
        Camera {
            eye: Vec3::new(0.5, 1.5, 4.0),
            target: Vec3::new(0.0, 0.3, 0.0),
            up: Vec3::Y,
            fov_y_deg: 45.0,
        }
    }

    /// Primary rays project back onto their pixel centres through the GPU's matrices.
    #[test]
    fn rays_pass_through_pixel_centres() {
        let cam = camera();
        let (w, h) = (37u32, 23u32);
        let clip_from_world = cam.clip_from_view(w as f32 / h as f32, 0.1, 100.0) * cam.view_from_world();
        for (x, y) in [(0, 0), (36, 22), (18, 11), (5, 20)] {
            let (o, d) = camera_ray(&cam, w, h, x, y);
            let clip = clip_from_world * (o + d * 3.0).extend(1.0);
            let ndc = clip.truncate() / clip.w;
            let px = (ndc.x + 1.0) * 0.5 * w as f32;
            let py = (1.0 - ndc.y) * 0.5 * h as f32;
            // f32 matrix products: pixel coordinates agree to ~1e-4 pixels.
            assert!(
                (px - (x as f32 + 0.5)).abs() < 1e-3 && (py - (y as f32 + 0.5)).abs() < 1e-3,
                "{px} {py}"
            );
        }
    }

    fn sphere_on_plane() -> Geometry {
        let mut b = GeometryBuilder::new();
        b.add_rect(Rect {
            center: Vec3::ZERO,
            half_u: Vec3::X * 3.0,
            half_v: -Vec3::Z * 3.0,
            albedo: Vec3::splat(0.6),
        })
        .unwrap();
        b.add_sphere(Sphere {
            center: Vec3::new(0.0, 0.5, 0.0),
            radius: 0.5,
            albedo: Vec3::new(0.8, 0.2, 0.2),
        })
        .unwrap();
        b.build()
    }

    /// Layers are consistent: beauty = albedo / pi * (direct + indirect) on surfaces,
    /// the environment on the background, normals face the camera, the sum is the
    /// irradiance layer, and under a constant environment `L` occluders of albedo < 1
    /// hide more than they reflect, so direct + indirect <= pi L.
    #[test]
    fn small_render_is_consistent() {
        let l = Vec3::new(1.0, 0.9, 0.8);
        let scene = TraceScene {
            receivers: sphere_on_plane(),
            occluders: None,
            lighting: Lighting::constant(l),
            bounce_blockers: None,
            bounces: crate::reference::Bounces::ONE,
        };
        let settings = ImageSettings { width: 32, height: 24, spp: 16, seed: 9 };
        let rows = AtomicU32::new(0);
        let layers = render_layers(&scene, &camera(), &settings, &|done, total| {
            assert!(done <= total && total == 24);
            rows.fetch_add(1, Ordering::Relaxed);
        });
        assert_eq!(rows.into_inner(), 24);
        layers.validate().unwrap();
        let (mut covered, mut background) = (0, 0);
        for i in 0..layers.pixel_count() {
            let (x, y) = ((i % 32) as u32, (i / 32) as u32);
            let (_, dir) = camera_ray(&camera(), 32, 24, x, y);
            if layers.alpha[i] == 1.0 {
                covered += 1;
                assert!(layers.normal[i].dot(dir) <= 0.0, "normal faces the viewer");
                assert!((layers.normal[i].length() - 1.0).abs() < 1e-5);
                assert_eq!(layers.irradiance[i], layers.direct[i] + layers.indirect[i]);
                let total = layers.irradiance[i];
                // Occluders of albedo <= 0.8 reflect less than the sky they hide.
                assert!(total.cmple(PI * l * 1.0001).all(), "{total}");
                let matches = |albedo: Vec3| (layers.beauty[i] - albedo / PI * total).length() < 1e-5;
                assert!(
                    matches(Vec3::new(0.8, 0.2, 0.2)) || matches(Vec3::splat(0.6)),
                    "beauty {}",
                    layers.beauty[i]
                );
            } else {
                background += 1;
                assert!((layers.beauty[i] - l).length() < 1e-5);
                assert_eq!(layers.irradiance[i], Vec3::ZERO);
            }
        }
        assert!(covered > 100 && background > 50, "{covered} {background}");
        // Same seed, same image; another seed, another noise.
        let again = render_layers(&scene, &camera(), &settings, &|_, _| {});
        assert_eq!(again, layers);
        let other = render_layers(&scene, &camera(), &ImageSettings { seed: 10, ..settings }, &|_, _| {});
        assert_ne!(other.direct, layers.direct);
    }
}
