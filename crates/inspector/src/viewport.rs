//! Drawing the viewport: the rendered image (or a visualized buffer), the split-screen
//! comparison with its draggable divider, and the wireframe overlays of the proxies and
//! their spheres of influence (PG07 section 4.1: radius `eta * r`).

use proxygi_core::Proxy;

use super::overlay::{paint_sphere, Projector};

/// Overlay colours.
const PROXY_COLOR: egui::Color32 = egui::Color32::from_rgb(255, 220, 80);
const SELECTED_COLOR: egui::Color32 = egui::Color32::from_rgb(255, 90, 40);
const SHADOW_COLOR: egui::Color32 = egui::Color32::from_rgb(90, 170, 255);
const INDIRECT_COLOR: egui::Color32 = egui::Color32::from_rgb(120, 255, 140);
/// Half-width of the divider's grab area, points.
const DIVIDER_GRAB: f32 = 6.0;

/// Draws `texture` over `rect` (whole image).
pub fn paint_image(painter: &egui::Painter, rect: egui::Rect, texture: egui::TextureId) {
    let uv = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0));
    painter.image(texture, rect, uv, egui::Color32::WHITE);
}

/// Draws the left part of `left` and the right part of `right`, split at `divider`
/// (0..1 of the width), with a divider line the user can drag; returns the new divider.
pub fn split_ui(
    ui: &mut egui::Ui,
    rect: egui::Rect,
    left: egui::TextureId,
    right: egui::TextureId,
    divider: f32,
    labels: (&str, &str),
) -> f32 {
    let x = rect.left() + divider.clamp(0.0, 1.0) * rect.width();
    let painter = ui.painter_at(rect);
    let left_rect = egui::Rect::from_min_max(rect.min, egui::pos2(x, rect.bottom()));
    let right_rect = egui::Rect::from_min_max(egui::pos2(x, rect.top()), rect.max);
    painter.image(
        left,
        left_rect,
        egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(divider, 1.0)),
        egui::Color32::WHITE,
    );
    painter.image(
        right,
        right_rect,
        egui::Rect::from_min_max(egui::pos2(divider, 0.0), egui::pos2(1.0, 1.0)),
        egui::Color32::WHITE,
    );
    let grab = egui::Rect::from_min_max(
        egui::pos2(x - DIVIDER_GRAB, rect.top()),
        egui::pos2(x + DIVIDER_GRAB, rect.bottom()),
    );
    let response = ui.interact(grab, ui.scope_id().with("split_divider"), egui::Sense::drag());
    let mut new_divider = divider;
    if response.dragged() {
        if let Some(pos) = response.interact_pointer_pos() {
            new_divider = ((pos.x - rect.left()) / rect.width()).clamp(0.0, 1.0);
        }
    }
    if response.hovered() || response.dragged() {
        ui.ctx().set_cursor_icon(egui::CursorIcon::ResizeHorizontal);
    }
    let stroke_width = if response.hovered() || response.dragged() { 3.0 } else { 1.5 };
    painter.line_segment(
        [egui::pos2(x, rect.top()), egui::pos2(x, rect.bottom())],
        egui::Stroke::new(stroke_width, egui::Color32::WHITE),
    );
    let font = egui::FontId::proportional(13.0);
    let shadowed_text = |pos: egui::Pos2, align: egui::Align2, text: &str| {
        painter.text(pos + egui::vec2(1.0, 1.0), align, text, font.clone(), egui::Color32::BLACK);
        painter.text(pos, align, text, font.clone(), egui::Color32::WHITE);
    };
    shadowed_text(egui::pos2(x - 8.0, rect.top() + 8.0), egui::Align2::RIGHT_TOP, labels.0);
    shadowed_text(egui::pos2(x + 8.0, rect.top() + 8.0), egui::Align2::LEFT_TOP, labels.1);
    new_divider
}

/// Which overlays to draw this frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct OverlayRequest {
    /// Proxies as wireframe spheres.
    pub proxies: bool,
    /// Shadow spheres of influence with this `eta`.
    pub shadow_eta: Option<f32>,
    /// Indirect spheres of influence with this `eta`.
    pub indirect_eta: Option<f32>,
    /// The selected proxy (always drawn, highlighted).
    pub selected: Option<usize>,
}

/// Draws the overlays of `proxies` over `rect`.
pub fn paint_overlays(
    painter: &egui::Painter,
    projector: &Projector,
    proxies: &[Proxy],
    request: &OverlayRequest,
) {
    for (i, p) in proxies.iter().enumerate() {
        let selected = request.selected == Some(i);
        // The spheres of influence (eta r, PG07 section 4.1), outlines only.
        for (eta, color) in [(request.shadow_eta, SHADOW_COLOR), (request.indirect_eta, INDIRECT_COLOR)] {
            if let Some(eta) = eta {
                let stroke = egui::Stroke::new(1.0, color.gamma_multiply(0.7));
                paint_sphere(painter, projector, p.center, eta * p.radius, false, stroke);
            }
        }
        if request.proxies || selected {
            let (color, width) = if selected { (SELECTED_COLOR, 2.0) } else { (PROXY_COLOR, 1.0) };
            paint_sphere(painter, projector, p.center, p.radius, true, egui::Stroke::new(width, color));
        }
    }
}
