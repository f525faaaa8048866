//! The inspector's persistent settings (eframe storage, JSON through serde) and their
//! mapping to the renderer's [`RenderSettings`].
//!
//! Everything the parameter panel edits lives here, so the UI state -> render settings
//! mapping is a pure function, testable without a window: [`InspectorSettings::render_settings`].
//! The renderer validates what it gets ([`RenderSettings::validate`]); defaults and bounds
//! come from `proxygi_passes::settings`.

use std::path::PathBuf;

use proxygi_core::IndirectOperator;
use proxygi_passes::settings::{
    RenderSettings, Sampling, Upsample, MAX_EXP_SQUARINGS, MIN_ETA, MIN_RECEIVER_SCALE,
};
use serde::{Deserialize, Serialize};

use super::colormap::Colormap;
use super::orbit::OrbitCamera;

/// Largest receiver-buffer ratio the slider offers (any integer >= 1 is valid).
pub const MAX_RECEIVER_SCALE: u32 = 32;

/// Split-screen comparisons: the left half renders with the first mode, the right half
/// with the second.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum CompareMode {
    /// Bilateral (left) against bilinear (right) upsampling.
    #[default]
    BilateralVsBilinear,
    /// Averaged (left, eq. 14-15) against exact (right, eq. 16-17) indirect.
    AveragedVsExact,
    /// Point-sampled (left, eq. 13) against averaged (right) indirect.
    PointVsAveraged,
    /// The current receiver buffer (left) against full-resolution shading (right).
    ReceiverVsFull,
}

impl CompareMode {
    /// Every mode, in UI order.
    pub const ALL: [Self; 4] =
        [Self::BilateralVsBilinear, Self::AveragedVsExact, Self::PointVsAveraged, Self::ReceiverVsFull];

    /// UI label.
    #[must_use]
    pub fn label(self) -> &'static str {
        match self {
            Self::BilateralVsBilinear => "bilateral | bilinear",
            Self::AveragedVsExact => "averaged | exact indirect",
            Self::PointVsAveraged => "point | averaged indirect",
            Self::ReceiverVsFull => "receiver buffer | full resolution",
        }
    }

    /// The settings of the left (`right = false`) or right half, from the current ones.
    #[must_use]
    pub fn side(self, base: &InspectorSettings, right: bool) -> InspectorSettings {
        let mut s = base.clone();
        match (self, right) {
            (Self::BilateralVsBilinear, false) => s.render.upsample = Upsample::Bilateral,
            (Self::BilateralVsBilinear, true) => s.render.upsample = Upsample::Bilinear,
            (Self::AveragedVsExact, false) | (Self::PointVsAveraged, true) => {
                s.render.params.indirect = IndirectOperator::Averaged;
            }
            (Self::AveragedVsExact, true) => s.render.params.indirect = IndirectOperator::Exact,
            (Self::PointVsAveraged, false) => s.render.params.indirect = IndirectOperator::Point,
            (Self::ReceiverVsFull, false) => {}
            (Self::ReceiverVsFull, true) => s.render.upsample = Upsample::Full,
        }
        s
    }
}

/// Which wireframe overlays the viewport draws.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default)]
pub struct OverlaySettings {
    /// Proxies as wireframe spheres.
    pub proxies: bool,
    /// Shadow spheres of influence (radius `eta_shadow * r`).
    pub shadow_influence: bool,
    /// Indirect spheres of influence (radius `eta_indirect * r`).
    pub indirect_influence: bool,
}

impl Default for OverlaySettings {
    fn default() -> Self {
        Self { proxies: true, shadow_influence: false, indirect_influence: false }
    }
}

/// How a buffer is shown in the buffer browser.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct BufferView {
    /// Name of the shown buffer (`None`: the final image).
    pub buffer: Option<String>,
    /// For SH buffers: the coefficient (0..16) shown; otherwise the channel (0..4).
    pub coefficient: u32,
    /// Show R, G, B together instead of one channel.
    pub rgb: bool,
    /// Colour map of single-channel views.
    pub colormap: Colormap,
    /// Fit the range to the buffer's values at the hovered pixel's neighbourhood.
    pub auto_range: bool,
    /// Value at the colour map's start.
    pub min: f32,
    /// Value at the colour map's end.
    pub max: f32,
}

impl Default for BufferView {
    fn default() -> Self {
        Self {
            buffer: None,
            coefficient: 0,
            rgb: false,
            colormap: Colormap::Viridis,
            auto_range: false,
            min: 0.0,
            max: 1.0,
        }
    }
}

/// Where the scene came from, so it can be reopened next time.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum SceneSource {
    /// The embedded default scene.
    Default,
    /// A built-in scene by name.
    Builtin(String),
    /// A scene, glTF or OBJ file.
    File(PathBuf),
}

/// Everything the inspector remembers between runs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct InspectorSettings {
    /// The renderer's settings the parameter panel edits; the display size is the
    /// viewport's ([`Self::render_settings`]).
    pub render: RenderSettings,
    /// Environment map file, `None` for the scene's own lighting.
    pub environment: Option<PathBuf>,
    /// Overlays.
    pub overlay: OverlaySettings,
    /// Animation playing.
    pub playing: bool,
    /// Animation speed factor.
    pub speed: f32,
    /// Split-screen comparison on.
    pub compare: bool,
    /// The comparison.
    pub compare_mode: CompareMode,
    /// Divider position, 0 (left edge) to 1 (right edge).
    pub divider: f32,
    /// The buffer browser's view.
    pub view: BufferView,
    /// The scene last opened.
    pub scene: SceneSource,
    /// The camera, when the user moved it away from the scene's.
    pub camera: Option<OrbitCamera>,
    /// Render a cheaper preview while the user drags ([`crate::preview`]).
    pub preview: bool,
}

impl Default for InspectorSettings {
    fn default() -> Self {
        Self {
            render: RenderSettings::default(),
            environment: None,
            overlay: OverlaySettings::default(),
            playing: true,
            speed: 1.0,
            compare: false,
            compare_mode: CompareMode::default(),
            divider: 0.5,
            view: BufferView::default(),
            scene: SceneSource::Default,
            camera: None,
            preview: true,
        }
    }
}

/// eframe storage key of the settings.
pub const STORAGE_KEY: &str = "proxygi_inspector_settings";

impl InspectorSettings {
    /// Restores the settings from eframe storage (defaults when absent or unreadable:
    /// an old or hand-edited file must never stop the inspector).
    #[must_use]
    pub fn load(storage: Option<&dyn eframe::Storage>) -> Self {
        storage
            .and_then(|s| s.get_string(STORAGE_KEY))
            .and_then(|json| serde_json::from_str::<Self>(&json).ok())
            .map(Self::sanitized)
            .unwrap_or_default()
    }

    /// Saves the settings to eframe storage.
    pub fn save(&self, storage: &mut dyn eframe::Storage) {
        if let Ok(json) = serde_json::to_string(self) {
            storage.set_string(STORAGE_KEY, json);
        }
    }

    /// The renderer's settings for a `width` x `height` display.
    #[must_use]
    pub fn render_settings(&self, width: u32, height: u32) -> RenderSettings {
        RenderSettings { width, height, ..self.render }
    }

    /// Clamps every field into the range the UI offers and the renderer accepts (restored
    /// settings may come from an older version or a hand-edited file); a non-finite
    /// number takes its default.
    #[must_use]
    pub fn sanitized(mut self) -> Self {
        let defaults = Self::default();
        let finite_or = |v: f32, d: f32| if v.is_finite() { v } else { d };
        let (r, d) = (&mut self.render, &defaults.render);
        r.receiver_scale = r.receiver_scale.max(MIN_RECEIVER_SCALE);
        if r.sampling == Sampling::Adaptive {
            // The pyramid halves the receiver ratio per level.
            r.receiver_scale = r.receiver_scale.next_power_of_two().min(MAX_RECEIVER_SCALE);
        }
        r.refine_tolerance = finite_or(r.refine_tolerance, d.refine_tolerance).max(0.0);
        r.params.eta_shadow = finite_or(r.params.eta_shadow, d.params.eta_shadow).max(MIN_ETA);
        r.params.eta_indirect = finite_or(r.params.eta_indirect, d.params.eta_indirect).max(MIN_ETA);
        r.params.exp_squarings = r.params.exp_squarings.min(MAX_EXP_SQUARINGS);
        r.exposure = finite_or(r.exposure, d.exposure).clamp(-16.0, 16.0);
        r.env_intensity = finite_or(r.env_intensity, d.env_intensity).max(0.0);
        r.env_rotation_deg = finite_or(r.env_rotation_deg, d.env_rotation_deg).rem_euclid(360.0);
        self.speed = finite_or(self.speed, defaults.speed).clamp(0.0, 8.0);
        self.divider = finite_or(self.divider, defaults.divider).clamp(0.0, 1.0);
        self.view.coefficient = self.view.coefficient.min(15);
        self
    }
}

#[cfg(test)]
mod tests {
    use proxygi_core::ShadeParams;
    use proxygi_passes::settings::{Accumulation, Fallback};

    use super::*;

    #[test]
    fn settings_round_trip_through_json_and_tolerate_missing_fields() {
        let mut s = InspectorSettings::default();
        s.render.params.eta_shadow = 7.5;
        s.render.receiver_scale = 3;
        s.compare_mode = CompareMode::AveragedVsExact;
        s.environment = Some("sky.hdr".into());
        let json = serde_json::to_string(&s).expect("serialize");
        let back: InspectorSettings = serde_json::from_str(&json).expect("deserialize");
        assert_eq!(back, s);
        // A file from an older version with only some fields keeps the defaults elsewhere.
        let partial: InspectorSettings =
            serde_json::from_str(r#"{"render": {"receiver_scale": 4}}"#).expect("partial");
        assert_eq!(partial.render.receiver_scale, 4);
        assert_eq!(partial.render.params, ShadeParams::default());
    }

    #[test]
    fn render_settings_carry_every_panel_value() {
        let mut s = InspectorSettings::default();
        s.render = RenderSettings {
            receiver_scale: 3,
            accumulation: Accumulation::Raster,
            upsample: Upsample::Bilinear,
            fallback: Fallback::InterpolateShaded,
            exposure: -1.5,
            env_intensity: 2.0,
            env_rotation_deg: 90.0,
            show_background: false,
            ..s.render
        };
        s.render.params.eta_shadow = 9.0;
        s.render.params.indirect = IndirectOperator::Exact;
        let r = s.render_settings(640, 360);
        assert_eq!((r.width, r.height, r.receiver_scale), (640, 360, 3));
        assert_eq!(r.params, s.render.params);
        assert_eq!((r.upsample, r.fallback), (Upsample::Bilinear, Fallback::InterpolateShaded));
        assert_eq!(r.accumulation, Accumulation::Raster);
        assert_eq!((r.exposure, r.env_intensity, r.env_rotation_deg), (-1.5, 2.0, 90.0));
        assert!(!r.show_background);
        let mut full = s;
        (full.render.upsample, full.render.fallback) = (Upsample::Full, Fallback::Reshade);
        let r = full.render_settings(1, 1);
        assert_eq!((r.upsample, r.fallback), (Upsample::Full, Fallback::Reshade));
    }

    #[test]
    fn sanitizing_clamps_out_of_range_values() {
        let mut s = InspectorSettings { divider: 3.0, ..Default::default() };
        (s.render.receiver_scale, s.render.exposure, s.render.params.eta_shadow) = (0, f32::NAN, -2.0);
        let s = s.sanitized();
        assert_eq!(s.render.receiver_scale, 1);
        assert_eq!(s.divider, 1.0);
        assert_eq!(s.render.exposure, 0.0);
        assert_eq!(s.render.params.eta_shadow, 1.0);
    }

    #[test]
    fn sanitized_settings_pass_the_renderers_validator() {
        let mut s = InspectorSettings::default();
        s.render = RenderSettings {
            receiver_scale: 0,
            exposure: f32::INFINITY,
            env_intensity: -3.0,
            env_rotation_deg: f32::NAN,
            ..s.render
        };
        s.render.params.eta_shadow = 0.25;
        s.render.params.eta_indirect = f32::NAN;
        s.render.params.exp_squarings = 99;
        assert!(s.render_settings(64, 64).validate(64).is_err());
        let r = s.sanitized().render_settings(64, 64);
        assert!(r.validate(64).is_ok(), "{:?}", r.validate(64));
        assert_eq!(r.params.eta_indirect, ShadeParams::default().eta_indirect, "NaN takes the default");
    }

    #[test]
    fn comparison_sides_differ_only_in_the_compared_setting() {
        let base = InspectorSettings::default();
        for mode in CompareMode::ALL {
            let (left, right) = (mode.side(&base, false), mode.side(&base, true));
            assert_ne!(left, right, "{mode:?} compares nothing");
            let mut l = left.clone();
            l.render.upsample = right.render.upsample;
            l.render.params.indirect = right.render.params.indirect;
            assert_eq!(l, right, "{mode:?} changes more than upsampling and the operator");
        }
    }
}
