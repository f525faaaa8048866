//! The camera of one frame as the passes use it: clip transform, eye `e` and unit view
//! direction `E` (PG07 section 4's eye-space depth `z_p = (p - e) . E`).

use glam::{Mat4, UVec2, Vec3};
use proxygi_scene::Camera;

use crate::error::FrameError;

/// Camera matrices for a frame of `size` pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameView {
    /// Display size in pixels.
    pub size: UVec2,
    /// World to clip space (wgpu depth range [0, 1], infinite far plane).
    pub clip_from_world: Mat4,
    /// Inverse of `clip_from_world`.
    pub world_from_clip: Mat4,
    /// Eye position `e`.
    pub eye: Vec3,
    /// Unit view direction `E` (towards the target).
    pub view_dir: Vec3,
}

impl FrameView {
    /// The view of `camera` on a `size`-pixel frame.
    ///
    /// The near plane sits at 1/200 of the eye-target distance (clamped to
    /// [1e-4, 0.05] m) and the far plane at infinity, so nothing a scene of any size
    /// contains is clipped away behind the camera's focus.
    ///
    /// # Errors
    /// [`FrameError::InvalidCamera`] when the eye equals the target, `up` is parallel to
    /// the view direction, the field of view is outside (0, 180) degrees, or a value is
    /// not finite.
    pub fn new(camera: &Camera, size: UVec2) -> Result<Self, FrameError> {
        let offset = camera.target - camera.eye;
        let distance = offset.length();
        let finite = camera.eye.is_finite()
            && camera.target.is_finite()
            && camera.up.is_finite()
            && camera.fov_y_deg.is_finite();
        let invalid = |reason: &'static str| FrameError::InvalidCamera { reason };
        if !finite {
            return Err(invalid("a value is not finite"));
        }
        if distance <= 1e-6 {
            return Err(invalid("eye and target coincide"));
        }
        let view_dir = offset / distance;
        if camera.up.cross(view_dir).length() <= 1e-6 * camera.up.length().max(1e-30) {
            return Err(invalid("up is parallel to the view direction"));
        }
        if !(camera.fov_y_deg > 0.0 && camera.fov_y_deg < 180.0) {
            return Err(invalid("the vertical field of view must lie in (0, 180) degrees"));
        }
        let aspect = size.x as f32 / size.y as f32;
        let near = (distance / 200.0).clamp(1e-4, 0.05);
        // wgpu's clip space: z in [0, 1], y up (glam's "directx" convention).
        let clip_from_view = glam::camera::rh::proj::directx::perspective_infinite(
            camera.fov_y_deg.to_radians(),
            aspect,
            near,
        );
        let clip_from_world = clip_from_view * camera.view_from_world();
        Ok(Self {
            size,
            clip_from_world,
            world_from_clip: clip_from_world.inverse(),
            eye: camera.eye,
            view_dir,
        })
    }
}
