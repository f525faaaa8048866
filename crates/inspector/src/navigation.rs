//! Viewport navigation: mouse and keyboard input turned into [`OrbitCamera`] motion.
//!
//! Left drag orbits, middle drag or shift + left drag pans, the wheel zooms; W/S fly
//! forward and back, A/D strafe, Q/E move down and up, the arrow keys orbit; F frames the
//! scene's bounds and R resets to the scene camera (the caller handles those two, since
//! they need the scene).

use super::orbit::OrbitCamera;

/// Radians of orbit per dragged pixel.
const ORBIT_PER_PIXEL: f32 = 0.008;
/// Radians of orbit per second while an arrow key is held.
const ORBIT_PER_SECOND: f32 = 1.5;
/// Distance factor per scrolled point (wheel "lines" arrive as tens of points).
const ZOOM_PER_POINT: f32 = 0.0025;
/// Fraction of the eye-target distance flown per second.
const FLY_PER_SECOND: f32 = 0.8;

/// What the user asked for besides camera motion.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct NavigationRequests {
    /// F: frame the scene's bounds.
    pub frame_scene: bool,
    /// R: reset to the scene camera.
    pub reset_view: bool,
    /// Whether the camera moved this frame.
    pub moved: bool,
}

/// Applies this frame's input over the viewport `response` to `orbit`.
///
/// Keys act only while the viewport is hovered or focused, so typing into a text field
/// elsewhere never moves the camera.
pub fn navigate(ui: &egui::Ui, response: &egui::Response, orbit: &mut OrbitCamera) -> NavigationRequests {
    let mut requests = NavigationRequests::default();
    let before = *orbit;
    let height = response.rect.height();
    let shift = ui.input(|i| i.modifiers.shift);

    if response.dragged_by(egui::PointerButton::Middle)
        || (shift && response.dragged_by(egui::PointerButton::Primary))
    {
        let d = response.drag_delta();
        orbit.pan_pixels(d.x, d.y, height);
    } else if response.dragged_by(egui::PointerButton::Primary) {
        let d = response.drag_delta();
        orbit.orbit(-d.x * ORBIT_PER_PIXEL, d.y * ORBIT_PER_PIXEL);
    }

    if response.hovered() {
        let scroll = ui.input(|i| i.smooth_scroll_delta.y);
        if scroll != 0.0 {
            orbit.zoom((-scroll * ZOOM_PER_POINT).exp());
        }
    }

    let typing = ui.ctx().egui_wants_keyboard_input();
    if (response.hovered() || response.has_focus()) && !typing {
        ui.input(|i| {
            let dt = i.stable_dt.min(0.1);
            let key = |k| if i.key_down(k) { 1.0 } else { 0.0 };
            let step = orbit.distance * FLY_PER_SECOND * dt;
            let forward = key(egui::Key::W) - key(egui::Key::S);
            let right = key(egui::Key::D) - key(egui::Key::A);
            let up = key(egui::Key::E) - key(egui::Key::Q);
            if forward != 0.0 || right != 0.0 || up != 0.0 {
                orbit.fly(forward * step, right * step, up * step);
            }
            let yaw = key(egui::Key::ArrowLeft) - key(egui::Key::ArrowRight);
            let pitch = key(egui::Key::ArrowUp) - key(egui::Key::ArrowDown);
            if yaw != 0.0 || pitch != 0.0 {
                orbit.orbit(yaw * ORBIT_PER_SECOND * dt, pitch * ORBIT_PER_SECOND * dt);
            }
            requests.frame_scene = i.key_pressed(egui::Key::F);
            requests.reset_view = i.key_pressed(egui::Key::R);
        });
    }
    requests.moved = *orbit != before;
    requests
}
