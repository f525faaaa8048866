//! egui_kittest tests of the inspector: the panels' widgets exist, parameter edits made
//! through the widgets reach the renderer's settings, and the viewport shows a rendered
//! frame. They run without a window, on the device the app asks eframe for (the passes'
//! features and limits; lavapipe on machines without a GPU, `WGPU_BACKEND=vulkan`).

use proxygi_core::ShadeParams;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use eframe::egui_wgpu;
use egui_kittest::kittest::Queryable as _;
use egui_kittest::Harness;
use proxygi_inspector::overlay::{ray_sphere, Projector};
use proxygi_inspector::{device, InspectorApp, InspectorOptions};
use proxygi_passes::accumulate::{Accumulation, Upsample};

/// Window size of the harness, points: the two side panels and a small viewport (every
/// frame renders the pipeline on the test device, so the viewport is kept small).
const SIZE: [f32; 2] = [1000.0, 640.0];

fn harness() -> Harness<'static, InspectorApp> {
    harness_from(None)
}

fn harness_from(storage: Option<&dyn eframe::Storage>) -> Harness<'static, InspectorApp> {
    let render_state = egui_kittest::wgpu::create_render_state(
        device::wgpu_setup(),
        egui_wgpu::RendererOptions::PREDICTABLE,
    );
    let app = InspectorApp::new(
        render_state.clone(),
        storage,
        &InspectorOptions::default(),
        None,
        Arc::new(Mutex::new(None)),
    )
    .expect("the inspector builds on the test device");
    let mut harness = Harness::builder()
        .with_size(egui::Vec2::from(SIZE))
        .renderer(egui_kittest::wgpu::WgpuTestRenderer::from_render_state(render_state))
        .build_ui_state(|ui, app: &mut InspectorApp| app.frame_ui(ui), app);
    // The app repaints continuously while it animates, so step instead of `run`. Pausing
    // makes the tests deterministic and cheap: a paused, unchanged frame is not rendered
    // again.
    harness.run_steps(1);
    // (Restored settings may already be paused.)
    if let Some(pause) = harness.query_by_label("Pause") {
        pause.click();
        // The click lands in the first step; the button reads "Play" from the next one.
        harness.run_steps(2);
    }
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
        "Play",
        "Open scene…",
        "Open environment…",
        "proxies",
        "buffer",
    ] {
        // A slider and its value field share their label, so several nodes may match.
        assert!(harness.query_all_by_label(label).next().is_some(), "no widget labelled {label:?}");
    }
    for fragment in ["Adapter:", "Frame:", "Click a pixel in the viewport"] {
        assert!(
            harness.query_all_by_label_contains(fragment).next().is_some(),
            "no text containing {fragment:?}"
        );
    }
    assert!(harness.state().errors().problems().is_empty(), "{:?}", harness.state().errors().problems());
}

#[test]
fn eta_shadow_slider_reaches_the_renderer() {
    let mut harness = harness();
    assert_eq!(
        harness.state().render_settings().params.eta_shadow,
        ShadeParams::default().eta_shadow,
        "default eta"
    );
    // The slider's value field (the node with a value) takes the accessibility SetValue.
    let field = harness.get_all_by_label("η shadow").find(|n| n.value().is_some()).expect("value field");
    field.set_value_accesskit(7.5);
    harness.run_steps(2);
    assert_eq!(harness.state().settings().render.params.eta_shadow, 7.5);
    assert_eq!(harness.state().render_settings().params.eta_shadow, 7.5);
}

#[test]
fn shading_presets_set_the_whole_model() {
    let mut harness = harness();
    harness.get_by_label("Scene").click();
    harness.run_steps(2);
    harness.get_by_label("PG07").click();
    harness.run_steps(2);
    assert_eq!(harness.state().render_settings().params, ShadeParams::paper());
    let field = harness.get_all_by_label("η shadow").find(|n| n.value().is_some()).expect("value field");
    field.set_value_accesskit(12.5);
    harness.run_steps(2);
    assert!(harness.query_by_label("(edited)").is_some(), "an edited model is neither preset");
    harness.get_by_label("defaults").click();
    harness.run_steps(2);
    assert_eq!(harness.state().render_settings().params, ShadeParams::default());
    assert!(harness.query_by_label("(edited)").is_none());
}

#[test]
fn receiver_ratio_and_upsampling_reach_the_renderer() {
    let mut harness = harness();
    // Fold the scene section so the parameters (and the combo box's popup) are on screen.
    harness.get_by_label("Scene").click();
    harness.run_steps(2);
    harness.get_by_label("4").click();
    harness.run_steps(2);
    let settings = *harness.state().render_settings();
    assert_eq!(settings.receiver_scale, 4);
    // The receiver buffer follows the display: ceil(display / 4) per axis.
    assert_eq!(settings.receiver_size().x, settings.width.div_ceil(4));

    // A combo box shows its choice as its value.
    harness.get_by_value("bilateral (eq. 11)").click();
    // The popup opens on the frame after the click.
    harness.run_steps(3);
    harness.get_by_label("bilinear").click();
    harness.run_steps(2);
    assert_eq!(harness.state().render_settings().upsample, Upsample::Bilinear);
}

#[test]
fn accumulation_method_reaches_the_renderer() {
    let mut harness = harness();
    harness.get_by_label("Scene").click();
    harness.run_steps(2);
    assert_eq!(harness.state().render_settings().accumulation, Accumulation::Tiled, "the default");
    harness.get_by_value("tiled compute").click();
    harness.run_steps(3);
    harness.get_by_label("raster splats (sec. 4.1)").click();
    harness.run_steps(2);
    assert_eq!(harness.state().settings().render.accumulation, Accumulation::Raster);
    assert_eq!(harness.state().render_settings().accumulation, Accumulation::Raster);
    assert!(harness.state().errors().problems().is_empty(), "{:?}", harness.state().errors().problems());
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

/// A file dropped on the window.
#[derive(Debug)]
struct Dropped(PathBuf);

impl egui::DroppedFile for Dropped {
    fn path(&self) -> &Path {
        &self.0
    }

    fn bytes(&self) -> Result<Vec<u8>, String> {
        std::fs::read(&self.0).map_err(|e| e.to_string())
    }
}

#[test]
fn a_bad_dropped_file_shows_a_dismissable_error_and_keeps_the_scene() {
    let mut harness = harness();
    let dir = std::env::temp_dir().join(format!("proxygi-inspector-ui-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let bad = dir.join("broken.json");
    std::fs::write(&bad, "{ this is not a scene").expect("write");
    harness.input_mut().dropped_files.push(Arc::new(Dropped(bad.clone())));
    harness.run_steps(2);
    let problems = harness.state().errors().problems().to_vec();
    assert_eq!(problems.len(), 1, "{problems:?}");
    assert_eq!(problems[0].path.as_deref(), Some(bad.as_path()));
    assert_eq!(harness.state().scene().name, "default", "the scene stays");
    assert!(harness.query_all_by_label_contains("broken.json").next().is_some(), "the banner names the file");
    harness.get_by_label("Dismiss").click();
    harness.run_steps(2);
    assert!(harness.state().errors().problems().is_empty());
}

#[test]
fn split_screen_renders_both_modes() {
    let mut harness = harness();
    // Fold the long sections above so the comparison's widgets are on screen (egui gives
    // widgets outside the visible area no accessibility node).
    for section in ["Scene", "Parameters", "Compare"] {
        harness.get_by_label(section).click();
        harness.run_steps(2);
    }
    harness.get_by_label("split screen").click();
    harness.run_steps(2);
    let left = *harness.state().render_settings();
    let right = *harness.state().compare_render_settings().expect("the comparison renderer runs");
    // The default comparison: bilateral on the left, bilinear on the right, same frame.
    assert_eq!((left.upsample, right.upsample), (Upsample::Bilateral, Upsample::Bilinear));
    assert_eq!((left.width, left.height), (right.width, right.height));
    assert!(harness.state().errors().problems().is_empty(), "{:?}", harness.state().errors().problems());
}

#[test]
fn picked_pixel_away_from_every_proxy_is_unoccluded_and_hover_reads_values() {
    let mut harness = harness();
    // With eta = 1 a sphere of influence is the proxy itself, so a ground pixel near the
    // camera lies outside all of them: the accumulated log is empty and O_p = exp*(0) is
    // the constant 1, i.e. (sqrt(4 pi), 0, ..., 0) (PG07 eq. 4).
    let field = harness.get_all_by_label("η shadow").find(|n| n.value().is_some()).expect("value field");
    field.set_value_accesskit(1.0);
    harness.run_steps(2);
    let rect = harness.state().viewport_rect().expect("viewport drawn");
    let pos = egui::pos2(rect.center().x, rect.top() + 0.95 * rect.height());
    click_at(&mut harness, pos);
    // Read-backs arrive a frame or two later.
    harness.run_steps(4);
    let (o_p, _) = harness.state().picked_sh().expect("O_p read back at the picked pixel");
    let one = (4.0 * std::f32::consts::PI).sqrt();
    // HYB's OL table at |fhat| = 0 and the squarings reproduce 1 to f32 rounding.
    assert!((o_p[0] - one).abs() < 1e-3, "DC {} vs sqrt(4 pi) = {one}", o_p[0]);
    assert!(o_p[1..].iter().all(|c| c.abs() < 1e-3), "{o_p:?}");
    let hover = harness.state().hover_readout().expect("hover values");
    assert_eq!(hover.entry, "composite.beauty");
    let rgba = hover.values[0].as_ref().expect("readable");
    assert!(rgba[..3].iter().all(|c| c.is_finite() && *c > 0.0), "lit ground: {rgba:?}");
}

/// The inspector's frame submits the GPU passes of a headless frame of the same settings and
/// no more while nothing asks for more (no intermediate shown, no pointer read-out, no
/// export): a count, not a time, so no host's noise can fool it. Showing an intermediate
/// captures the frame's intermediates, which takes more passes.
#[test]
fn frames_submit_no_more_passes_than_a_headless_frame() {
    let mut harness = harness();
    // A new frame (the harness paused the clock): step the time.
    harness.get_by_label("Play").click();
    harness.run_steps(3);
    harness.get_by_label("Pause").click();
    harness.run_steps(2);
    let app = harness.state();
    let inspector = app.renderer().frame_passes();
    assert_eq!(app.renderer().captured(), proxygi_passes::Capture::Off);

    let gpu = proxygi_passes::Gpu::new_headless().expect("a GPU adapter (install mesa-vulkan-drivers)");
    let (device, queue) = (&gpu.device, &gpu.queue);
    let mut headless = proxygi_passes::Renderer::new(device, queue, app.scene(), app.render_settings())
        .expect("headless renderer");
    headless.render(device, queue, app.pose(), &app.camera()).expect("headless frame");
    assert!(headless.frame_passes() >= 5, "{} passes", headless.frame_passes());
    assert_eq!(inspector, headless.frame_passes(), "the inspector submits passes nothing shows");

    harness.get_by_value("final image").click();
    harness.run_steps(3);
    harness.get_by_label("accumulate.occlusion (SH16)").click();
    harness.run_steps(3);
    assert_eq!(harness.state().renderer().captured(), proxygi_passes::Capture::All);
    assert!(harness.state().renderer().frame_passes() > inspector, "a shown intermediate is not captured");
}

#[test]
fn buffers_show_in_the_viewport_by_name() {
    let mut harness = harness();
    harness.get_by_value("final image").click();
    harness.run_steps(3);
    harness.get_by_label("accumulate.occlusion (SH16)").click();
    harness.run_steps(3);
    assert_eq!(harness.state().settings().view.buffer.as_deref(), Some("accumulate.occlusion"));
    assert!(harness.query_all_by_label_contains("l = 0, m = 0").next().is_some(), "coefficient picker");
    harness.render().expect("renders");
    assert!(harness.state().errors().problems().is_empty(), "{:?}", harness.state().errors().problems());
}

/// eframe storage in memory.
#[derive(Default)]
struct MemoryStorage(HashMap<String, String>);

impl eframe::Storage for MemoryStorage {
    fn get_string(&self, key: &str) -> Option<String> {
        self.0.get(key).cloned()
    }

    fn set_string(&mut self, key: &str, value: String) {
        self.0.insert(key.to_owned(), value);
    }

    fn remove_string(&mut self, key: &str) {
        self.0.remove(key);
    }

    fn flush(&mut self) {}
}

#[test]
fn settings_persist_through_eframe_storage() {
    let mut harness = harness();
    harness.get_by_label("8").click();
    harness.run_steps(1);
    let mut storage = MemoryStorage::default();
    eframe::App::save(harness.state_mut(), &mut storage);
    let restored = harness_from(Some(&storage));
    assert_eq!(restored.state().settings().render.receiver_scale, 8);
    assert_eq!(restored.state().render_settings().receiver_scale, 8);
}

#[test]
fn exr_export_writes_every_layer_of_the_shown_frame() {
    let mut harness = harness();
    for section in ["Scene", "Parameters", "Export"] {
        harness.get_by_label(section).click();
        harness.run_steps(2);
    }
    let dir = std::env::temp_dir().join(format!("proxygi-inspector-exr-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("frame.exr");
    let path_text = path.to_str().expect("utf-8 temp path");
    // The text field (the first node with the value; its text run repeats it).
    let field = harness.get_all_by_value("proxygi-frame.exr").next().expect("EXR path field");
    field.set_text_value_accesskit(path_text);
    harness.run_steps(1);
    harness.get_by_label("Save EXR (all layers)").click();
    harness.run_steps(2);
    assert!(harness.state().errors().problems().is_empty(), "{:?}", harness.state().errors().problems());
    let layers = proxygi_scene::layers::FrameLayers::read_exr(&path).expect("the EXR reads back");
    let settings = harness.state().render_settings();
    assert_eq!((layers.width, layers.height), (settings.width, settings.height));
    assert_eq!(layers.non_finite_count(), 0);
    assert!(layers.alpha.contains(&1.0), "some pixels are covered by the scene");
}

/// Clicks the primary button at `pos`.
fn click_at(harness: &mut Harness<'static, InspectorApp>, pos: egui::Pos2) {
    harness.event(egui::Event::PointerMoved(pos));
    harness.run_steps(1);
    for pressed in [true, false] {
        harness.event(egui::Event::PointerButton {
            pos,
            button: egui::PointerButton::Primary,
            pressed,
            modifiers: egui::Modifiers::NONE,
        });
        harness.run_steps(1);
    }
}

#[test]
fn proxies_are_picked_in_the_viewport_and_resized_from_the_list() {
    let mut harness = harness();
    let rect = harness.state().viewport_rect().expect("viewport drawn");
    let projector = Projector::new(&harness.state().camera(), rect);
    // The proxy nearest the eye whose centre projects into the viewport: the ray through
    // its centre cannot meet another proxy first unless that one is nearer still.
    let eye = harness.state().camera().eye;
    let proxies = harness.state().pose().proxies.clone();
    let (target, pos) = proxies
        .iter()
        .enumerate()
        .filter_map(|(i, p)| {
            projector.project(p.center).filter(|q| rect.shrink(4.0).contains(*q)).map(|q| (i, q))
        })
        .min_by(|a, b| (proxies[a.0].center - eye).length().total_cmp(&(proxies[b.0].center - eye).length()))
        .expect("a proxy in view");
    click_at(&mut harness, pos);
    let selected = harness.state().selected_proxy().expect("the click picks a proxy");
    let (origin, dir) = projector.ray(pos);
    let hit = &proxies[selected];
    assert!(ray_sphere(origin, dir, hit.center, hit.radius).is_some(), "picked a proxy under the cursor");
    assert!(
        (hit.center - eye).length() - hit.radius <= (proxies[target].center - eye).length(),
        "the picked proxy is the nearest one on the ray"
    );

    // "sphere 0" is the scene's sphere: its radius is exact in world units.
    harness.get_by_label("sphere 0").click();
    harness.run_steps(2);
    assert_eq!(harness.state().selected_proxy(), Some(0));
    harness.get_by_label("sphere 0 radius").set_value_accesskit(0.3);
    harness.run_steps(2);
    assert_eq!(harness.state().pose().proxies[0].radius, 0.3);
    assert!(harness.state().errors().problems().is_empty(), "{:?}", harness.state().errors().problems());
}
