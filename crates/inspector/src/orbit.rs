//! The viewport's camera controller: orbit around a target, pan, zoom, fly with the
//! keyboard, frame the scene's bounds, reset to the scene camera.
//!
//! The state is spherical coordinates about the target with world +Y up (the project's
//! convention): `eye = target + distance * (cos(pitch) sin(yaw), sin(pitch), cos(pitch)
//! cos(yaw))`. It converts to and from the scene's [`Camera`], so the renderer never sees
//! this type.

use glam::Vec3;
use proxygi_scene::Camera;
use serde::{Deserialize, Serialize};

/// Pitch stays this far (radians) from the poles, where yaw is undefined.
const PITCH_LIMIT: f32 = 89.0 * std::f32::consts::PI / 180.0;
/// Closest the eye may come to the target, metres.
const MIN_DISTANCE: f32 = 1e-3;

/// An orbiting camera with world +Y up.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct OrbitCamera {
    /// The point orbited around, world space.
    pub target: Vec3,
    /// Eye-to-target distance, metres.
    pub distance: f32,
    /// Rotation about +Y, radians; 0 puts the eye on the +Z side of the target.
    pub yaw: f32,
    /// Elevation above the XZ plane, radians, within +-89 degrees.
    pub pitch: f32,
    /// Vertical field of view, degrees.
    pub fov_y_deg: f32,
}

impl OrbitCamera {
    /// The orbit that reproduces `camera`'s eye, target and field of view (its `up` is
    /// replaced by +Y; pitch is clamped away from the poles).
    #[must_use]
    pub fn from_camera(camera: &Camera) -> Self {
        let offset = camera.eye - camera.target;
        let distance = offset.length().max(MIN_DISTANCE);
        let pitch = (offset.y / distance).clamp(-1.0, 1.0).asin().clamp(-PITCH_LIMIT, PITCH_LIMIT);
        let yaw = offset.x.atan2(offset.z);
        Self { target: camera.target, distance, yaw, pitch, fov_y_deg: camera.fov_y_deg }
    }

    /// Unit vector from the target towards the eye.
    #[must_use]
    pub fn back(&self) -> Vec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        Vec3::new(cp * sy, sp, cp * cy)
    }

    /// Eye position, world space.
    #[must_use]
    pub fn eye(&self) -> Vec3 {
        self.target + self.distance * self.back()
    }

    /// Camera right and up vectors (unit, orthogonal to the view direction).
    #[must_use]
    pub fn right_up(&self) -> (Vec3, Vec3) {
        let forward = -self.back();
        let right = forward.cross(Vec3::Y).normalize_or(Vec3::X);
        (right, right.cross(forward))
    }

    /// The scene camera this orbit describes.
    #[must_use]
    pub fn camera(&self) -> Camera {
        Camera { eye: self.eye(), target: self.target, up: Vec3::Y, fov_y_deg: self.fov_y_deg }
    }

    /// Rotates the eye about the target by `d_yaw`, `d_pitch` radians.
    pub fn orbit(&mut self, d_yaw: f32, d_pitch: f32) {
        self.yaw = (self.yaw + d_yaw).rem_euclid(std::f32::consts::TAU);
        self.pitch = (self.pitch + d_pitch).clamp(-PITCH_LIMIT, PITCH_LIMIT);
    }

    /// Moves eye and target together so the point under the cursor follows a drag of
    /// `(dx, dy)` pixels in a viewport `viewport_height` pixels tall (y down).
    pub fn pan_pixels(&mut self, dx: f32, dy: f32, viewport_height: f32) {
        let metres_per_pixel = self.metres_per_pixel(viewport_height);
        let (right, up) = self.right_up();
        self.target += (-dx * right + dy * up) * metres_per_pixel;
    }

    /// Size of one pixel at the target's depth, metres.
    #[must_use]
    pub fn metres_per_pixel(&self, viewport_height: f32) -> f32 {
        2.0 * self.distance * (0.5 * self.fov_y_deg.to_radians()).tan() / viewport_height.max(1.0)
    }

    /// Scales the distance by `factor` (below 1 moves closer).
    pub fn zoom(&mut self, factor: f32) {
        if factor.is_finite() && factor > 0.0 {
            self.distance = (self.distance * factor).max(MIN_DISTANCE);
        }
    }

    /// Moves eye and target together: `forward` along the view direction, `right` and
    /// `up` along the camera's right and world +Y, metres.
    pub fn fly(&mut self, forward: f32, right: f32, up: f32) {
        let (right_dir, _) = self.right_up();
        self.target += -self.back() * forward + right_dir * right + Vec3::Y * up;
    }

    /// Keeps the view direction and moves the camera so the sphere bounding the box
    /// `[min, max]` just fits the vertical field of view (with a small margin).
    pub fn frame_bounds(&mut self, min: Vec3, max: Vec3) {
        let center = 0.5 * (min + max);
        let radius = (0.5 * (max - min).length()).max(MIN_DISTANCE);
        let half_fov = (0.5 * self.fov_y_deg.to_radians()).clamp(1e-3, 1.5);
        self.target = center;
        // The sphere touches the view cone when distance * sin(half_fov) = radius.
        self.distance = 1.05 * radius / half_fov.sin();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene_camera() -> Camera {
        Camera {
            eye: Vec3::new(3.0, 2.0, 5.0),
            target: Vec3::new(0.0, 0.5, 0.0),
            up: Vec3::Y,
            fov_y_deg: 40.0,
        }
    }

    // f32 round trips through asin/atan2/sin/cos: a few ulps of metres-scale values.
    const TOL: f32 = 1e-5;

    #[test]
    fn round_trips_the_scene_camera() {
        let camera = scene_camera();
        let back = OrbitCamera::from_camera(&camera).camera();
        assert!((back.eye - camera.eye).length() < TOL, "{:?} vs {:?}", back.eye, camera.eye);
        assert!((back.target - camera.target).length() < TOL);
        assert_eq!(back.fov_y_deg, camera.fov_y_deg);
    }

    #[test]
    fn orbit_keeps_the_distance_and_target() {
        let mut orbit = OrbitCamera::from_camera(&scene_camera());
        let distance = orbit.distance;
        orbit.orbit(0.7, 0.3);
        assert!(((orbit.eye() - orbit.target).length() - distance).abs() < TOL);
        assert_eq!(orbit.target, scene_camera().target);
        orbit.orbit(0.0, 10.0);
        assert!((orbit.pitch - PITCH_LIMIT).abs() < TOL, "pitch clamps at the pole");
    }

    #[test]
    fn pan_moves_eye_and_target_in_the_image_plane() {
        let mut orbit = OrbitCamera::from_camera(&scene_camera());
        let before = orbit;
        orbit.pan_pixels(100.0, 0.0, 500.0);
        let moved = orbit.target - before.target;
        let (right, _) = before.right_up();
        // Dragging right moves the scene right, so the camera moves left by 100 pixels'
        // worth of metres at the target depth.
        let expected = -100.0 * before.metres_per_pixel(500.0);
        assert!((moved.dot(right) - expected).abs() < TOL);
        assert!(moved.dot(before.back()).abs() < TOL, "no motion along the view axis");
        assert!(((orbit.eye() - before.eye()) - moved).length() < TOL);
    }

    #[test]
    fn framing_fits_the_bounding_sphere_in_the_view_cone() {
        let mut orbit = OrbitCamera::from_camera(&scene_camera());
        let (min, max) = (Vec3::new(-1.0, 0.0, -2.0), Vec3::new(3.0, 2.0, 2.0));
        orbit.frame_bounds(min, max);
        let center = 0.5 * (min + max);
        let radius = 0.5 * (max - min).length();
        assert!((orbit.target - center).length() < TOL);
        // Angle subtended by the sphere's radius is just inside half the field of view.
        let half_angle = (radius / orbit.distance).asin().to_degrees();
        assert!(half_angle < 20.0 && half_angle > 18.0, "half angle {half_angle}");
    }
}
