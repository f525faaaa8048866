//! Wireframe overlays drawn over the viewport with egui's painter: the proxies (PG07
//! section 3) and their spheres of influence of radius `eta * r` (PG07 section 4.1), plus
//! picking a proxy by clicking it.
//!
//! A sphere is drawn as its exact silhouette (the circle where the eye's tangent cone
//! touches it) and, for proxies, three great circles; every circle is projected with the
//! camera point by point, so the drawing matches the renderer's perspective.

use glam::{Mat4, Vec3, Vec4Swizzles as _};
use proxygi_scene::Camera;

/// Segments per projected circle.
const CIRCLE_SEGMENTS: usize = 48;
/// Near distance of the overlay's projection, as a fraction of the eye-target distance.
/// Only the clipping of points behind the eye depends on it; x and y do not.
const NEAR_FRACTION: f32 = 1e-3;

/// Projects world points into a viewport rectangle for a camera.
#[derive(Clone, Copy, Debug)]
pub struct Projector {
    clip_from_world: Mat4,
    world_from_clip: Mat4,
    rect: egui::Rect,
    eye: Vec3,
}

impl Projector {
    /// The projection of `camera` onto `rect` (aspect from the rectangle).
    #[must_use]
    pub fn new(camera: &Camera, rect: egui::Rect) -> Self {
        let aspect = (rect.width() / rect.height().max(1.0)).max(1e-3);
        let near = (camera.eye - camera.target).length().max(1e-3) * NEAR_FRACTION;
        let clip_from_world = camera.clip_from_view(aspect, near, near * 1e7) * camera.view_from_world();
        Self { clip_from_world, world_from_clip: clip_from_world.inverse(), rect, eye: camera.eye }
    }

    /// Screen position of `p_world`, or `None` behind the near plane.
    #[must_use]
    pub fn project(&self, p_world: Vec3) -> Option<egui::Pos2> {
        let clip = self.clip_from_world * p_world.extend(1.0);
        if clip.w <= 0.0 || clip.z < 0.0 {
            return None;
        }
        let ndc = clip.xy() / clip.w;
        Some(egui::pos2(
            self.rect.min.x + (ndc.x + 1.0) * 0.5 * self.rect.width(),
            self.rect.min.y + (1.0 - ndc.y) * 0.5 * self.rect.height(),
        ))
    }

    /// World-space ray `(origin, unit direction)` through screen point `pos`.
    #[must_use]
    pub fn ray(&self, pos: egui::Pos2) -> (Vec3, Vec3) {
        let x = (pos.x - self.rect.min.x) / self.rect.width() * 2.0 - 1.0;
        let y = 1.0 - (pos.y - self.rect.min.y) / self.rect.height() * 2.0;
        // The point on the near plane (depth 0): the far plane is too distant for f32.
        let near = self.world_from_clip * glam::Vec4::new(x, y, 0.0, 1.0);
        let near = near.xyz() / near.w;
        (self.eye, (near - self.eye).normalize_or(Vec3::NEG_Z))
    }

    /// The eye position.
    #[must_use]
    pub fn eye(&self) -> Vec3 {
        self.eye
    }
}

/// A circle in 3D: centre, unit normal, radius.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Circle3 {
    pub center: Vec3,
    pub normal: Vec3,
    pub radius: f32,
}

impl Circle3 {
    /// `n` points evenly spaced on the circle.
    #[must_use]
    pub fn points(&self, n: usize) -> Vec<Vec3> {
        let a = self.normal.any_orthonormal_vector();
        let b = self.normal.cross(a);
        (0..n)
            .map(|k| {
                let t = k as f32 / n as f32 * std::f32::consts::TAU;
                self.center + self.radius * (t.cos() * a + t.sin() * b)
            })
            .collect()
    }
}

/// The silhouette of sphere `(center, radius)` seen from `eye`: the circle where the
/// tangent cone from the eye touches it. `None` when the eye is inside the sphere.
#[must_use]
pub fn silhouette(center: Vec3, radius: f32, eye: Vec3) -> Option<Circle3> {
    let to_eye = eye - center;
    let d = to_eye.length();
    if d <= radius || radius <= 0.0 {
        return None;
    }
    let n = to_eye / d;
    // Tangent points satisfy (q - c).(e - q) = 0 and |q - c| = r: they lie in the plane
    // at distance r^2/d from the centre towards the eye, on a circle of radius
    // r * sqrt(1 - r^2/d^2).
    let ratio = radius / d;
    Some(Circle3 {
        center: center + n * (radius * ratio),
        normal: n,
        radius: radius * (1.0 - ratio * ratio).sqrt(),
    })
}

/// Draws a projected closed polyline, skipping segments with an end behind the eye.
pub fn paint_circle(painter: &egui::Painter, projector: &Projector, circle: &Circle3, stroke: egui::Stroke) {
    let points: Vec<Option<egui::Pos2>> =
        circle.points(CIRCLE_SEGMENTS).into_iter().map(|p| projector.project(p)).collect();
    for k in 0..points.len() {
        if let (Some(a), Some(b)) = (points[k], points[(k + 1) % points.len()]) {
            painter.line_segment([a, b], stroke);
        }
    }
}

/// Draws sphere `(center, radius)` as its silhouette, and with `great_circles` also its
/// three axis-aligned great circles (a wireframe).
pub fn paint_sphere(
    painter: &egui::Painter,
    projector: &Projector,
    center: Vec3,
    radius: f32,
    great_circles: bool,
    stroke: egui::Stroke,
) {
    if let Some(outline) = silhouette(center, radius, projector.eye()) {
        paint_circle(painter, projector, &outline, stroke);
    }
    if great_circles {
        let faint = egui::Stroke::new(stroke.width * 0.6, stroke.color.gamma_multiply(0.6));
        for normal in [Vec3::X, Vec3::Y, Vec3::Z] {
            paint_circle(painter, projector, &Circle3 { center, normal, radius }, faint);
        }
    }
}

/// Distance along the ray `(origin, unit dir)` to its first hit with the sphere, if any
/// (a ray starting inside hits the far side).
#[must_use]
pub fn ray_sphere(origin: Vec3, dir: Vec3, center: Vec3, radius: f32) -> Option<f32> {
    let oc = origin - center;
    let b = oc.dot(dir);
    let c = oc.length_squared() - radius * radius;
    let disc = b * b - c;
    if disc < 0.0 {
        return None;
    }
    let root = disc.sqrt();
    [-b - root, -b + root].into_iter().find(|&t| t >= 0.0)
}

/// Index of the nearest sphere hit by the ray, among `(center, radius)` pairs.
#[must_use]
pub fn pick_sphere(origin: Vec3, dir: Vec3, spheres: impl IntoIterator<Item = (Vec3, f32)>) -> Option<usize> {
    spheres
        .into_iter()
        .enumerate()
        .filter_map(|(i, (c, r))| ray_sphere(origin, dir, c, r).map(|t| (i, t)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(i, _)| i)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera() -> Camera {
        Camera { eye: Vec3::new(0.0, 0.0, 5.0), target: Vec3::ZERO, up: Vec3::Y, fov_y_deg: 60.0 }
    }

    fn rect() -> egui::Rect {
        egui::Rect::from_min_size(egui::pos2(10.0, 20.0), egui::vec2(400.0, 200.0))
    }

    // Pixel positions from f32 matrices: well under a hundredth of a pixel.
    const PX_TOL: f32 = 1e-2;

    #[test]
    fn projects_the_target_to_the_centre_and_matches_the_pinhole_model() {
        let projector = Projector::new(&camera(), rect());
        let centre = projector.project(Vec3::ZERO).expect("in front");
        assert!((centre - rect().center()).length() < PX_TOL);
        // A point at height h and depth 5 lands h / (5 tan 30deg) half-heights above.
        let p = projector.project(Vec3::new(0.0, 1.0, 0.0)).expect("in front");
        let expected = rect().center().y - 1.0 / (5.0 * 30f32.to_radians().tan()) * 100.0;
        assert!((p.y - expected).abs() < PX_TOL, "{} vs {expected}", p.y);
        assert!(projector.project(Vec3::new(0.0, 0.0, 6.0)).is_none(), "behind the eye");
    }

    #[test]
    fn rays_pass_through_the_projected_point() {
        let projector = Projector::new(&camera(), rect());
        let p = Vec3::new(0.7, -0.4, 1.2);
        let pos = projector.project(p).expect("in front");
        let (origin, dir) = projector.ray(pos);
        let to_p = (p - origin).normalize();
        assert!(dir.dot(to_p) > 1.0 - 1e-6, "ray misses the point: {dir:?} vs {to_p:?}");
    }

    #[test]
    fn silhouette_points_are_tangent_to_the_sphere() {
        let (c, r, eye) = (Vec3::new(0.5, 0.2, 0.0), 0.8, Vec3::new(0.0, 1.0, 4.0));
        let outline = silhouette(c, r, eye).expect("eye outside");
        for q in outline.points(12) {
            assert!(((q - c).length() - r).abs() < 1e-5, "on the sphere");
            assert!((q - c).dot(eye - q).abs() < 1e-4, "tangent line through the eye");
        }
        assert!(silhouette(c, r, c + Vec3::X * 0.1).is_none());
    }

    #[test]
    fn picks_the_nearest_sphere_on_the_ray() {
        let spheres = [
            (Vec3::new(0.0, 0.0, -5.0), 1.0),
            (Vec3::new(0.0, 0.0, -2.0), 0.5),
            (Vec3::new(3.0, 0.0, -2.0), 0.5),
        ];
        assert_eq!(pick_sphere(Vec3::ZERO, Vec3::NEG_Z, spheres), Some(1));
        assert_eq!(pick_sphere(Vec3::ZERO, Vec3::Y, spheres), None);
        assert_eq!(ray_sphere(Vec3::ZERO, Vec3::NEG_Z, Vec3::ZERO, 1.0), Some(1.0), "from inside");
    }
}
