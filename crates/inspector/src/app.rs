//! [`InspectorApp`]: the inspector's frame. It lays out the panels and passes each the
//! state it draws (the scene in `scene_panel`, the renderers in `frame`, the read-backs in
//! `readback`, the glyph in `glyph`, exports in `export`), then carries out what they ask.

use std::path::PathBuf;
#[cfg(not(target_arch = "wasm32"))]
use std::sync::{Arc, Mutex};

use eframe::egui_wgpu::RenderState;
use proxygi_passes::renderer::RenderSettings;
use proxygi_passes::Capture;
use proxygi_scene::{Scene, ScenePose};
use web_time::Instant;

use super::buffer_browser::{browser_ui, HoverReadout};
use super::errors::ErrorLog;
#[cfg(not(target_arch = "wasm32"))]
use super::export::ExportPanel;
#[cfg(not(target_arch = "wasm32"))]
use super::file_browser::FileBrowser as FileChooser;
#[cfg(target_arch = "wasm32")]
use super::file_picker::FilePicker as FileChooser;
use super::files::FileKind;
use super::frame::{FrameRequest, Frames};
use super::glyph::GlyphPanel;
use super::navigation::navigate;
use super::orbit::OrbitCamera;
use super::overlay::{pick_sphere, Projector};
use super::parameters::parameters_ui;
use super::preview::{preview_settings, Preview, RESOLUTION_DIVISOR, SETTLE_SECONDS};
use super::readback::Readouts;
use super::scene_panel::{scene_ui, SceneState, StartupScene};
#[cfg(not(target_arch = "wasm32"))]
use super::screenshot::AutomatedRun;
use super::settings::{CompareMode, InspectorSettings, SceneSource, MAX_RECEIVER_SCALE};
use super::timings::TimingHistory;
use super::viewport::{paint_image, paint_overlays, split_ui, OverlayRequest};
#[cfg(not(target_arch = "wasm32"))]
use super::InspectorOptions;

/// Seconds the spheres of influence stay drawn after their `eta` changed.
const INFLUENCE_FLASH_SECONDS: f64 = 1.5;

/// The inspector.
pub struct InspectorApp {
    gpu: RenderState,
    adapter: String,
    settings: InspectorSettings,
    shown: SceneState,
    orbit: OrbitCamera,
    frames: Frames,
    readouts: Readouts,
    glyph: GlyphPanel,
    /// File exports (native: the browser has no file system).
    #[cfg(not(target_arch = "wasm32"))]
    export: ExportPanel,
    files: FileChooser,
    errors: ErrorLog,
    timings: TimingHistory,
    selected_proxy: Option<usize>,
    shadow_flash_until: f64,
    indirect_flash_until: f64,
    /// When the latest frame's first pass began (egui may run a frame's UI twice).
    last_frame: Option<Instant>,
    /// Whether a pass of the latest frame rendered (`--frame-report`).
    #[cfg(not(target_arch = "wasm32"))]
    frame_rendered: bool,
    /// Whether the viewport previews while the user drags.
    preview: Preview,
    /// The trial that chose the accumulation at startup, if one ran.
    #[cfg(not(target_arch = "wasm32"))]
    accumulation_trial: Option<proxygi_passes::accumulation_trial::AccumulationTrial>,
    #[cfg(not(target_arch = "wasm32"))]
    automated: Option<AutomatedRun>,
    /// Where the viewport was drawn last frame, points.
    viewport_rect: Option<egui::Rect>,
}

impl InspectorApp {
    /// Builds the inspector on egui's wgpu device; settings come from `storage` (none for
    /// automated runs), the scene from `startup` or the settings; the automated run's
    /// result goes to `outcome`.
    ///
    /// # Errors
    /// When the renderer cannot be built on this device.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn new(
        gpu: RenderState,
        storage: Option<&dyn eframe::Storage>,
        options: &InspectorOptions,
        startup: StartupScene,
        outcome: Arc<Mutex<Option<anyhow::Result<()>>>>,
    ) -> anyhow::Result<Self> {
        let fresh = storage.is_none_or(|s| s.get_string(super::settings::STORAGE_KEY).is_none());
        let mut app = Self::build(gpu, storage, startup)?;
        app.automated = AutomatedRun::new(options, outcome);
        if options.choose_accumulation && fresh {
            app.choose_accumulation();
        }
        Ok(app)
    }

    /// Sets the accumulation to the faster one on this device (a trial, cached per adapter).
    #[cfg(not(target_arch = "wasm32"))]
    fn choose_accumulation(&mut self) {
        use proxygi_passes::accumulation_trial::{
            adapter_key, cached, default_cache_path, faster_accumulation,
        };
        let key = adapter_key(&self.gpu.adapter.get_info());
        let cache = default_cache_path();
        if cache.as_deref().and_then(|path| cached(path, &key)).is_none() {
            let place = cache
                .as_ref()
                .map_or("not cached: no HOME".to_owned(), |p| format!("cached in {}", p.display()));
            eprintln!(
                "proxygi: timing raster against tiled accumulation on {key} (once per device, {place})"
            );
        }
        match faster_accumulation(&self.gpu.device, &self.gpu.queue, &key, cache.as_deref()) {
            Ok(trial) => {
                self.settings.render.accumulation = trial.chosen;
                self.accumulation_trial = Some(trial);
            }
            Err(e) => self.errors.report("Choosing the accumulation for this device", None, &e),
        }
    }

    /// Builds the inspector in a browser (crates/web): the scene the settings in `storage`
    /// name, else the default scene.
    ///
    /// # Errors
    /// When the renderer cannot be built on this device.
    #[cfg(target_arch = "wasm32")]
    pub fn in_browser(gpu: RenderState, storage: Option<&dyn eframe::Storage>) -> anyhow::Result<Self> {
        Self::build(gpu, storage, None)
    }

    fn build(
        gpu: RenderState,
        storage: Option<&dyn eframe::Storage>,
        startup: StartupScene,
    ) -> anyhow::Result<Self> {
        proxygi_passes::gpu::install_error_handler(&gpu.device);
        let mut errors = ErrorLog::default();
        let mut settings = InspectorSettings::load(storage);
        let shown = SceneState::restore(startup, &mut settings, &mut errors);
        let frames = Frames::new(&gpu.device, &gpu.queue, &shown.scene, &settings.render_settings(640, 480))?;
        Ok(Self {
            adapter: proxygi_passes::gpu::describe(&gpu.adapter.get_info()),
            orbit: settings.camera.unwrap_or_else(|| OrbitCamera::from_camera(&shown.scene.camera)),
            gpu,
            settings,
            shown,
            frames,
            readouts: Readouts::default(),
            glyph: GlyphPanel::default(),
            #[cfg(not(target_arch = "wasm32"))]
            export: ExportPanel::default(),
            files: FileChooser::default(),
            errors,
            timings: TimingHistory::default(),
            selected_proxy: None,
            shadow_flash_until: 0.0,
            indirect_flash_until: 0.0,
            last_frame: None,
            #[cfg(not(target_arch = "wasm32"))]
            frame_rendered: false,
            preview: Preview::default(),
            #[cfg(not(target_arch = "wasm32"))]
            accumulation_trial: None,
            #[cfg(not(target_arch = "wasm32"))]
            automated: None,
            viewport_rect: None,
        })
    }

    /// The settings the panels edit.
    #[must_use]
    pub fn settings(&self) -> &InspectorSettings {
        &self.settings
    }

    /// The main renderer's current settings (what the last frame rendered with).
    #[must_use]
    pub fn render_settings(&self) -> &RenderSettings {
        self.frames.renderer().settings()
    }

    /// The comparison renderer's settings, while the split screen is on.
    #[must_use]
    pub fn compare_render_settings(&self) -> Option<&RenderSettings> {
        self.frames.compare().map(proxygi_passes::Renderer::settings)
    }

    /// The pose of the frame shown (palettes and world-space proxies).
    #[must_use]
    pub fn pose(&self) -> &ScenePose {
        &self.shown.pose
    }

    /// The viewport camera.
    #[must_use]
    pub fn camera(&self) -> proxygi_scene::Camera {
        self.orbit.camera()
    }

    /// The proxy selected in the list or the viewport.
    #[must_use]
    pub fn selected_proxy(&self) -> Option<usize> {
        self.selected_proxy
    }

    /// Where the viewport was drawn in the last frame, points.
    #[must_use]
    pub fn viewport_rect(&self) -> Option<egui::Rect> {
        self.viewport_rect
    }

    /// The SH vector read at the picked pixel (the glyph's `O_p`) and its texel.
    #[must_use]
    pub fn picked_sh(&self) -> Option<([f32; 16], (u32, u32))> {
        self.glyph.values()
    }

    /// The hovered texel's values, as last read back.
    #[must_use]
    pub fn hover_readout(&self) -> Option<&HoverReadout> {
        self.readouts.hover()
    }

    /// Problems shown in the error banner.
    #[must_use]
    pub fn errors(&self) -> &ErrorLog {
        &self.errors
    }

    /// The main renderer (the viewport's left half).
    #[must_use]
    pub fn renderer(&self) -> &proxygi_passes::Renderer {
        self.frames.renderer()
    }

    /// The scene shown.
    #[must_use]
    pub fn scene(&self) -> &Scene {
        &self.shown.scene
    }

    /// The environment file lighting the scene instead of its own lighting.
    #[must_use]
    pub fn environment_file(&self) -> Option<&std::path::Path> {
        self.shown.environment_file.as_deref()
    }

    /// Draws one frame of the whole inspector into `ui`.
    pub fn frame_ui(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        let now = ctx.input(|i| i.time);
        // A frame is timed from its first pass to the next frame's first.
        let first_pass = ctx.current_pass_index() == 0;
        let wall = Instant::now();
        let frame_ms =
            first_pass.then(|| self.last_frame.map(|t| wall.duration_since(t).as_secs_f64() * 1e3));
        // Whether the frame that just ended rendered, for `--frame-report` (a later pass of
        // the same frame keeps the flag for the frame's end).
        #[cfg(not(target_arch = "wasm32"))]
        let previous_rendered = first_pass && std::mem::take(&mut self.frame_rendered);
        if first_pass {
            self.last_frame = Some(wall);
        }
        self.poll_readbacks(&ctx);
        self.handle_files(&ctx);

        if self.settings.playing {
            let dt = ctx.input(|i| i.stable_dt).min(0.1);
            self.shown.clock.advance(dt, self.settings.speed);
        }
        self.shown.update_pose();

        egui::Panel::top("inspector_top").show(ui, |ui| self.top_ui(ui));
        egui::Panel::left("inspector_controls").resizable(true).default_size(340.0).show(ui, |ui| {
            egui::ScrollArea::vertical().id_salt("controls_scroll").show(ui, |ui| self.controls_ui(ui, now));
        });
        egui::Panel::right("inspector_inspect").resizable(true).default_size(350.0).show(ui, |ui| {
            egui::ScrollArea::vertical().id_salt("inspect_scroll").show(ui, |ui| self.inspect_ui(ui));
        });
        egui::CentralPanel::default().show(ui, |ui| self.viewport_ui(ui, now));

        let mut passes = self.frames.renderer().timings();
        passes.extend_from_slice(self.frames.visualize_timings());
        if let Some(ms) = frame_ms.flatten() {
            self.timings.push(now, ms, &passes);
        }
        #[cfg(not(target_arch = "wasm32"))]
        self.report_frame(frame_ms.flatten().filter(|_| previous_rendered), &passes);
        #[cfg(not(target_arch = "wasm32"))]
        self.export.poll(&mut self.errors);
        #[cfg(not(target_arch = "wasm32"))]
        if let Some(run) = &mut self.automated {
            run.step(&ctx);
        }
        // Keep drawing while something moves or a read-back is on its way; otherwise egui
        // repaints on input.
        let busy = self.readouts.busy() || self.glyph.busy() || self.exporting() || self.is_automated();
        let flashing = now < self.shadow_flash_until.max(self.indirect_flash_until);
        if self.settings.playing || self.settings.view.auto_range || busy || flashing {
            ctx.request_repaint();
        }
        // The full frame once the input has stopped.
        if let Some(seconds) = self.preview.settles_in(now) {
            ctx.request_repaint_after(std::time::Duration::from_secs_f64(seconds));
        }
    }

    fn top_ui(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            ui.strong("proxygi");
            ui.label(format!("scene: {}", self.shown.scene.name));
            ui.separator();
            ui.label(format!("{} proxies", self.shown.pose.proxies.len()));
            if let Some(ms) = self.timings.mean_frame_ms() {
                ui.separator();
                ui.label(format!("{:.1} fps", 1000.0 / ms.max(1e-6)));
            }
            ui.separator();
            ui.weak("LMB orbit · MMB/shift pan · wheel zoom · WASDQE fly · arrows orbit · F frame · R reset · click: pick");
        });
        self.errors.banner_ui(ui);
    }

    fn controls_ui(&mut self, ui: &mut egui::Ui, now: f64) {
        egui::CollapsingHeader::new("Scene").default_open(true).show(ui, |ui| {
            let actions = scene_ui(ui, &mut self.shown, &mut self.settings, &mut self.selected_proxy);
            if let Some(name) = actions.builtin {
                match Scene::builtin(&name) {
                    Some(scene) => self.set_scene(scene, SceneSource::Builtin(name)),
                    None => self.errors.report_message(
                        "Opening a built-in scene",
                        None,
                        format!("no built-in scene {name:?}"),
                    ),
                }
            }
            if let Some(kind) = actions.browse {
                self.files.open(kind);
            }
            if actions.scene_lighting {
                self.set_environment(None);
            }
            if let Some((index, radius)) = actions.set_radius {
                self.set_proxy_radius(index, radius);
            }
        });
        egui::CollapsingHeader::new("Parameters").default_open(true).show(ui, |ui| {
            let changes = parameters_ui(ui, &mut self.settings);
            if changes.eta_shadow {
                self.shadow_flash_until = now + INFLUENCE_FLASH_SECONDS;
            }
            if changes.eta_indirect {
                self.indirect_flash_until = now + INFLUENCE_FLASH_SECONDS;
            }
        });
        egui::CollapsingHeader::new("Compare").default_open(false).show(ui, |ui| {
            ui.checkbox(&mut self.settings.compare, "split screen");
            egui::ComboBox::from_label("modes").selected_text(self.settings.compare_mode.label()).show_ui(
                ui,
                |ui| {
                    for mode in CompareMode::ALL {
                        ui.selectable_value(&mut self.settings.compare_mode, mode, mode.label());
                    }
                },
            );
            ui.add(egui::Slider::new(&mut self.settings.divider, 0.0..=1.0).text("divider"));
        });
        #[cfg(not(target_arch = "wasm32"))]
        if let Some(trial) = &self.accumulation_trial {
            ui.small(format!("Accumulation chosen for this device at startup: {}", trial.reason()));
        }
        ui.checkbox(&mut self.settings.preview, "preview while dragging").on_hover_text(format!(
            "While a slider, the camera or the time moves, render at 1/{RESOLUTION_DIVISOR} of the viewport's resolution per axis; the full frame follows {SETTLE_SECONDS} s after the input stops."
        ));
        #[cfg(not(target_arch = "wasm32"))]
        egui::CollapsingHeader::new("Export").default_open(false).show(ui, |ui| {
            self.export.ui(ui);
        });
    }

    fn inspect_ui(&mut self, ui: &mut egui::Ui) {
        egui::CollapsingHeader::new("Buffers").default_open(true).show(ui, |ui| {
            let catalog = self.frames.catalog(false);
            let actions = browser_ui(ui, catalog, &mut self.settings.view, self.readouts.hover());
            if actions.selection_changed {
                self.readouts.clear_hover();
            }
            if actions.fit_range {
                self.readouts.fit_once();
            }
        });
        egui::CollapsingHeader::new("SH glyph")
            .default_open(true)
            .show(ui, |ui| self.glyph.ui(ui, self.frames.catalog(false)));
        egui::CollapsingHeader::new("Timings").default_open(true).show(ui, |ui| {
            self.timings.ui(ui, &self.adapter);
        });
    }

    fn viewport_ui(&mut self, ui: &mut egui::Ui, now: f64) {
        let rect = ui.available_rect_before_wrap();
        self.viewport_rect = Some(rect);
        let response = ui.allocate_rect(rect, egui::Sense::click_and_drag());
        let ppp = ui.ctx().pixels_per_point();
        let width = ((rect.width() * ppp).round() as u32).max(1);
        let height = ((rect.height() * ppp).round() as u32).max(1);

        let nav = navigate(ui, &response, &mut self.orbit);
        // Dragging anything (a slider, the camera, the time, a panel's edge) or moving the
        // camera by keys or wheel previews.
        let moving = nav.moved || ui.ctx().dragged_id().is_some();
        let preview = self.settings.preview && self.preview.update(now, moving);
        if nav.frame_scene {
            let (lo, hi) = self.shown.scene.bounds();
            self.orbit.frame_bounds(lo, hi);
        }
        if nav.reset_view {
            self.orbit = OrbitCamera::from_camera(&self.shown.scene.camera);
            self.settings.camera = None;
        } else if nav.moved || nav.frame_scene {
            self.settings.camera = Some(self.orbit);
        }

        let camera = self.orbit.camera();
        let request = FrameRequest {
            settings: &self.settings,
            scene: &self.shown.scene,
            pose: &self.shown.pose,
            time: self.shown.clock.time,
            camera,
            width,
            height,
            // No read-out while the preview moves.
            capture: self.capture(response.hover_pos().is_some() && !preview),
            preview,
        };
        let ids = self.frames.show(&self.gpu, &request, &mut self.errors);
        #[cfg(not(target_arch = "wasm32"))]
        {
            self.frame_rendered |= self.frames.rendered();
        }
        #[cfg(not(target_arch = "wasm32"))]
        self.export.save_exr(&self.gpu.device, &self.gpu.queue, self.frames.renderer(), &mut self.errors);
        let painter = ui.painter_at(rect);
        // The opaque image covers the viewport; black only without one (on a CPU
        // rasterizer every covered pixel of the UI pass costs, about 12 ms for this fill).
        match ids {
            Some((main, Some(right))) => {
                let labels =
                    self.settings.compare_mode.label().split_once(" | ").unwrap_or(("left", "right"));
                self.settings.divider = split_ui(ui, rect, main, right, self.settings.divider, labels);
            }
            Some((main, None)) => paint_image(&painter, rect, main),
            None => {
                painter.rect_filled(rect, 0.0, egui::Color32::BLACK);
            }
        }

        let projector = Projector::new(&camera, rect);
        let request = OverlayRequest {
            proxies: self.settings.overlay.proxies,
            shadow_eta: (self.settings.overlay.shadow_influence || now < self.shadow_flash_until)
                .then_some(self.settings.render.params.eta_shadow),
            indirect_eta: (self.settings.overlay.indirect_influence || now < self.indirect_flash_until)
                .then_some(self.settings.render.params.eta_indirect),
            selected: self.selected_proxy,
        };
        paint_overlays(&painter, &projector, &self.shown.pose.proxies, &request);
        if preview {
            let p = preview_settings(&self.settings.render_settings(width, height), MAX_RECEIVER_SCALE);
            painter.text(
                rect.left_top() + egui::vec2(8.0, 8.0),
                egui::Align2::LEFT_TOP,
                format!(
                    "preview {}x{}, receiver ratio 1/{}: the full frame follows when the input stops",
                    p.width, p.height, p.receiver_scale
                ),
                egui::FontId::proportional(13.0),
                egui::Color32::from_rgb(255, 210, 90),
            );
        }
        self.glyph.paint_crosshair(&painter, rect);

        // The read-out reads the display layers, which a preview does not write.
        if let Some(pos) = response.hover_pos().filter(|_| !preview) {
            let uv = (pos - rect.min) / rect.size();
            let right =
                self.settings.compare && self.frames.compare().is_some() && uv.x > self.settings.divider;
            let gpu = &self.gpu;
            let catalog = self.frames.catalog(right);
            self.readouts.request_hover(&gpu.device, &gpu.queue, catalog, &self.settings.view, uv);
            if let Some(h) = self.readouts.hover() {
                painter.text(
                    rect.left_bottom() + egui::vec2(8.0, -8.0),
                    egui::Align2::LEFT_BOTTOM,
                    h.line(),
                    egui::FontId::monospace(12.0),
                    egui::Color32::WHITE,
                );
            }
        }
        if response.clicked() {
            if let Some(pos) = response.interact_pointer_pos() {
                let (origin, dir) = projector.ray(pos);
                let spheres = self.shown.pose.proxies.iter().map(|p| (p.center, p.radius));
                self.selected_proxy = pick_sphere(origin, dir, spheres);
                self.glyph.pick((pos - rect.min) / rect.size());
            }
        }
        self.glyph.request(&self.gpu.device, &self.gpu.queue, self.frames.catalog(false));
    }

    /// What the frames must write besides the final image: every intermediate while one is
    /// shown or the glyph reads `O_p` at a picked pixel; the display layers while an EXR
    /// waits to be written or the pointer's read-out (`hovering`) reads the final image's
    /// linear beauty; nothing otherwise.
    fn capture(&self, hovering: bool) -> Capture {
        let intermediate = self
            .settings
            .view
            .buffer
            .as_deref()
            .is_some_and(|name| name != proxygi_passes::buffers::FINAL.name());
        if intermediate || self.glyph.picked() {
            Capture::All
        } else if hovering || self.export_wants_capture() {
            Capture::Layers
        } else {
            Capture::Off
        }
    }

    /// `--frame-report`: records the previous frame's interval when it rendered
    /// (`frame_ms`), and draws this frame again headless when it rendered, keeping that
    /// time out of the next interval.
    #[cfg(not(target_arch = "wasm32"))]
    fn report_frame(&mut self, frame_ms: Option<f64>, passes: &[(String, f64)]) {
        let Some(report) = self.automated.as_mut().and_then(AutomatedRun::report_mut) else { return };
        if let Some(ms) = frame_ms {
            report.record_frame(ms, passes);
        }
        if !self.frames.rendered() {
            return;
        }
        let gpu = (&self.gpu.device, &self.gpu.queue);
        let view = (&self.shown.pose, &self.orbit.camera());
        match report.headless_frame(gpu, self.frames.renderer_mut(), view) {
            Ok(spent) => {
                if let Some(t) = &mut self.last_frame {
                    *t += std::time::Duration::from_secs_f64(spent / 1e3);
                }
            }
            Err(e) => self.errors.report("--frame-report", None, &*e),
        }
    }

    /// Whether this is an automated run (`--screenshot`, `--quit-after-frames`).
    #[cfg(not(target_arch = "wasm32"))]
    fn is_automated(&self) -> bool {
        self.automated.is_some()
    }

    /// Whether a screenshot is on its way.
    #[cfg(not(target_arch = "wasm32"))]
    fn exporting(&self) -> bool {
        self.export.busy()
    }

    /// Whether an EXR waits for a captured frame.
    #[cfg(not(target_arch = "wasm32"))]
    fn export_wants_capture(&self) -> bool {
        self.export.wants_capture()
    }

    /// The browser has no automated runs.
    #[cfg(target_arch = "wasm32")]
    fn is_automated(&self) -> bool {
        false
    }

    /// The browser has no exports.
    #[cfg(target_arch = "wasm32")]
    fn exporting(&self) -> bool {
        false
    }

    /// The browser has no exports.
    #[cfg(target_arch = "wasm32")]
    fn export_wants_capture(&self) -> bool {
        false
    }

    fn poll_readbacks(&mut self, ctx: &egui::Context) {
        let gpu = &self.gpu;
        let catalog = self.frames.catalog(false);
        self.readouts.poll(&gpu.device, &gpu.queue, catalog, &mut self.settings.view, &mut self.errors);
        self.glyph.poll(ctx, &gpu.device, self.frames.renderer().lighting().sh());
    }

    fn handle_files(&mut self, ctx: &egui::Context) {
        for (kind, path) in self.files.chosen(ctx, &mut self.errors) {
            self.open_file(kind, path);
        }
    }

    fn open_file(&mut self, kind: FileKind, path: PathBuf) {
        match kind {
            FileKind::Scene => match Scene::load(&path) {
                Ok(scene) => self.set_scene(scene, SceneSource::File(path)),
                Err(e) => self.errors.report("Opening scene", Some(path), &e),
            },
            FileKind::Environment => self.set_environment(Some(path)),
        }
    }

    fn set_scene(&mut self, scene: Scene, source: SceneSource) {
        if let Err(e) = self.frames.set_scene(&self.gpu.device, &self.gpu.queue, &scene) {
            self.errors.report("Uploading the scene", None, &e);
            return;
        }
        self.orbit = OrbitCamera::from_camera(&scene.camera);
        self.shown = SceneState::new(scene);
        self.settings.environment = None;
        self.settings.camera = None;
        self.settings.scene = source;
        self.selected_proxy = None;
        self.glyph.clear();
    }

    /// Switches to the environment file `path`, or back to the scene's own lighting.
    fn set_environment(&mut self, path: Option<PathBuf>) {
        let env = match self.shown.environment(path.as_deref()) {
            Ok(env) => env,
            Err(e) => {
                self.errors.report("Opening the environment", path, &e);
                return;
            }
        };
        let previous = std::mem::replace(&mut self.shown.scene.environment, env);
        if let Err(e) = self.frames.set_scene(&self.gpu.device, &self.gpu.queue, &self.shown.scene) {
            self.shown.scene.environment = previous;
            self.errors.report("Uploading the environment", path, &e);
            return;
        }
        self.settings.environment.clone_from(&path);
        self.shown.environment_file = path;
    }

    fn set_proxy_radius(&mut self, index: usize, radius: f32) {
        if let Err(e) = self.shown.scene.set_proxy_radius(index, radius) {
            self.errors.report("Changing the proxy radius", None, &e);
            return;
        }
        self.frames.invalidate();
        // A scene sphere is geometry too: re-upload it.
        if self.shown.is_scene_sphere(index) {
            if let Err(e) = self.frames.set_scene(&self.gpu.device, &self.gpu.queue, &self.shown.scene) {
                self.errors.report("Uploading the scene", None, &e);
            }
        }
    }
}

impl eframe::App for InspectorApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.frame_ui(ui);
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        if !self.is_automated() {
            self.settings.save(storage);
        }
    }
}
