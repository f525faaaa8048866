//! The frames the viewport shows: the main [`Renderer`] and, while the split screen
//! compares two modes, a second one; their buffer catalogs; and the egui textures the
//! visualize pass draws the shown buffer into. A frame is rendered again only when what
//! it depends on ([`FrameKey`]) changed.

use eframe::egui_wgpu::RenderState;
use proxygi_passes::renderer::{RenderSettings, Renderer};
use proxygi_passes::{Capture, PassTimer, RenderError};
use proxygi_scene::{Camera, Scene, ScenePose};

use super::buffer_browser::BufferCatalog;
use super::colormap::Colormap;
use super::errors::{chain, ErrorLog};
use super::preview::preview_settings;
use super::settings::{InspectorSettings, MAX_RECEIVER_SCALE};
use super::visualize::{holds_linear_values, Channels, DisplayTarget, VisualizeParams, Visualizer};

/// The timing label of the visualize passes that draw the display images.
pub const VISUALIZE_PASS: &str = "inspector.visualize";

/// What a rendered frame depends on besides the scene (whose edits call
/// [`Frames::invalidate`]): when it is unchanged the last frame is shown again.
#[derive(Clone, Debug, PartialEq)]
struct FrameKey {
    time: f32,
    camera: Camera,
    left: RenderSettings,
    right: Option<RenderSettings>,
    capture: Capture,
}

/// What one viewport frame shows.
#[derive(Clone, Copy, Debug)]
pub struct FrameRequest<'a> {
    /// The panels' settings: the parameters, the comparison and the buffer view.
    pub settings: &'a InspectorSettings,
    /// The scene (a comparison renderer is built from it).
    pub scene: &'a Scene,
    /// Its pose at `time`.
    pub pose: &'a ScenePose,
    /// Scene time, seconds.
    pub time: f32,
    /// The viewport camera.
    pub camera: Camera,
    /// Viewport size, pixels.
    pub width: u32,
    /// Viewport height, pixels.
    pub height: u32,
    /// What the frame writes besides the final image (`Renderer::set_capture`): what is
    /// shown or read.
    pub capture: Capture,
    /// Render the cheaper preview of the settings ([`crate::preview`]).
    pub preview: bool,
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

/// The renderer pair, their catalogs and display images.
pub struct Frames {
    renderer: Renderer,
    compare: Option<Renderer>,
    catalog: BufferCatalog,
    compare_catalog: BufferCatalog,
    visualizer: Visualizer,
    /// Times the visualize passes ([`VISUALIZE_PASS`]).
    timer: PassTimer,
    /// Their latest GPU times.
    visualize_timings: Vec<(String, f64)>,
    main_view: Shown,
    compare_view: Shown,
    last_key: Option<FrameKey>,
    /// Whether the latest [`Self::show`] rendered (anything changed).
    rendered: bool,
    /// What the display images show (source texture and parameters, main and comparison)
    /// since they were last drawn: unchanged and not rendered again, they are not drawn
    /// again either.
    last_shown: Option<[Option<(wgpu::Texture, VisualizeParams)>; 2]>,
    /// The last render and visualize errors, so each is reported once.
    last_render_error: Option<String>,
    last_visualize_error: Option<String>,
}

impl Frames {
    /// Builds the main renderer for `scene`.
    ///
    /// # Errors
    /// The renderer's, when it cannot be built on this device or with these settings.
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
        settings: &RenderSettings,
    ) -> Result<Self, RenderError> {
        let renderer = Renderer::new(device, queue, scene, settings)?;
        Ok(Self {
            catalog: BufferCatalog::new(renderer.buffers()),
            compare_catalog: BufferCatalog::default(),
            renderer,
            compare: None,
            visualizer: Visualizer::new(device),
            timer: PassTimer::new(device, queue),
            visualize_timings: Vec::new(),
            main_view: Shown::new(device, "inspector::main_view"),
            compare_view: Shown::new(device, "inspector::compare_view"),
            last_key: None,
            rendered: false,
            last_shown: None,
            last_render_error: None,
            last_visualize_error: None,
        })
    }

    /// The main renderer (the left half of a comparison).
    #[must_use]
    pub fn renderer(&self) -> &Renderer {
        &self.renderer
    }

    /// The main renderer, to draw its last frame again (`--frame-report`'s headless frames).
    #[cfg(not(target_arch = "wasm32"))]
    pub fn renderer_mut(&mut self) -> &mut Renderer {
        &mut self.renderer
    }

    /// The latest GPU times of the visualize passes (one row, [`VISUALIZE_PASS`]; empty
    /// without `TIMESTAMP_QUERY`), for the timings beside the renderer's.
    #[must_use]
    pub fn visualize_timings(&self) -> &[(String, f64)] {
        &self.visualize_timings
    }

    /// Whether the latest [`Self::show`] rendered a new frame.
    #[must_use]
    pub fn rendered(&self) -> bool {
        self.rendered
    }

    /// The comparison's renderer, while the split screen has rendered.
    #[must_use]
    pub fn compare(&self) -> Option<&Renderer> {
        self.compare.as_ref()
    }

    /// The buffers of the main (`right = false`) or the comparison renderer.
    #[must_use]
    pub fn catalog(&self, right: bool) -> &BufferCatalog {
        if right {
            &self.compare_catalog
        } else {
            &self.catalog
        }
    }

    /// Uploads `scene` (geometry, materials, lighting); the comparison renderer is built
    /// again from it when next needed.
    ///
    /// # Errors
    /// The renderer's; the previous scene stays.
    pub fn set_scene(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
    ) -> Result<(), RenderError> {
        self.renderer.set_scene(device, queue, scene)?;
        self.compare = None;
        self.invalidate();
        Ok(())
    }

    /// Renders the next frame even when the settings, camera and time are unchanged (the
    /// scene was edited).
    pub fn invalidate(&mut self) {
        self.last_key = None;
    }

    /// Renders the frame (and the comparison) when anything changed, and visualizes what
    /// the viewport shows; returns the egui textures of the main and comparison images.
    pub fn show(
        &mut self,
        gpu: &RenderState,
        request: &FrameRequest<'_>,
        errors: &mut ErrorLog,
    ) -> Option<(egui::TextureId, Option<egui::TextureId>)> {
        let settings = request.settings;
        let compare = settings.compare.then_some(settings.compare_mode);
        let left = match compare {
            Some(mode) => mode.side(settings, false),
            None => settings.clone(),
        };
        let sized = |s: &InspectorSettings| {
            let full = s.render_settings(request.width, request.height);
            if request.preview {
                preview_settings(&full, MAX_RECEIVER_SCALE)
            } else {
                full
            }
        };
        let key = FrameKey {
            time: request.time,
            camera: request.camera,
            left: sized(&left),
            right: compare.map(|mode| sized(&mode.side(settings, true))),
            capture: request.capture,
        };
        if compare.is_none() {
            self.compare = None;
        }
        // Nothing changed since the last frame (paused, still camera): show it again.
        self.rendered = self.last_key.as_ref() != Some(&key);
        if self.rendered {
            self.last_key = None;
            let (device, queue) = (&gpu.device, &gpu.queue);
            self.renderer.set_capture(key.capture);
            let main = self
                .renderer
                .set_settings(device, queue, &key.left)
                .and_then(|()| self.renderer.render(device, queue, request.pose, &request.camera));
            if let Err(e) = main {
                self.report_render_error(&e, errors);
                return None;
            }
            self.catalog = BufferCatalog::new(self.renderer.buffers());
            let compared = match &key.right {
                Some(right) => self.render_compare(device, queue, request, right),
                None => Ok(()),
            };
            match compared {
                Ok(()) => {
                    self.last_render_error = None;
                    self.last_key = Some(key);
                }
                // The main image is still shown.
                Err(e) => self.report_render_error(&e, errors),
            }
        }

        // The same images of the same frame: the display images already hold them.
        let shown = [false, true].map(|right| {
            self.shown_source(settings, right).map(|(texture, params)| (texture.clone(), params))
        });
        if !self.rendered && self.last_shown.as_ref() == Some(&shown) {
            if let Some(main) = self.main_view.id {
                self.visualize_timings.clear();
                return Some((main, self.compare_view.id.filter(|_| self.compare.is_some())));
            }
        }
        self.last_shown = None;
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("inspector::visualize") });
        let main = self.visualize_into(&gpu.device, &mut encoder, settings, false, errors);
        let right = if self.compare.is_some() {
            self.visualize_into(&gpu.device, &mut encoder, settings, true, errors)
        } else {
            None
        };
        self.timer.resolve(&mut encoder);
        gpu.queue.submit([encoder.finish()]);
        if let Some(times) = self.timer.try_read_ms(&gpu.device) {
            self.visualize_timings = times;
        }
        if main.is_some() && (right.is_some() || self.compare.is_none()) {
            self.last_shown = Some(shown);
        }
        let main = main.map(|recreated| self.main_view.sync(gpu, recreated));
        let right = right.map(|recreated| self.compare_view.sync(gpu, recreated));
        main.map(|m| (m, right))
    }

    /// Renders the comparison's right half with its own renderer (built on first use).
    fn render_compare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        request: &FrameRequest<'_>,
        settings: &RenderSettings,
    ) -> Result<(), RenderError> {
        let renderer = match self.compare.take() {
            Some(mut r) => {
                r.set_settings(device, queue, settings)?;
                r
            }
            None => Renderer::new(device, queue, request.scene, settings)?,
        };
        let renderer = self.compare.insert(renderer);
        renderer.set_capture(request.capture);
        renderer.render(device, queue, request.pose, &request.camera)?;
        self.compare_catalog = BufferCatalog::new(renderer.buffers());
        Ok(())
    }

    fn report_render_error(&mut self, e: &RenderError, errors: &mut ErrorLog) {
        let message = chain(e);
        if self.last_render_error.as_deref() != Some(message.as_str()) {
            errors.report_message("Rendering", None, message.clone());
            self.last_render_error = Some(message);
        }
    }

    /// The texture and visualize parameters of what the viewport shows, from the main or
    /// the comparison renderer.
    fn shown_source(
        &self,
        settings: &InspectorSettings,
        right: bool,
    ) -> Option<(&wgpu::Texture, VisualizeParams)> {
        let (catalog, renderer) = if right {
            (&self.compare_catalog, self.compare.as_ref()?)
        } else {
            (&self.catalog, &self.renderer)
        };
        match settings.view.buffer.as_deref().and_then(|n| catalog.entry(n)) {
            Some(entry) => Some(catalog.source(entry, &settings.view)),
            None => {
                let texture = renderer.final_texture();
                let params = VisualizeParams {
                    channels: Channels::Rgb { linear: holds_linear_values(texture.format()) },
                    range_min: 0.0,
                    range_max: 1.0,
                    colormap: Colormap::Grey,
                };
                Some((texture, params))
            }
        }
    }

    /// Encodes the visualize draw of one side; `Some(recreated)` on success.
    fn visualize_into(
        &mut self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        settings: &InspectorSettings,
        right: bool,
        errors: &mut ErrorLog,
    ) -> Option<bool> {
        let (texture, params) = self.shown_source(settings, right)?;
        let texture = texture.clone();
        let target = if right { &mut self.compare_view.target } else { &mut self.main_view.target };
        let timestamps = self.timer.render_writes(VISUALIZE_PASS);
        match self.visualizer.draw(device, encoder, (&texture, 0), &params, target, timestamps) {
            Ok(recreated) => {
                self.last_visualize_error = None;
                Some(recreated)
            }
            Err(e) => {
                let message = e.to_string();
                if self.last_visualize_error.as_deref() != Some(message.as_str()) {
                    errors.report_message("Showing the buffer", None, message.clone());
                    self.last_visualize_error = Some(message);
                }
                None
            }
        }
    }
}
