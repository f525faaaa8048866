//! The live parameter panel: every knob of the technique, edited in place on
//! [`InspectorSettings`] (the renderer picks the new values up on the next frame).
//!
//! - `eta` for shadows and for indirect light: the expansion factors of the spheres of
//!   influence (PG07 section 4.1); the viewport draws those spheres while they change.
//! - The receiver-buffer ratio (PG07 section 4: display / k per axis).
//! - HYB squarings of the SH exponential (PG07 eq. 4, SHEXP; docs/method.md section 3).
//! - The indirect operator: point (eq. 13), averaged (eq. 14-15), exact (eq. 16-17).
//! - Accumulation: raster splatting of bounding meshes (PG07 section 4.1) or tiled compute.
//! - Upsampling (bilateral eq. 11, bilinear, full) and the fallback for unmatched pixels.
//! - Smooth clamping (PG07 section 4.1) and the replacement rules (docs/method.md sections 7
//!   and 4); shadows and
//!   indirect light on or off; exposure; environment intensity and rotation.

use proxygi_core::bounce::Bounce;
use proxygi_core::indirect::Normalization;
use proxygi_core::lit_cosine::TransferModel;
use proxygi_core::sun::SunModel;
use proxygi_core::{IndirectOperator, RuleSet};
use proxygi_passes::settings::{
    Accumulation, CoarseReceivers, Fallback, Upsample, MAX_EXP_SQUARINGS, MIN_ETA, MIN_RECEIVER_SCALE,
};

use super::settings::{InspectorSettings, MAX_RECEIVER_SCALE};

/// Largest `eta` the sliders offer (the renderer accepts any finite value >= 1).
const MAX_ETA_SLIDER: f32 = 40.0;

/// What changed this frame that needs more than a new `RenderSettings`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ParameterChanges {
    /// `eta_shadow` changed: flash the shadow spheres of influence.
    pub eta_shadow: bool,
    /// `eta_indirect` changed: flash the indirect spheres of influence.
    pub eta_indirect: bool,
}

/// UI label of an indirect operator.
#[must_use]
pub fn operator_label(op: IndirectOperator) -> &'static str {
    match op {
        IndirectOperator::Off => "off",
        IndirectOperator::Point => "point (eq. 13)",
        IndirectOperator::Averaged => "averaged (eq. 14-15)",
        IndirectOperator::Exact => "exact (eq. 16-17)",
    }
}

fn accumulation_label(method: Accumulation) -> &'static str {
    match method {
        Accumulation::Raster => "raster splats (sec. 4.1)",
        Accumulation::Tiled => "tiled compute",
    }
}

fn coarse_receivers_label(source: CoarseReceivers) -> &'static str {
    match source {
        CoarseReceivers::Reduce => "reduced from display",
        CoarseReceivers::Raster => "rasterized (sec. 4)",
    }
}

fn upsample_label(mode: Upsample) -> &'static str {
    match mode {
        Upsample::Bilateral => "bilateral (eq. 11)",
        Upsample::Bilinear => "bilinear",
        Upsample::Full => "full resolution",
    }
}

fn rules_label(rules: RuleSet) -> &'static str {
    match rules {
        RuleSet::Off => "off",
        RuleSet::Paper => "SHEXP's (PG07)",
        RuleSet::ReceiverAware => "receiver-aware",
    }
}

fn normalization_label(normalization: Normalization) -> &'static str {
    match normalization {
        Normalization::SolidAngle => "solid angle (eq. 12)",
        Normalization::Projected => "projected solid angle",
    }
}

fn bounce_label(bounce: Bounce) -> &'static str {
    match bounce {
        Bounce::Unshadowed => "unshadowed (PG07)",
        Bounce::Shadowed => "shadowed by proxies and ground",
    }
}

fn sun_label(sun: SunModel) -> &'static str {
    match sun {
        SunModel::Sh => "in the SH (PG07)",
        SunModel::Directional => "directional light",
    }
}

fn transfer_label(transfer: TransferModel) -> &'static str {
    match transfer {
        TransferModel::Product => "H(N) * L product (PG07)",
        TransferModel::Exact => "exact lit cosine",
    }
}

fn fallback_label(mode: Fallback) -> &'static str {
    match mode {
        Fallback::Reshade => "reshade from all proxies",
        Fallback::InterpolateShaded => "interpolate shaded",
    }
}

/// One grid row: the label `name` and a combo box (salt `id`) choosing `value` among
/// `options`, each shown as `label_of` names it. Returns the combo box's response.
fn choice_row<T: Copy + PartialEq>(
    ui: &mut egui::Ui,
    name: &str,
    id: &str,
    value: &mut T,
    options: &[T],
    label_of: fn(T) -> &'static str,
) -> egui::Response {
    let label = ui.label(name);
    let response = egui::ComboBox::from_id_salt(id)
        .selected_text(label_of(*value))
        .show_ui(ui, |ui| {
            for &option in options {
                ui.selectable_value(value, option, label_of(option));
            }
        })
        .response
        .labelled_by(label.id);
    ui.end_row();
    response
}

/// Draws the panel; returns what changed beyond plain settings.
pub fn parameters_ui(ui: &mut egui::Ui, s: &mut InspectorSettings) -> ParameterChanges {
    let mut changes = ParameterChanges::default();
    egui::Grid::new("parameters_grid").num_columns(2).show(ui, |ui| {
        let label = ui.label("η shadow");
        changes.eta_shadow = ui
            .add(egui::Slider::new(&mut s.shade.eta_shadow, MIN_ETA..=MAX_ETA_SLIDER).step_by(0.1))
            .labelled_by(label.id)
            .changed();
        ui.end_row();

        let label = ui.label("η indirect");
        changes.eta_indirect = ui
            .add(egui::Slider::new(&mut s.shade.eta_indirect, MIN_ETA..=MAX_ETA_SLIDER).step_by(0.1))
            .labelled_by(label.id)
            .changed();
        ui.end_row();

        let label = ui.label("receiver ratio");
        ui.horizontal(|ui| {
            for k in [1, 2, 4, 8] {
                ui.selectable_value(&mut s.receiver_scale, k, format!("{k}"));
            }
            ui.add(
                egui::DragValue::new(&mut s.receiver_scale)
                    .range(MIN_RECEIVER_SCALE..=MAX_RECEIVER_SCALE)
                    .prefix("1/"),
            )
            .labelled_by(label.id);
        });
        ui.end_row();

        let label = ui.label("HYB squarings");
        ui.add(egui::Slider::new(&mut s.shade.exp_squarings, 0..=MAX_EXP_SQUARINGS)).labelled_by(label.id);
        ui.end_row();

        choice_row(
            ui,
            "indirect operator",
            "indirect_operator",
            &mut s.shade.indirect,
            &[IndirectOperator::Off, IndirectOperator::Point, IndirectOperator::Averaged, IndirectOperator::Exact],
            operator_label,
        );
        choice_row(
            ui,
            "accumulation",
            "accumulation",
            &mut s.accumulation,
            &[Accumulation::Raster, Accumulation::Tiled],
            accumulation_label,
        );
        choice_row(
            ui,
            "coarse receivers",
            "coarse_receivers",
            &mut s.coarse_receivers,
            &[CoarseReceivers::Reduce, CoarseReceivers::Raster],
            coarse_receivers_label,
        );
        choice_row(
            ui,
            "upsampling",
            "upsample_mode",
            &mut s.upsample,
            &[Upsample::Bilateral, Upsample::Bilinear, Upsample::Full],
            upsample_label,
        );
        choice_row(ui, "replacement rules", "rules", &mut s.shade.rules, &RuleSet::ALL, rules_label).on_hover_text(
            "Which proxies near a receiver's tangent plane are replaced or dropped: SHEXP's rules \
             everywhere, or only on the proxy's own object and inside it (docs/method.md section 4)",
        );
        choice_row(
            ui,
            "indirect overlap",
            "normalization",
            &mut s.shade.normalization,
            &Normalization::ALL,
            normalization_label,
        )
        .on_hover_text(
            "How the summed indirect light is normalized where proxies overlap: by solid angles \
             (PG07 eq. 12) or by solid angles weighted with the receiver's cosine (docs/method.md section 6.5)",
        );
        choice_row(ui, "sun", "sun", &mut s.shade.sun, &SunModel::ALL, sun_label).on_hover_text(
            "How the direct term lights with the environment's sun: left in the order-4 SH lighting \
             (PG07 eq. 10), or split off the image as a directional light seen through the occlusion \
             vector (docs/method.md section 5.1); an environment without a sun is the same either way",
        );
        choice_row(ui, "lighting transfer", "transfer", &mut s.shade.transfer, &TransferModel::ALL, transfer_label)
            .on_hover_text(
                "How the direct term's lighting is made: PG07's order-4 product of the clamped cosine \
                 with the order-4 sky (eq. 10), or the order-4 projection of L(s) max(0, N.s) itself, \
                 tabulated over the normal from the environment image (docs/method.md section 5.2); \
                 SH-only environments keep the product",
            );
        choice_row(ui, "proxy bounce", "bounce", &mut s.shade.bounce, &Bounce::ALL, bounce_label).on_hover_text(
            "What the proxies re-radiate: the unshadowed environment (PG07 section 5), or the environment \
             seen from each proxy's centre, shadowed by the other proxies and the ground planes \
             (docs/method.md section 6.6)",
        );
        choice_row(
            ui,
            "fallback",
            "fallback_mode",
            &mut s.fallback,
            &[Fallback::Reshade, Fallback::InterpolateShaded],
            fallback_label,
        );

        ui.label("switches");
        ui.vertical(|ui| {
            ui.checkbox(&mut s.shade.smooth_clamp, "smooth clamping");
            ui.checkbox(&mut s.shade.shadows, "shadows");
            ui.checkbox(&mut s.show_background, "environment background");
            let mut indirect_on = s.shade.indirect != IndirectOperator::Off;
            if ui.checkbox(&mut indirect_on, "indirect").changed() {
                s.shade.indirect =
                    if indirect_on { IndirectOperator::Averaged } else { IndirectOperator::Off };
            }
        });
        ui.end_row();

        let label = ui.label("exposure (EV)");
        ui.add(egui::Slider::new(&mut s.exposure_ev, -8.0..=8.0).step_by(0.1)).labelled_by(label.id);
        ui.end_row();

        let label = ui.label("env intensity");
        ui.add(egui::Slider::new(&mut s.env_intensity, 0.0..=8.0).logarithmic(true)).labelled_by(label.id);
        ui.end_row();

        let label = ui.label("env rotation");
        ui.add(egui::Slider::new(&mut s.env_rotation_deg, 0.0..=360.0).suffix("°")).labelled_by(label.id);
        ui.end_row();
    });
    changes
}
