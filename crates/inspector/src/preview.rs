//! Responsive while the user drags, as DCC viewports are: while a slider, the camera or the
//! time slider moves, the viewport renders a preview at half the internal resolution per
//! axis and half the receiver ratio's resolution again (a quarter of the display pixels, a
//! sixteenth of the receivers; [`preview_settings`]), without the display layers the
//! pointer's read-out would capture, and the chosen settings come back [`SETTLE_SECONDS`] after the input stops. The viewport
//! says when its frame is a preview. Playback is not input: an animation plays at the chosen
//! settings.

use proxygi_passes::renderer::RenderSettings;
use proxygi_passes::settings::Sampling;

/// Seconds after the last input before the full frame is rendered again.
pub const SETTLE_SECONDS: f64 = 0.25;
/// The preview's internal resolution, per axis, is the viewport's divided by this.
pub const RESOLUTION_DIVISOR: u32 = 2;

/// Whether the viewport previews, from the input of each frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Preview {
    /// App time until which frames preview.
    until: f64,
}

impl Preview {
    /// Notes this frame's input at app time `now` (`moving`: something is dragged, the
    /// camera moved, or a value changed under the pointer) and returns whether this frame
    /// previews.
    pub fn update(&mut self, now: f64, moving: bool) -> bool {
        if moving {
            self.until = now + SETTLE_SECONDS;
        }
        self.active(now)
    }

    /// Whether a frame at `now` previews.
    #[must_use]
    pub fn active(&self, now: f64) -> bool {
        now < self.until
    }

    /// Seconds from `now` until the full frame is due, while previewing.
    #[must_use]
    pub fn settles_in(&self, now: f64) -> Option<f64> {
        self.active(now).then_some(self.until - now)
    }
}

/// The preview of the chosen settings `full`: the internal resolution divided by
/// [`RESOLUTION_DIVISOR`] per axis, the receiver ratio multiplied by it (up to `max_scale`),
/// uniformly sampled.
#[must_use]
pub fn preview_settings(full: &RenderSettings, max_scale: u32) -> RenderSettings {
    RenderSettings {
        width: (full.width / RESOLUTION_DIVISOR).max(1),
        height: (full.height / RESOLUTION_DIVISOR).max(1),
        receiver_scale: (full.receiver_scale * RESOLUTION_DIVISOR).min(max_scale.max(full.receiver_scale)),
        // One uniform level: the preview is for speed.
        sampling: Sampling::Uniform,
        ..*full
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn previews_while_moving_and_settles_after() {
        let mut p = Preview::default();
        assert!(!p.update(0.0, false), "no input, no preview");
        assert!(p.update(1.0, true));
        assert!(p.update(1.1, false), "still within the settling time");
        assert!((p.settles_in(1.1).unwrap() - 0.15).abs() < 1e-9);
        assert!(!p.update(1.0 + SETTLE_SECONDS, false), "settled");
        assert_eq!(p.settles_in(2.0), None);
        let full = RenderSettings { width: 741, height: 859, receiver_scale: 2, ..RenderSettings::default() };
        let p = preview_settings(&full, 32);
        assert_eq!((p.width, p.height, p.receiver_scale), (370, 429, 4));
        assert_eq!(p.params, full.params);
        let tiny = RenderSettings { width: 1, height: 1, receiver_scale: 32, ..full };
        let p = preview_settings(&tiny, 32);
        assert_eq!((p.width, p.height, p.receiver_scale), (1, 1, 32));
    }
}
