//! The live parameter panel: every field of the renderer's settings, edited in place on
//! [`InspectorSettings::render`] (the renderer picks the new values up on the next frame).
//!
//! - The shading model's presets: PG07's ([`ShadeParams::paper`]) and the project's
//!   defaults, one click each, with which one the settings are (or "edited").
//! - `eta` for shadows and for indirect light: the expansion factors of the spheres of
//!   influence (PG07 section 4.1); the viewport draws those spheres while they change.
//! - The receiver-buffer ratio (PG07 section 4: display / k per axis).
//! - HYB squarings of the SH exponential (PG07 eq. 4, SHEXP; docs/method.md section 3).
//! - Every choice field (operator, accumulation, upsampling, rules, ...), as the settings
//!   list them (`RenderSettings::visit_choices`): a combo box of its [`Choice::ALL`] by
//!   [`Choice::label`], with [`Choice::help`] as the tooltip. A new choice setting appears
//!   here without a change to this file.
//! - Smooth clamping, shadows, the background; exposure; environment intensity and rotation.
//!
//! Each row names the settings field it edits ([`ParameterChanges::shown`]), so a test can
//! check that the panel edits every field of `RenderSettings`.

use proxygi_core::{Choice, IndirectOperator, ShadeParams};
use proxygi_passes::settings::{Sampling, MAX_EXP_SQUARINGS, MIN_ETA, MIN_RECEIVER_SCALE};
use proxygi_passes::shading_args::ChoiceVisitor;

use super::settings::{InspectorSettings, MAX_RECEIVER_SCALE};

/// Largest `eta` the sliders offer (the renderer accepts any finite value >= 1).
const MAX_ETA_SLIDER: f32 = 40.0;

/// What the panel drew and what changed this frame that needs more than a new
/// `RenderSettings`.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ParameterChanges {
    /// `eta_shadow` changed: flash the shadow spheres of influence.
    pub eta_shadow: bool,
    /// `eta_indirect` changed: flash the indirect spheres of influence.
    pub eta_indirect: bool,
    /// The `RenderSettings` fields the panel shows a widget for (serde's names).
    pub shown: Vec<&'static str>,
}

/// The shading models the panel's presets set in one click: PG07's
/// ([`ShadeParams::paper`], what `proxygi figures` reproduces the paper with) and the
/// project's defaults ([`ShadeParams::default`], chosen against the all-bounce truth).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShadingPreset {
    Paper,
    Defaults,
}

impl ShadingPreset {
    /// Every preset, in UI order.
    pub const ALL: [Self; 2] = [Self::Paper, Self::Defaults];

    /// The preset's shading parameters.
    #[must_use]
    pub fn params(self) -> ShadeParams {
        match self {
            Self::Paper => ShadeParams::paper(),
            Self::Defaults => ShadeParams::default(),
        }
    }

    /// UI label.
    #[must_use]
    pub fn label(self) -> &'static str {
        match self {
            Self::Paper => "PG07",
            Self::Defaults => "defaults",
        }
    }

    /// UI tooltip.
    #[must_use]
    pub fn help(self) -> &'static str {
        match self {
            Self::Paper => "PG07's shading model in every choice (ShadeParams::paper: eta 15/10, the paper's rules, eq. 12's normalization, the sun in the SH, the product transfer, the unshadowed bounce, the sky below the ground, no far field).",
            Self::Defaults => "The project's defaults, chosen against the all-bounce truth (README, \"Accuracy\").",
        }
    }

    /// The preset `params` equal, if any.
    #[must_use]
    pub fn of(params: &ShadeParams) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.params() == *params)
    }
}

/// One grid row: the label `name` and `widget` (given the label's id), editing the settings
/// field `field`. Returns the widget's response.
fn row(
    ui: &mut egui::Ui,
    shown: &mut Vec<&'static str>,
    field: &'static str,
    name: &str,
    widget: impl FnOnce(&mut egui::Ui) -> egui::Response,
) -> egui::Response {
    shown.push(field);
    let label = ui.label(name);
    let response = widget(ui).labelled_by(label.id);
    ui.end_row();
    response
}

/// One row per choice field of the settings (`RenderSettings::visit_choices`): a combo box
/// listing its [`Choice::ALL`], each value shown by its label with its help as the tooltip.
struct ChoiceRows<'a> {
    ui: &'a mut egui::Ui,
    shown: &'a mut Vec<&'static str>,
}

impl ChoiceVisitor for ChoiceRows<'_> {
    fn choice<T: Choice>(&mut self, field: &'static str, name: &'static str, value: &mut T) {
        row(self.ui, self.shown, field, name, |ui| {
            egui::ComboBox::from_id_salt(field)
                .selected_text(value.label())
                .show_ui(ui, |ui| {
                    for &option in T::ALL {
                        ui.selectable_value(value, option, option.label()).on_hover_text(option.help());
                    }
                })
                .response
                .on_hover_text(value.help())
        });
    }
}

/// Draws the panel; returns what it drew and what changed beyond plain settings.
pub fn parameters_ui(ui: &mut egui::Ui, s: &mut InspectorSettings) -> ParameterChanges {
    let mut changes = ParameterChanges::default();
    let shown = &mut changes.shown;
    let r = &mut s.render;
    egui::Grid::new("parameters_grid").num_columns(2).show(ui, |ui| {
        ui.label("shading model");
        ui.horizontal(|ui| {
            for preset in ShadingPreset::ALL {
                let response = ui
                    .selectable_label(ShadingPreset::of(&r.params) == Some(preset), preset.label())
                    .on_hover_text(preset.help());
                if response.clicked() {
                    let params = preset.params();
                    changes.eta_shadow |= params.eta_shadow != r.params.eta_shadow;
                    changes.eta_indirect |= params.eta_indirect != r.params.eta_indirect;
                    r.params = params;
                }
            }
            if ShadingPreset::of(&r.params).is_none() {
                ui.weak("(edited)");
            }
        });
        ui.end_row();
        let eta = |value| egui::Slider::new(value, MIN_ETA..=MAX_ETA_SLIDER).step_by(0.1);
        changes.eta_shadow |=
            row(ui, shown, "eta_shadow", "η shadow", |ui| ui.add(eta(&mut r.params.eta_shadow))).changed();
        changes.eta_indirect |=
            row(ui, shown, "eta_indirect", "η indirect", |ui| ui.add(eta(&mut r.params.eta_indirect)))
                .changed();
        row(ui, shown, "receiver_scale", "receiver ratio", |ui| {
            ui.horizontal(|ui| {
                for k in [1, 2, 4, 8] {
                    ui.selectable_value(&mut r.receiver_scale, k, format!("{k}"));
                }
                ui.add(
                    egui::DragValue::new(&mut r.receiver_scale)
                        .range(MIN_RECEIVER_SCALE..=MAX_RECEIVER_SCALE)
                        .prefix("1/"),
                )
            })
            .inner
        });
        row(ui, shown, "exp_squarings", "HYB squarings", |ui| {
            ui.add(egui::Slider::new(&mut r.params.exp_squarings, 0..=MAX_EXP_SQUARINGS))
        });

        r.visit_choices(&mut ChoiceRows { ui, shown });
        let adaptive = r.sampling == Sampling::Adaptive;
        if adaptive && !r.receiver_scale.is_power_of_two() {
            // The pyramid halves the receiver ratio per level.
            r.receiver_scale = r.receiver_scale.next_power_of_two();
        }
        row(ui, shown, "refine_tolerance", "refine tolerance", |ui| {
            ui.add_enabled(adaptive, egui::Slider::new(&mut r.refine_tolerance, 0.0..=1.0).step_by(0.01))
                .on_hover_text(
                    "Adaptive sampling refines a block of the receiver buffer where two of its samples on one surface differ in irradiance by this fraction of their mean, a block of each finer level at twice its parent's (docs/method.md 8.1).",
                )
        });

        ui.label("switches");
        ui.vertical(|ui| {
            shown.extend(["smooth_clamp", "shadows", "far_field", "show_background"]);
            ui.checkbox(&mut r.params.smooth_clamp, "smooth clamping");
            ui.checkbox(&mut r.params.shadows, "shadows");
            ui.checkbox(&mut r.params.far_field, "far field").on_hover_text(
                "Each object's light and shadow beyond its proxies' spheres of influence, as one far emitter and occluder (docs/method.md 6.8).",
            );
            ui.checkbox(&mut r.show_background, "environment background");
            let mut indirect_on = r.params.indirect != IndirectOperator::Off;
            if ui.checkbox(&mut indirect_on, "indirect").changed() {
                r.params.indirect =
                    if indirect_on { IndirectOperator::Averaged } else { IndirectOperator::Off };
            }
        });
        ui.end_row();

        row(ui, shown, "exposure", "exposure (EV)", |ui| {
            ui.add(egui::Slider::new(&mut r.exposure, -8.0..=8.0).step_by(0.1))
        });
        row(ui, shown, "env_intensity", "env intensity", |ui| {
            ui.add(egui::Slider::new(&mut r.env_intensity, 0.0..=8.0).logarithmic(true))
        });
        row(ui, shown, "env_rotation_deg", "env rotation", |ui| {
            ui.add(egui::Slider::new(&mut r.env_rotation_deg, 0.0..=360.0).suffix("°"))
        });
    });
    changes
}

#[cfg(test)]
mod tests {
    use proxygi_passes::RenderSettings;

    use super::*;

    /// The presets are PG07's model and the defaults, and tell them apart from an edit.
    #[test]
    fn presets_name_the_models() {
        assert_eq!(ShadingPreset::of(&ShadeParams::paper()), Some(ShadingPreset::Paper));
        assert_eq!(ShadingPreset::of(&ShadeParams::default()), Some(ShadingPreset::Defaults));
        assert_ne!(ShadingPreset::Paper.params(), ShadingPreset::Defaults.params());
        let edited = ShadeParams { eta_shadow: 12.5, ..ShadeParams::default() };
        assert_eq!(ShadingPreset::of(&edited), None);
    }

    /// The panel edits every field of the renderer's settings but the display size, which
    /// the viewport sets.
    #[test]
    fn the_panel_edits_every_setting() {
        let ctx = egui::Context::default();
        let mut settings = InspectorSettings::default();
        let mut shown = Vec::new();
        let mut output =
            ctx.run_ui(egui::RawInput::default(), |ui| shown = parameters_ui(ui, &mut settings).shown);
        output.textures_delta.clear();
        for field in RenderSettings::field_names() {
            let by_the_viewport = field == "width" || field == "height";
            assert_eq!(
                shown.contains(&field.as_str()),
                !by_the_viewport,
                "the panel and the setting {field}"
            );
        }
        for (i, field) in shown.iter().enumerate() {
            assert!(!shown[..i].contains(field), "{field} shown twice");
        }
    }
}
