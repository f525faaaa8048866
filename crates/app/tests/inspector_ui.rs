//! egui_kittest tests of the inspector: the panels' widgets exist, parameter edits made
//! through the widgets reach the renderer's settings, and the viewport shows a rendered
//! frame. They run without a window, on the device the app asks eframe for (the passes'
//! features and limits; lavapipe on machines without a GPU, `WGPU_BACKEND=vulkan`).

use std::sync::{Arc, Mutex};

use eframe::egui_wgpu;
use egui_kittest::kittest::Queryable as _;
use egui_kittest::Harness;
use proxygi_app::inspector::{device, InspectorApp, InspectorOptions};
use proxygi_passes::accumulate::Upsample;

/// Window size of the harness, points (the layout needs the side panels and a viewport).
const SIZE: [f32; 2] = [1400.0, 900.0];

fn harness() -> Harness<'static, InspectorApp> {
    let render_state = egui_kittest::wgpu::create_render_state(
        device::wgpu_setup(),
        egui_wgpu::RendererOptions::PREDICTABLE,
    );
    let app = InspectorApp::new(
        render_state.clone(),
        None,
        &InspectorOptions::default(),
        None,
        Arc::new(Mutex::new(None)),
    )
    .expect("the inspector builds on the test device");
    let mut harness = Harness::builder()
        .with_size(egui::Vec2::from(SIZE))
        .renderer(egui_kittest::wgpu::WgpuTestRenderer::from_render_state(render_state))
        .build_ui_state(|ui, app: &mut InspectorApp| app.frame_ui(ui), app);
    // The app repaints continuously (it animates), so step instead of `run`.
    harness.run_steps(2);
    harness
}

#[test]
fn panels_show_their_widgets() {
    let harness = harness();
    for label in [
        "η shadow",
        "η indirect",
        "receiver ratio",
        "HYB squarings",
        "exposure (EV)",
        "env intensity",
        "env rotation",
        "smooth clamping",
        "replacement rules",
        "shadows",
        "indirect",
        "Pause",
        "Open scene…",
        "Open environment…",
        "proxies",
        "buffer",
    ] {
        assert!(harness.query_by_label(label).is_some(), "no widget labelled {label:?}");
    }
    for fragment in ["Adapter:", "Frame:", "Click a pixel in the viewport"] {
        assert!(harness.query_by_label_contains(fragment).is_some(), "no text containing {fragment:?}");
    }
    assert!(harness.state().errors().problems().is_empty(), "{:?}", harness.state().errors().problems());
}

#[test]
fn eta_shadow_slider_reaches_the_renderer() {
    let mut harness = harness();
    assert_eq!(harness.state().render_settings().params.eta_shadow, 15.0, "default eta");
    harness.get_by_label("η shadow").set_value_accesskit(7.5);
    harness.run_steps(2);
    assert_eq!(harness.state().settings().shade.eta_shadow, 7.5);
    assert_eq!(harness.state().render_settings().params.eta_shadow, 7.5);
}

#[test]
fn receiver_ratio_and_upsampling_reach_the_renderer() {
    let mut harness = harness();
    harness.get_by_label("4").click();
    harness.run_steps(2);
    let settings = *harness.state().render_settings();
    assert_eq!(settings.receiver_scale, 4);
    // The receiver buffer follows the display: ceil(display / 4) per axis.
    assert_eq!(settings.receiver_size().x, settings.width.div_ceil(4));

    harness.get_by_label("bilateral (eq. 11)").click();
    harness.run_steps(1);
    harness.get_by_label("bilinear").click();
    harness.run_steps(2);
    assert_eq!(harness.state().render_settings().upsample, Upsample::Bilinear);
}

#[test]
fn viewport_shows_a_rendered_frame() {
    let mut harness = harness();
    let image = harness.render().expect("the harness renders");
    let settings = *harness.state().render_settings();
    assert!(settings.width > 200 && settings.height > 200, "viewport {}x{}", settings.width, settings.height);
    // Sample the middle of the window (the viewport): a rendered scene is not one flat
    // colour.
    let (w, h) = image.dimensions();
    let mut distinct = std::collections::HashSet::new();
    for y in (h / 4..3 * h / 4).step_by(7) {
        for x in (w * 2 / 5..w * 3 / 5).step_by(7) {
            distinct.insert(image.get_pixel(x, y).0);
        }
    }
    assert!(distinct.len() > 20, "viewport shows only {} colours", distinct.len());
}
