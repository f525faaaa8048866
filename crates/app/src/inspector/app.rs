//! [`InspectorApp`]: the inspector's state and its frame: panels, viewport, rendering
//! through one or two [`Renderer`]s on egui's device, read-backs and exports.

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::Instant;

use eframe::egui_wgpu::RenderState;
use glam::{DMat3, Vec3};
use proxygi_core::rotation::ShRotation;
use proxygi_passes::renderer::{RenderSettings, Renderer};
use proxygi_scene::{load_environment, Environment, Scene, SceneError, ScenePose};

use super::buffer_browser::{browser_ui, BufferCatalog, CatalogEntry, EntryKind, HoverReadout};
use super::errors::ErrorLog;
use super::files::{dropped_files, FileBrowser, FileKind};
use super::glyph::{Glyph, GLYPH_HEIGHT, GLYPH_WIDTH};
use super::navigation::navigate;
use super::orbit::OrbitCamera;
use super::overlay::{pick_sphere, Projector};
use super::parameters::parameters_ui;
use super::readback::{RangeFit, TexelProbe, TexelSource};
use super::scene_panel::{scene_ui, Clock};
use super::screenshot::{AutomatedRun, PendingScreenshot, ScreenshotStatus};
use super::settings::{InspectorSettings, SceneSource};
use super::timings::TimingHistory;
use super::viewport::{paint_image, paint_overlays, split_ui, OverlayRequest};
use super::visualize::{Channels, DisplayTarget, VisualizeParams, Visualizer};
use super::InspectorOptions;

/// Seconds the spheres of influence stay drawn after their `eta` changed.
const INFLUENCE_FLASH_SECONDS: f64 = 1.5;
/// The buffer the hover read-out uses while the viewport shows the final image (its
/// linear radiance, rather than the tone-mapped bytes).
const FINAL_READOUT_BUFFER: &str = "composite.beauty";
/// The renderer's final image in its buffer list.
const FINAL_BUFFER: &str = "composite.final";

/// Name fragment of the SH group the glyph shows by default (the exponentiated `O_p`).
const OCCLUSION_GROUP_HINT: &str = "occlusion";

/// What a rendered frame depends on: when it is unchanged the last frame is shown again.
#[derive(Clone, Debug, PartialEq)]
struct FrameKey {
    time: f32,
    camera: proxygi_scene::Camera,
    left: RenderSettings,
    right: Option<RenderSettings>,
    /// Bumped whenever the scene's geometry, proxies or lighting change.
    scene: u64,
    /// Whether the frame writes its intermediate images (`Renderer::set_capture`).
    capture: bool,
}

/// A display image registered with egui's renderer.
struct Shown {
    target: DisplayTarget,
    id: Option<egui::TextureId>,
}

impl Shown {
    fn new(device: &wgpu::Device, label: &'static str) -> Self {
        Self { target: DisplayTarget::new(device, label), id: None }
    }

    /// Registers the target with egui (first time) or points the registration at a
    /// re-created texture.
    fn sync(&mut self, gpu: &RenderState, recreated: bool) -> egui::TextureId {
        let mut renderer = gpu.renderer.write();
        match self.id {
            Some(id) if !recreated => id,
            Some(id) => {
                renderer.update_egui_texture_from_wgpu_texture(
                    &gpu.device,
                    self.target.view(),
                    wgpu::FilterMode::Nearest,
                    id,
                );
                id
            }
            None => {
                let id = renderer.register_native_texture(
                    &gpu.device,
                    self.target.view(),
                    wgpu::FilterMode::Nearest,
                );
                self.id = Some(id);
                id
            }
        }
    }
}

/// The SH glyph panel's state.
#[derive(Default)]
struct GlyphPanel {
    /// SH group shown.
    group: Option<String>,
    /// Picked point, as viewport uv.
    uv: Option<egui::Vec2>,
    probe: TexelProbe,
    /// Coefficients at the picked texel, and the texel.
    values: Option<([f32; 16], (u32, u32))>,
    textures: Option<[egui::TextureHandle; 3]>,
    /// Range of `O_p` and max of `L` over the glyph grid.
    numbers: Option<((f32, f32), f32)>,
    error: Option<String>,
}

/// The export panel's state.
struct ExportPanel {
    png_path: String,
    exr_path: String,
    pending: Option<PendingScreenshot>,
    status: Option<String>,
}

/// Where the startup scene comes from: the command line's `--scene`, loaded before the
/// window opens.
pub type StartupScene = Option<(PathBuf, Result<Scene, SceneError>)>;

/// Loads the scene the options name. An automated run fails here on a bad file (so the
/// command exits non-zero); an interactive run shows the error in the window.
///
/// # Errors
/// The loader's error, for automated runs only.
pub fn startup_scene(options: &InspectorOptions) -> anyhow::Result<StartupScene> {
    let Some(path) = &options.scene else { return Ok(None) };
    let loaded = Scene::load(path);
    if options.is_automated() {
        if let Err(e) = loaded {
            return Err(e.into());
        }
    }
    Ok(Some((path.clone(), loaded)))
}

/// The inspector.
pub struct InspectorApp {
    gpu: RenderState,
    adapter: String,
    settings: InspectorSettings,
    scene: Scene,
    /// The scene's own lighting, restored by "Scene lighting".
    scene_environment: Environment,
    environment_file: Option<PathBuf>,
    labels: Vec<String>,
    clock: Clock,
    orbit: OrbitCamera,
    pose: ScenePose,
    renderer: Renderer,
    compare: Option<Renderer>,
    visualizer: Visualizer,
    main_view: Shown,
    compare_view: Shown,
    catalog: BufferCatalog,
    compare_catalog: BufferCatalog,
    hover_probe: TexelProbe,
    hover: Option<HoverReadout>,
    range_fit: RangeFit,
    fit_once: bool,
    glyph: GlyphPanel,
    selected_proxy: Option<usize>,
    shadow_flash_until: f64,
    indirect_flash_until: f64,
    timings: TimingHistory,
    last_frame: Option<Instant>,
    errors: ErrorLog,
    last_render_error: Option<String>,
    files: FileBrowser,
    export: ExportPanel,
    automated: Option<AutomatedRun>,
    /// Where the viewport was drawn last frame, points.
    viewport_rect: Option<egui::Rect>,
    /// Counts scene, lighting and proxy edits (part of [`FrameKey`]).
    scene_generation: u64,
    last_frame_key: Option<FrameKey>,
    /// The last visualize error, so it is reported once.
    last_visualize_error: Option<String>,
}

/// The scene a persisted source names, if it can still be loaded.
fn load_source(source: &SceneSource) -> Result<Scene, SceneError> {
    match source {
        SceneSource::Default => Ok(Scene::default_scene()),
        SceneSource::Builtin(name) => Ok(Scene::builtin(name).unwrap_or_else(Scene::default_scene)),
        SceneSource::File(path) => Scene::load(path),
    }
}

impl InspectorApp {
    /// Builds the inspector on egui's wgpu device; settings come from `storage` (none for
    /// automated runs), the scene from `startup` or the settings; the automated run's
    /// result goes to `outcome`.
    ///
    /// # Errors
    /// When the renderer cannot be built on this device.
    pub fn new(
        gpu: RenderState,
        storage: Option<&dyn eframe::Storage>,
        options: &InspectorOptions,
        startup: StartupScene,
        outcome: Arc<Mutex<Option<anyhow::Result<()>>>>,
    ) -> anyhow::Result<Self> {
        proxygi_passes::gpu::install_error_handler(&gpu.device);
        let mut errors = ErrorLog::default();
        let mut settings = InspectorSettings::load(storage);
        let scene = match startup {
            Some((path, Ok(scene))) => {
                settings.scene = SceneSource::File(path);
                settings.camera = None;
                scene
            }
            Some((path, Err(e))) => {
                errors.report("Opening scene", Some(path), &e);
                settings.scene = SceneSource::Default;
                settings.camera = None;
                Scene::default_scene()
            }
            None => load_source(&settings.scene).unwrap_or_else(|e| {
                errors.report("Reopening the last scene", Some(e.path().to_owned()), &e);
                settings.scene = SceneSource::Default;
                settings.camera = None;
                Scene::default_scene()
            }),
        };
        let mut environment_file = None;
        let scene_environment = scene.environment.clone();
        let mut scene = scene;
        if let Some(path) = settings.environment.clone() {
            match load_environment(&path, 1.0, 0.0) {
                Ok(env) => {
                    scene.set_environment(env);
                    environment_file = Some(path);
                }
                Err(e) => {
                    errors.report("Reopening the environment", Some(path), &e);
                    settings.environment = None;
                }
            }
        }
        let initial = settings.render_settings(640, 480);
        let renderer = Renderer::new(&gpu.device, &gpu.queue, &scene, &initial)?;
        let orbit = settings.camera.unwrap_or_else(|| OrbitCamera::from_camera(&scene.camera));
        let clock = Clock { time: scene.time, duration: scene.animation_duration() };
        let pose = scene.pose_at(clock.time);
        let glyph = GlyphPanel::default();
        Ok(Self {
            adapter: proxygi_passes::gpu::describe(&gpu.adapter.get_info()),
            visualizer: Visualizer::new(&gpu.device),
            main_view: Shown::new(&gpu.device, "inspector::main_view"),
            compare_view: Shown::new(&gpu.device, "inspector::compare_view"),
            catalog: BufferCatalog::new(renderer.buffers()),
            compare_catalog: BufferCatalog::default(),
            labels: scene.proxy_labels(),
            gpu,
            settings,
            scene_environment,
            environment_file,
            clock,
            orbit,
            pose,
            scene,
            renderer,
            compare: None,
            hover_probe: TexelProbe::default(),
            hover: None,
            range_fit: RangeFit::default(),
            fit_once: false,
            glyph,
            selected_proxy: None,
            shadow_flash_until: 0.0,
            indirect_flash_until: 0.0,
            timings: TimingHistory::default(),
            last_frame: None,
            errors,
            last_render_error: None,
            files: FileBrowser::default(),
            export: ExportPanel {
                png_path: "proxygi-screenshot.png".into(),
                exr_path: "proxygi-frame.exr".into(),
                pending: None,
                status: None,
            },
            automated: AutomatedRun::new(options, outcome),
            viewport_rect: None,
            scene_generation: 0,
            last_frame_key: None,
            last_visualize_error: None,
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
        self.renderer.settings()
    }

    /// The comparison renderer's settings, while the split screen is on.
    #[must_use]
    pub fn compare_render_settings(&self) -> Option<&RenderSettings> {
        self.compare.as_ref().map(Renderer::settings)
    }

    /// The pose of the frame shown (palettes and world-space proxies).
    #[must_use]
    pub fn pose(&self) -> &ScenePose {
        &self.pose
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
        self.glyph.values
    }

    /// The hovered texel's values, as last read back.
    #[must_use]
    pub fn hover_readout(&self) -> Option<&HoverReadout> {
        self.hover.as_ref()
    }

    /// Problems shown in the error banner.
    #[must_use]
    pub fn errors(&self) -> &ErrorLog {
        &self.errors
    }

    /// The scene shown.
    #[must_use]
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// Draws one frame of the whole inspector into `ui`.
    pub fn frame_ui(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        let now = ctx.input(|i| i.time);
        let wall = Instant::now();
        let frame_ms = self.last_frame.map_or(0.0, |t| wall.duration_since(t).as_secs_f64() * 1e3);
        self.last_frame = Some(wall);
        self.poll_readbacks(&ctx);
        self.handle_files(&ctx);

        if self.settings.playing {
            let dt = ctx.input(|i| i.stable_dt).min(0.1);
            self.clock.advance(dt, self.settings.speed);
        }
        self.pose = self.scene.pose_at(self.clock.time);

        egui::Panel::top("inspector_top").show(ui, |ui| self.top_ui(ui));
        egui::Panel::left("inspector_controls").resizable(true).default_size(340.0).show(ui, |ui| {
            egui::ScrollArea::vertical().id_salt("controls_scroll").show(ui, |ui| self.controls_ui(ui, now));
        });
        egui::Panel::right("inspector_inspect").resizable(true).default_size(350.0).show(ui, |ui| {
            egui::ScrollArea::vertical().id_salt("inspect_scroll").show(ui, |ui| self.inspect_ui(ui));
        });
        egui::CentralPanel::default().show(ui, |ui| self.viewport_ui(ui, now));

        self.timings.push(now, frame_ms, &self.renderer.timings());
        self.poll_export_screenshot();
        if let Some(run) = &mut self.automated {
            run.step(&ctx);
        }
        // Keep drawing while something moves or a read-back is on its way; otherwise egui
        // repaints on input.
        let busy = self.hover_probe.busy()
            || self.glyph.probe.busy()
            || self.range_fit.busy()
            || self.export.pending.is_some()
            || self.automated.is_some();
        let flashing = now < self.shadow_flash_until.max(self.indirect_flash_until);
        if self.settings.playing || self.settings.view.auto_range || busy || flashing {
            ctx.request_repaint();
        }
    }

    fn top_ui(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            ui.strong("proxygi");
            ui.label(format!("scene: {}", self.scene.name));
            ui.separator();
            ui.label(format!("{} proxies", self.pose.proxies.len()));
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
            let actions = scene_ui(
                ui,
                &self.scene,
                self.environment_file.as_deref(),
                &mut self.settings,
                &mut self.clock,
                &self.labels,
                &self.pose.proxies,
                &mut self.selected_proxy,
            );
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
                    for mode in super::settings::CompareMode::ALL {
                        ui.selectable_value(&mut self.settings.compare_mode, mode, mode.label());
                    }
                },
            );
            ui.add(egui::Slider::new(&mut self.settings.divider, 0.0..=1.0).text("divider"));
        });
        egui::CollapsingHeader::new("Export").default_open(false).show(ui, |ui| self.export_ui(ui));
    }

    fn export_ui(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            ui.add(egui::TextEdit::singleline(&mut self.export.png_path).desired_width(200.0));
            if ui.button("Save PNG (window)").clicked() && self.export.pending.is_none() {
                let path = PathBuf::from(self.export.png_path.trim());
                self.export.pending = Some(PendingScreenshot::request(ui.ctx(), path));
            }
        });
        ui.horizontal(|ui| {
            ui.add(egui::TextEdit::singleline(&mut self.export.exr_path).desired_width(200.0));
            if ui.button("Save EXR (all layers)").clicked() {
                let path = PathBuf::from(self.export.exr_path.trim());
                self.save_exr(&path);
            }
        });
        if let Some(status) = &self.export.status {
            ui.weak(status);
        }
    }

    /// Whether frames must write their intermediate images: an intermediate buffer is shown,
    /// or the glyph reads `O_p` at a picked pixel. Otherwise only the final image is drawn.
    fn needs_capture(&self) -> bool {
        self.settings.view.buffer.as_deref().is_some_and(|name| name != FINAL_BUFFER) || self.glyph.uv.is_some()
    }

    fn save_exr(&mut self, path: &Path) {
        let (device, queue) = (&self.gpu.device, &self.gpu.queue);
        if !self.renderer.captured() {
            // The shown frame wrote only the final image: draw it again with its layers.
            self.renderer.set_capture(true);
            let rendered = self.renderer.render(device, queue, &self.pose, &self.orbit.camera());
            self.renderer.set_capture(self.needs_capture());
            if let Err(e) = rendered {
                self.errors.report("Saving the EXR", Some(path.to_owned()), &e);
                return;
            }
        }
        let result = self
            .renderer
            .read_layers(&self.gpu.device, &self.gpu.queue)
            .map_err(anyhow::Error::from)
            .and_then(|layers| layers.write_exr(path).map_err(anyhow::Error::from));
        match result {
            Ok(()) => self.export.status = Some(format!("Saved {}", path.display())),
            Err(e) => self.errors.report("Saving the EXR", Some(path.to_owned()), &*e),
        }
    }

    fn poll_export_screenshot(&mut self) {
        let Some(pending) = &mut self.export.pending else { return };
        match pending.poll() {
            ScreenshotStatus::Waiting => {}
            ScreenshotStatus::Saved(path) => {
                self.export.status = Some(format!("Saved {}", path.display()));
                self.export.pending = None;
            }
            ScreenshotStatus::Failed(e) => {
                self.errors.report("Saving the screenshot", None, &e);
                self.export.pending = None;
            }
            ScreenshotStatus::TimedOut => {
                self.errors.report_message(
                    "Saving the screenshot",
                    None,
                    "no screenshot arrived from the window",
                );
                self.export.pending = None;
            }
        }
    }

    fn inspect_ui(&mut self, ui: &mut egui::Ui) {
        egui::CollapsingHeader::new("Buffers").default_open(true).show(ui, |ui| {
            let actions = browser_ui(ui, &self.catalog, &mut self.settings.view, self.hover.as_ref());
            if actions.selection_changed {
                self.hover = None;
            }
            self.fit_once |= actions.fit_range;
        });
        egui::CollapsingHeader::new("SH glyph").default_open(true).show(ui, |ui| self.glyph_ui(ui));
        egui::CollapsingHeader::new("Timings").default_open(true).show(ui, |ui| {
            self.timings.ui(ui, &self.adapter);
        });
    }

    fn sh_groups(&self) -> Vec<String> {
        self.catalog
            .entries
            .iter()
            .filter(|e| matches!(e.kind, EntryKind::Sh16(_)))
            .map(|e| e.name.clone())
            .collect()
    }

    fn glyph_ui(&mut self, ui: &mut egui::Ui) {
        let groups = self.sh_groups();
        if self.glyph.group.as_ref().is_none_or(|g| !groups.contains(g)) {
            self.glyph.group =
                groups.iter().find(|g| g.contains(OCCLUSION_GROUP_HINT)).or_else(|| groups.first()).cloned();
        }
        egui::ComboBox::from_label("SH vector")
            .selected_text(self.glyph.group.clone().unwrap_or_default())
            .show_ui(ui, |ui| {
                for g in &groups {
                    ui.selectable_value(&mut self.glyph.group, Some(g.clone()), g);
                }
            });
        let Some((_, texel)) = self.glyph.values else {
            ui.weak("Click a pixel in the viewport to see O_p and the lighting there.");
            if let Some(e) = &self.glyph.error {
                ui.colored_label(ui.visuals().error_fg_color, e);
            }
            return;
        };
        ui.label(format!("texel ({}, {}) of the receiver buffer", texel.0, texel.1));
        if let (Some(textures), Some(((lo, hi), lmax))) = (&self.glyph.textures, self.glyph.numbers) {
            let size = egui::vec2(GLYPH_WIDTH as f32 * 2.0, GLYPH_HEIGHT as f32 * 2.0);
            let captions = [
                format!("O_p (viridis over [0, 1]; range {lo:.3} .. {hi:.3})"),
                format!("L (white = {lmax:.3})"),
                "O_p · L: the lighting the pixel sees".to_owned(),
            ];
            for (texture, caption) in textures.iter().zip(captions) {
                ui.label(caption);
                ui.add(egui::Image::new(egui::load::SizedTexture::new(texture.id(), size)));
            }
        }
    }

    fn viewport_ui(&mut self, ui: &mut egui::Ui, now: f64) {
        let rect = ui.available_rect_before_wrap();
        self.viewport_rect = Some(rect);
        let response = ui.allocate_rect(rect, egui::Sense::click_and_drag());
        let ppp = ui.ctx().pixels_per_point();
        let width = ((rect.width() * ppp).round() as u32).max(1);
        let height = ((rect.height() * ppp).round() as u32).max(1);

        let nav = navigate(ui, &response, &mut self.orbit);
        if nav.frame_scene {
            let (lo, hi) = self.scene.bounds();
            self.orbit.frame_bounds(lo, hi);
        }
        if nav.reset_view {
            self.orbit = OrbitCamera::from_camera(&self.scene.camera);
            self.settings.camera = None;
        } else if nav.moved || nav.frame_scene {
            self.settings.camera = Some(self.orbit);
        }

        let ids = self.render(width, height);
        let painter = ui.painter_at(rect);
        painter.rect_filled(rect, 0.0, egui::Color32::BLACK);
        if let Some((main, compare)) = ids {
            match compare {
                Some(right) => {
                    let mode = self.settings.compare_mode;
                    let labels = mode.label().split_once(" | ").unwrap_or(("left", "right"));
                    self.settings.divider = split_ui(ui, rect, main, right, self.settings.divider, labels);
                }
                None => paint_image(&painter, rect, main),
            }
        }

        let camera = self.orbit.camera();
        let projector = Projector::new(&camera, rect);
        let request = OverlayRequest {
            proxies: self.settings.overlay.proxies,
            shadow_eta: (self.settings.overlay.shadow_influence || now < self.shadow_flash_until)
                .then_some(self.settings.shade.eta_shadow),
            indirect_eta: (self.settings.overlay.indirect_influence || now < self.indirect_flash_until)
                .then_some(self.settings.shade.eta_indirect),
            selected: self.selected_proxy,
        };
        paint_overlays(&painter, &projector, &self.pose.proxies, &request);
        if let Some(uv) = self.glyph.uv {
            paint_crosshair(&painter, rect.min + uv * rect.size());
        }

        if let Some(pos) = response.hover_pos() {
            let uv = (pos - rect.min) / rect.size();
            let right = self.settings.compare && self.compare.is_some() && uv.x > self.settings.divider;
            self.request_hover(uv, right);
            if let Some(h) = &self.hover {
                let text = readout_text(h);
                painter.text(
                    rect.left_bottom() + egui::vec2(8.0, -8.0),
                    egui::Align2::LEFT_BOTTOM,
                    text,
                    egui::FontId::monospace(12.0),
                    egui::Color32::WHITE,
                );
            }
        }
        if response.clicked() {
            if let Some(pos) = response.interact_pointer_pos() {
                let (origin, dir) = projector.ray(pos);
                self.selected_proxy =
                    pick_sphere(origin, dir, self.pose.proxies.iter().map(|p| (p.center, p.radius)));
                self.glyph.uv = Some((pos - rect.min) / rect.size());
                self.glyph.values = None;
            }
        }
        self.request_glyph();
    }

    /// Renders the frame (and the comparison) and visualizes what the viewport shows;
    /// returns the egui textures of the main and comparison images.
    fn render(&mut self, width: u32, height: u32) -> Option<(egui::TextureId, Option<egui::TextureId>)> {
        let camera = self.orbit.camera();
        let compare = self.settings.compare.then_some(self.settings.compare_mode);
        let left = match compare {
            Some(mode) => mode.side(&self.settings, false),
            None => self.settings.clone(),
        };
        let device = self.gpu.device.clone();
        let queue = self.gpu.queue.clone();
        let key = FrameKey {
            time: self.clock.time,
            camera,
            left: left.render_settings(width, height),
            right: compare.map(|mode| mode.side(&self.settings, true).render_settings(width, height)),
            scene: self.scene_generation,
            capture: self.needs_capture(),
        };
        if compare.is_none() {
            self.compare = None;
        }
        // Nothing changed since the last frame (paused, still camera): show it again.
        if self.last_frame_key.as_ref() != Some(&key) {
            self.last_frame_key = None;
            self.renderer.set_capture(key.capture);
            let main = self
                .renderer
                .set_settings(&device, &queue, &key.left)
                .and_then(|()| self.renderer.render(&device, &queue, &self.pose, &camera));
            if let Err(e) = main {
                self.report_render_error(&e);
                return None;
            }
            self.catalog = BufferCatalog::new(self.renderer.buffers());
            let compared = match &key.right {
                Some(right) => self.render_compare(&device, &queue, right, &camera),
                None => Ok(()),
            };
            match compared {
                Ok(()) => {
                    self.last_render_error = None;
                    self.last_frame_key = Some(key);
                }
                Err(e) => self.report_render_error(&e),
            }
        }
        let compare_ok = self.compare.is_some();

        let mut encoder = device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("inspector::visualize") });
        let main_id = self.visualize_into(&mut encoder, false);
        let compare_id = if compare_ok { self.visualize_into(&mut encoder, true) } else { None };
        self.gpu.queue.submit([encoder.finish()]);
        let main_id = main_id.map(|recreated| self.main_view.sync(&self.gpu, recreated));
        let compare_id = compare_id.map(|recreated| self.compare_view.sync(&self.gpu, recreated));
        main_id.map(|m| (m, compare_id))
    }

    /// Renders the comparison's right half with its own renderer (built on first use).
    fn render_compare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        settings: &RenderSettings,
        camera: &proxygi_scene::Camera,
    ) -> Result<(), proxygi_passes::RenderError> {
        let renderer = match self.compare.take() {
            Some(mut r) => {
                r.set_settings(device, queue, settings)?;
                r
            }
            None => Renderer::new(device, queue, &self.scene, settings)?,
        };
        let renderer = self.compare.insert(renderer);
        renderer.set_capture(self.renderer.captured());
        renderer.render(device, queue, &self.pose, camera)?;
        self.compare_catalog = BufferCatalog::new(renderer.buffers());
        Ok(())
    }

    /// The texture and visualize parameters of what the viewport shows, from the main or
    /// the comparison renderer.
    fn shown_source(&self, right: bool) -> Option<(&wgpu::Texture, VisualizeParams)> {
        let (catalog, renderer) = if right {
            (&self.compare_catalog, self.compare.as_ref()?)
        } else {
            (&self.catalog, &self.renderer)
        };
        match self.settings.view.buffer.as_deref().and_then(|n| catalog.entry(n)) {
            Some(entry) => Some(catalog.source(entry, &self.settings.view)),
            None => {
                let texture = renderer.final_texture();
                let params = VisualizeParams {
                    channels: Channels::Rgb {
                        linear: super::visualize::holds_linear_values(texture.format()),
                    },
                    range_min: 0.0,
                    range_max: 1.0,
                    colormap: super::colormap::Colormap::Grey,
                };
                Some((texture, params))
            }
        }
    }

    /// Encodes the visualize draw of one side; `Some(recreated)` on success.
    fn visualize_into(&mut self, encoder: &mut wgpu::CommandEncoder, right: bool) -> Option<bool> {
        let (texture, params) = self.shown_source(right)?;
        let texture = texture.clone();
        let target = if right { &mut self.compare_view.target } else { &mut self.main_view.target };
        match self.visualizer.draw(&self.gpu.device, encoder, &texture, 0, &params, target) {
            Ok(recreated) => {
                self.last_visualize_error = None;
                Some(recreated)
            }
            Err(e) => {
                let message = e.to_string();
                if self.last_visualize_error.as_deref() != Some(message.as_str()) {
                    self.errors.report_message("Showing the buffer", None, message.clone());
                    self.last_visualize_error = Some(message);
                }
                None
            }
        }
    }

    fn report_render_error(&mut self, e: &proxygi_passes::RenderError) {
        let message = super::errors::chain(e);
        if self.last_render_error.as_deref() != Some(message.as_str()) {
            self.errors.report_message("Rendering", None, message.clone());
            self.last_render_error = Some(message);
        }
    }

    /// The entry whose values the hover read-out shows.
    fn readout_entry<'a>(&self, catalog: &'a BufferCatalog) -> Option<&'a CatalogEntry> {
        match self.settings.view.buffer.as_deref() {
            Some(name) => catalog.entry(name),
            None => catalog.entry(FINAL_READOUT_BUFFER),
        }
    }

    fn request_hover(&mut self, uv: egui::Vec2, right: bool) {
        if self.hover_probe.busy() {
            return;
        }
        let catalog = if right { &self.compare_catalog } else { &self.catalog };
        let Some(entry) = self.readout_entry(catalog) else { return };
        let textures: Vec<&wgpu::Texture> = match &entry.kind {
            EntryKind::Single(i) => vec![&catalog.buffers[*i].texture],
            EntryKind::Sh16(_) => catalog.sh_textures(entry).map(Vec::from).unwrap_or_default(),
        };
        let Some(first) = textures.first() else { return };
        let (x, y) = texel_at(uv, first.width(), first.height());
        let sources: Vec<TexelSource<'_>> =
            textures.iter().map(|t| TexelSource { texture: t, layer: 0 }).collect();
        let tag = tag_of(&entry.name);
        self.hover_probe.request(&self.gpu.device, &self.gpu.queue, tag, x, y, &sources);
    }

    fn request_glyph(&mut self) {
        let (Some(uv), Some(group)) = (self.glyph.uv, self.glyph.group.clone()) else { return };
        if self.glyph.probe.busy() {
            return;
        }
        let Some(textures) = self.catalog.entry(&group).and_then(|e| self.catalog.sh_textures(e)) else {
            return;
        };
        let (x, y) = texel_at(uv, textures[0].width(), textures[0].height());
        let sources = textures.map(|t| TexelSource { texture: t, layer: 0 });
        self.glyph.probe.request(&self.gpu.device, &self.gpu.queue, tag_of(&group), x, y, &sources);
    }

    fn poll_readbacks(&mut self, ctx: &egui::Context) {
        let device = self.gpu.device.clone();
        if let Some(result) = self.hover_probe.poll(&device) {
            let entry = self.readout_entry(&self.catalog).map(|e| e.name.clone());
            if let Some(name) = entry.filter(|n| tag_of(n) == result.tag) {
                self.hover = Some(HoverReadout {
                    entry: name,
                    texel: (result.x, result.y),
                    values: result.values.into_iter().map(|v| v.map_err(|e| e.to_string())).collect(),
                });
            }
        }
        if let Some(result) = self.glyph.probe.poll(&device) {
            if self.glyph.group.as_deref().map(tag_of) == Some(result.tag) {
                let mut o_p = [0.0f32; 16];
                let mut error = None;
                for (k, value) in result.values.iter().enumerate() {
                    match value {
                        Ok(v) => {
                            for (c, x) in v.iter().take(4).enumerate() {
                                o_p[4 * k + c] = *x;
                            }
                        }
                        Err(e) => error = Some(e.to_string()),
                    }
                }
                self.glyph.error = error;
                if self.glyph.error.is_none() && self.glyph.uv.is_some() {
                    self.glyph.values = Some((o_p, (result.x, result.y)));
                    self.update_glyph_images(ctx, &o_p);
                }
            }
        }
        self.fit_range(&device);
    }

    fn fit_range(&mut self, device: &wgpu::Device) {
        if let Some(result) = self.range_fit.poll(device) {
            let view = &mut self.settings.view;
            match result {
                Ok(fitted) if view.buffer.as_deref().map(tag_of) == Some(fitted.tag) => {
                    let channel = if view.rgb { None } else { Some((view.coefficient % 4) as usize) };
                    let ranges: Vec<(f32, f32)> = match channel {
                        Some(c) => fitted.channels.get(c).copied().flatten().into_iter().collect(),
                        None => fitted.channels.iter().take(3).copied().flatten().collect(),
                    };
                    if let (Some(lo), Some(hi)) = (
                        ranges.iter().map(|r| r.0).reduce(f32::min),
                        ranges.iter().map(|r| r.1).reduce(f32::max),
                    ) {
                        (view.min, view.max) = fitted_range(lo, hi, view.colormap);
                    }
                }
                Ok(_) => {}
                Err(e) => self.errors.report("Fitting the range", None, &e),
            }
        }
        if !(self.settings.view.auto_range || self.fit_once) || self.range_fit.busy() {
            return;
        }
        let Some(name) = self.settings.view.buffer.clone() else { return };
        let Some(entry) = self.catalog.entry(&name) else { return };
        let (texture, _) = self.catalog.source(entry, &self.settings.view);
        let texture = texture.clone();
        self.fit_once = false;
        if let Err(e) = self.range_fit.request(&self.gpu.device, &self.gpu.queue, tag_of(&name), &texture, 0)
        {
            self.settings.view.auto_range = false;
            self.errors.report("Fitting the range", None, &e);
        }
    }

    /// The lighting the renderer shades with: the scene's SH scaled and rotated by the
    /// panel's intensity and rotation (as the renderer applies them).
    fn shading_lighting(&self) -> [Vec3; 16] {
        let mut sh = self.scene.environment.sh.map(|c| c * self.settings.env_intensity);
        if self.settings.env_rotation_deg != 0.0 {
            let rotation = ShRotation::new(
                4,
                DMat3::from_rotation_y(f64::from(self.settings.env_rotation_deg).to_radians()),
            );
            for channel in 0..3 {
                let rotated = rotation.apply16(&sh.map(|c| c[channel]));
                for (c, r) in sh.iter_mut().zip(rotated) {
                    c[channel] = r;
                }
            }
        }
        sh
    }

    fn update_glyph_images(&mut self, ctx: &egui::Context, o_p: &[f32; 16]) {
        let glyph = Glyph::new(o_p, &self.shading_lighting());
        self.glyph.numbers = Some((glyph.occlusion_range, glyph.lighting_max));
        let images = [glyph.occlusion, glyph.lighting, glyph.visible];
        match &mut self.glyph.textures {
            Some(textures) => {
                for (t, image) in textures.iter_mut().zip(images) {
                    t.set(image, egui::TextureOptions::NEAREST);
                }
            }
            None => {
                let [a, b, c] = images;
                self.glyph.textures = Some([
                    ctx.load_texture("glyph_occlusion", a, egui::TextureOptions::NEAREST),
                    ctx.load_texture("glyph_lighting", b, egui::TextureOptions::NEAREST),
                    ctx.load_texture("glyph_visible", c, egui::TextureOptions::NEAREST),
                ]);
            }
        }
    }

    fn handle_files(&mut self, ctx: &egui::Context) {
        for (kind, path) in dropped_files(ctx) {
            match kind {
                Some(kind) => self.open_file(kind, path),
                None => self.errors.report_message(
                    "Opening the dropped file",
                    Some(path),
                    "unknown file type (expected .json, .gltf, .glb, .obj, .exr or .hdr)",
                ),
            }
        }
        if let Some((kind, path)) = self.files.window_ui(ctx) {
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
        let device = &self.gpu.device;
        let queue = &self.gpu.queue;
        if let Err(e) = self.renderer.set_scene(device, queue, &scene) {
            self.errors.report("Uploading the scene", None, &e);
            return;
        }
        self.compare = None;
        self.scene_generation += 1;
        self.scene_environment = scene.environment.clone();
        self.environment_file = None;
        self.settings.environment = None;
        self.labels = scene.proxy_labels();
        self.clock = Clock { time: scene.time, duration: scene.animation_duration() };
        self.orbit = OrbitCamera::from_camera(&scene.camera);
        self.settings.camera = None;
        self.settings.scene = source;
        self.selected_proxy = None;
        self.glyph.uv = None;
        self.glyph.values = None;
        self.pose = scene.pose_at(self.clock.time);
        self.scene = scene;
    }

    /// Switches to the environment file `path`, or back to the scene's own lighting.
    fn set_environment(&mut self, path: Option<PathBuf>) {
        let env = match &path {
            Some(p) => match load_environment(p, 1.0, 0.0) {
                Ok(env) => env,
                Err(e) => {
                    self.errors.report("Opening the environment", Some(p.clone()), &e);
                    return;
                }
            },
            None => self.scene_environment.clone(),
        };
        let previous = std::mem::replace(&mut self.scene.environment, env);
        if let Err(e) = self.renderer.set_scene(&self.gpu.device, &self.gpu.queue, &self.scene) {
            self.scene.environment = previous;
            self.errors.report("Uploading the environment", path.clone(), &e);
            return;
        }
        self.compare = None;
        self.scene_generation += 1;
        self.settings.environment = path.clone();
        self.environment_file = path;
    }

    fn set_proxy_radius(&mut self, index: usize, radius: f32) {
        if let Err(e) = self.scene.set_proxy_radius(index, radius) {
            self.errors.report("Changing the proxy radius", None, &e);
            return;
        }
        self.scene_generation += 1;
        // A scene sphere ("sphere K" in the labels) is geometry too: re-upload it.
        let is_scene_sphere =
            self.labels.get(index).is_some_and(|l| l.starts_with("sphere ") && !l.contains('/'));
        if is_scene_sphere {
            if let Err(e) = self.renderer.set_scene(&self.gpu.device, &self.gpu.queue, &self.scene) {
                self.errors.report("Uploading the scene", None, &e);
            }
            self.compare = None;
        }
    }
}

/// The display range for values in `[lo, hi]`: a diverging map gets a range symmetric
/// about 0 when the values change sign (so 0 stays white); an empty range is widened.
fn fitted_range(lo: f32, hi: f32, colormap: super::colormap::Colormap) -> (f32, f32) {
    let (lo, hi) = if colormap == super::colormap::Colormap::Diverging && lo < 0.0 && hi > 0.0 {
        let m = lo.abs().max(hi);
        (-m, m)
    } else {
        (lo, hi)
    };
    if hi > lo {
        (lo, hi)
    } else {
        (lo, lo + 1e-6_f32.max(lo.abs() * 1e-6))
    }
}

/// Texel `(x, y)` under viewport uv in a `width` x `height` buffer.
fn texel_at(uv: egui::Vec2, width: u32, height: u32) -> (u32, u32) {
    let x = (uv.x.clamp(0.0, 1.0) * width as f32) as u32;
    let y = (uv.y.clamp(0.0, 1.0) * height as f32) as u32;
    (x.min(width.saturating_sub(1)), y.min(height.saturating_sub(1)))
}

/// A stable tag for a buffer name (to match read-back results to requests).
fn tag_of(name: &str) -> u64 {
    use std::hash::{Hash as _, Hasher as _};
    let mut hasher = std::collections::hash_map::DefaultHasher::new();
    name.hash(&mut hasher);
    hasher.finish()
}

/// Marks the glyph's picked pixel.
fn paint_crosshair(painter: &egui::Painter, at: egui::Pos2) {
    let stroke = egui::Stroke::new(1.5, egui::Color32::from_rgb(255, 60, 200));
    for (a, b) in
        [(egui::vec2(-9.0, 0.0), egui::vec2(-3.0, 0.0)), (egui::vec2(3.0, 0.0), egui::vec2(9.0, 0.0))]
    {
        painter.line_segment([at + a, at + b], stroke);
        painter.line_segment([at + a.yx(), at + b.yx()], stroke);
    }
}

fn readout_text(h: &HoverReadout) -> String {
    let values: Vec<String> = h
        .values
        .iter()
        .map(|v| match v {
            Ok(v) => v.iter().map(|x| format!("{x:.4}")).collect::<Vec<_>>().join(" "),
            Err(e) => e.clone(),
        })
        .collect();
    format!("{} ({}, {}): {}", h.entry, h.texel.0, h.texel.1, values.join(" | "))
}

impl eframe::App for InspectorApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.frame_ui(ui);
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        if self.automated.is_none() {
            self.settings.save(storage);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::inspector::colormap::Colormap;

    #[test]
    fn fitted_ranges_are_symmetric_for_signed_diverging_views() {
        assert_eq!(fitted_range(-0.5, 2.0, Colormap::Diverging), (-2.0, 2.0));
        assert_eq!(fitted_range(0.5, 2.0, Colormap::Diverging), (0.5, 2.0), "one sign: as is");
        assert_eq!(fitted_range(-0.5, 2.0, Colormap::Viridis), (-0.5, 2.0));
        let (lo, hi) = fitted_range(3.0, 3.0, Colormap::Grey);
        assert!(lo == 3.0 && hi > lo, "a constant buffer still gets a range");
    }

    #[test]
    fn texels_under_the_cursor_stay_inside_the_buffer() {
        assert_eq!(texel_at(egui::vec2(0.0, 0.0), 10, 4), (0, 0));
        assert_eq!(texel_at(egui::vec2(0.55, 0.5), 10, 4), (5, 2));
        assert_eq!(texel_at(egui::vec2(1.0, 1.0), 10, 4), (9, 3), "the far edge maps to the last texel");
    }
}
