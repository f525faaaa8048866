//! [`Renderer`]: one frame of the technique, pass by pass.
//!
//! ```text
//!  ScenePose.palettes --> skinning (compute) --> world positions, normals
//!                                 |
//!            receivers.display (raster, display res): position, N/z_p, albedo
//!            receivers.coarse  (raster, display/k):   position, N/z_p       (PG07 sec. 4)
//!                                 |
//!  ScenePose.proxies --> accumulate: splats, exp*, xi, coarse samples (PG07 eq. 4, 10, 12)
//!                                 |  adaptive sampling: finer levels refined and shaded
//!                                 |  per listed 8x8 tile, down to 1/1 (docs/method.md 8.1)
//!            resolve: upsampling (eq. 11, sec. 4.2), shading with the display normal,
//!                     composite: albedo/pi (direct + indirect), environment, tone map;
//!                     then each finer level over its trusted blocks
//!                                 |
//!                  display (Rgba8Unorm, sRGB-encoded); beauty (Rgba32Float) and the
//!                  direct/indirect layers on captured frames ([`Renderer::set_capture`])
//! ```
//!
//! The passes run in the order [`crate::frame::encode_frame`] lists them.
//!
//! Settings changes rebuild only what they must: a new display size reallocates the
//! display-resolution targets (and the receiver buffer, whose size follows it), a new
//! receiver scale the receiver buffer (and the pyramid's levels), switching to uniform
//! sampling drops the levels, new `eta`/clamping re-uploads the tables, and other mode
//! toggles, exposure and environment intensity reallocate nothing. Shader modules and
//! layouts are built in [`Renderer::new`]; each pipeline on the first frame that needs its
//! specialization ([`crate::overrides::Specialization`]), then kept.

use std::sync::{Arc, OnceLock};

use glam::{DMat3, DVec3, UVec2, Vec3};
use proxygi_core::bounce::BlockingPlane;
use proxygi_core::ground::{GroundModel, GroundPlane};
use proxygi_core::lit_cosine::{LitCosine, TransferModel};
use proxygi_core::rotation::ShRotation;
use proxygi_core::shader::Lighting;
use proxygi_core::shading_tables::ShadingTables;
use proxygi_core::sun::Sun;
use proxygi_scene::layers::FrameLayers;
use proxygi_scene::{Camera, Scene, ScenePose};
use web_time::Instant;

use crate::accumulate::{AccumulationFrame, Capture, ProxyAccumulation, Upsample};
use crate::buffers::NamedBuffer;
use crate::composite::{CompositeFrame, CompositeTargets, EnvironmentTexture};
use crate::error::{scoped, OutputError, RenderError};
use crate::frame::{encode_frame, Recorder, ScenePasses, Through};
use crate::gpu;
use crate::readback;
use crate::receivers::{ReceiverPass, ReceiverSet, ReceiverTargets, SceneMaterials};
use crate::skinning::{SceneGeometry, SkinningPass};
use crate::timing::PassTimer;
use crate::view::FrameView;

pub use crate::settings::RenderSettings;

/// What [`Renderer::render`] reports about the frame it submitted.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameStats {
    /// Frames rendered so far, this one included.
    pub frame: u64,
    /// CPU time spent encoding and submitting, milliseconds.
    pub cpu_ms: f64,
    /// Proxies accumulated.
    pub proxies: usize,
    /// Display size.
    pub display_size: UVec2,
    /// Receiver-buffer size.
    pub receiver_size: UVec2,
}

/// The scene's resources on the GPU.
struct SceneResources {
    geometry: SceneGeometry,
    materials: SceneMaterials,
    environment: EnvironmentTexture,
    /// The scene environment's radiance SH (before the settings' intensity and rotation).
    sh: [Vec3; 16],
    /// The sun split off the environment's image, part of `sh` (likewise).
    sun: Option<Sun>,
    /// The environment image as directional samples (`Environment::light_samples`), for the
    /// exact lighting transfer; `None` for SH-only environments.
    light_samples: Option<Arc<Vec<(DVec3, DVec3)>>>,
    /// The exact transfer of the unturned samples, made on first use: of all of them, and of
    /// those above the ground (`GroundModel::Reflecting`).
    lit_cosine: [OnceLock<Arc<LitCosine>>; 2],
    /// The ground the shading sees (`Scene::ground_plane`).
    ground: Option<GroundPlane>,
    /// The ground of the shadowed bounce.
    planes: Vec<BlockingPlane>,
}

/// The frame orchestrator; see the module docs.
pub struct Renderer {
    settings: RenderSettings,
    timer: PassTimer,
    skinning: SkinningPass,
    receivers: ReceiverPass,
    accumulation: ProxyAccumulation,
    scene: SceneResources,
    /// The scene's lighting with the settings' intensity and rotation applied.
    lighting: Lighting,
    /// The environment's SH radiance with the settings' intensity and rotation: the
    /// background without an image (the lighting's own SH may be seen from above the ground).
    background_sh: [Vec3; 16],
    display: ReceiverTargets,
    coarse: ReceiverTargets,
    output: CompositeTargets,
    timings: Vec<(String, f64)>,
    frame: u64,
    /// What the latest frame captured (which of its layers and intermediates are readable).
    captured: Capture,
}

/// The unclamped shading tables, generated once per process (they depend on nothing).
fn shading_tables() -> &'static ShadingTables {
    static TABLES: OnceLock<ShadingTables> = OnceLock::new();
    TABLES.get_or_init(|| proxygi_tables::generate(&proxygi_tables::TableSpec::default()))
}

impl Renderer {
    /// Builds the passes (their pipelines on first use) and uploads `scene` for frames of
    /// `settings`.
    ///
    /// `device` must have been created with [`gpu::required_features`] and
    /// [`gpu::required_limits`] (as [`gpu::Gpu::new_headless`] and
    /// [`gpu::device_descriptor`] do).
    ///
    /// # Errors
    /// [`RenderError::Gpu`] when the device lacks a feature or limit, and the errors of
    /// [`Self::set_scene`] and [`Self::set_settings`].
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
        settings: &RenderSettings,
    ) -> Result<Self, RenderError> {
        check_device(device)?;
        settings.validate(device.limits().max_texture_dimension_2d)?;
        scoped(device, "building the renderer", || {
            let skinning = SkinningPass::new(device);
            let receivers = ReceiverPass::new(device);
            let mut accumulation = ProxyAccumulation::new(device, queue, shading_tables());
            let scene_resources = upload_scene(device, queue, &skinning, &receivers, scene)?;
            let size = settings.size();
            let coarse_size = settings.receiver_size();
            let scale = settings.receiver_scale;
            let (lighting, background_sh) = lighting(&scene_resources, settings);
            accumulation.resize(device, coarse_size, size);
            accumulation.set_params(device, queue, &settings.params, &lighting, &settings.mode());
            Ok(Self {
                timer: PassTimer::new(device, queue),
                display: ReceiverTargets::new(device, ReceiverSet::DISPLAY, size, 1),
                coarse: ReceiverTargets::new(device, ReceiverSet::COARSE, coarse_size, scale),
                output: CompositeTargets::new(device, size),
                settings: *settings,
                skinning,
                receivers,
                accumulation,
                scene: scene_resources,
                lighting,
                background_sh,
                timings: Vec::new(),
                frame: 0,
                captured: Capture::Off,
            })
        })
    }

    /// Replaces the scene (geometry, materials, environment).
    ///
    /// # Errors
    /// Invalid meshes ([`crate::error::SceneError::IndexOutOfRange`] and the like), scenes too large
    /// for the device, and GPU errors while uploading ([`RenderError::Device`]). On error
    /// the previous scene stays.
    pub fn set_scene(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
    ) -> Result<(), RenderError> {
        let resources = scoped(device, "uploading the scene", || {
            upload_scene(device, queue, &self.skinning, &self.receivers, scene)
        })?;
        self.scene = resources;
        (self.lighting, self.background_sh) = lighting(&self.scene, &self.settings);
        self.accumulation.set_params(
            device,
            queue,
            &self.settings.params,
            &self.lighting,
            &self.settings.mode(),
        );
        Ok(())
    }

    /// Resizes the display (and with it the receiver buffer).
    ///
    /// # Errors
    /// As [`Self::set_settings`].
    pub fn resize(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        width: u32,
        height: u32,
    ) -> Result<(), RenderError> {
        let settings = RenderSettings { width, height, ..self.settings };
        self.set_settings(device, queue, &settings)
    }

    /// Applies new settings, rebuilding only what they change (see the module docs).
    ///
    /// # Errors
    /// [`crate::error::SettingsError`] (the previous
    /// settings stay), and [`RenderError::Device`] when the device cannot allocate the new
    /// targets (the new sizes are kept, the other settings are not applied).
    pub fn set_settings(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        settings: &RenderSettings,
    ) -> Result<(), RenderError> {
        settings.validate(device.limits().max_texture_dimension_2d)?;
        let old = self.settings;
        let size = settings.size();
        let coarse_size = settings.receiver_size();
        if size != old.size() || settings.receiver_scale != old.receiver_scale {
            // The targets follow the new sizes even when the device reports an error
            // (then out of memory), so `settings` and the targets never disagree.
            let resize_display = size != old.size();
            let allocated = scoped(device, "allocating the frame's targets", || {
                if resize_display {
                    self.display = ReceiverTargets::new(device, ReceiverSet::DISPLAY, size, 1);
                    self.output = CompositeTargets::new(device, size);
                }
                self.coarse =
                    ReceiverTargets::new(device, ReceiverSet::COARSE, coarse_size, settings.receiver_scale);
                self.accumulation.resize(device, coarse_size, size);
                Ok(())
            });
            if let Err(err) = allocated {
                self.settings = RenderSettings {
                    width: settings.width,
                    height: settings.height,
                    receiver_scale: settings.receiver_scale,
                    ..old
                };
                return Err(err);
            }
        }
        let lighting_changed = LightingKey::of(settings) != LightingKey::of(&old);
        if lighting_changed {
            (self.lighting, self.background_sh) = lighting(&self.scene, settings);
        }
        if settings.params != old.params || settings.mode() != old.mode() || lighting_changed {
            self.accumulation.set_params(device, queue, &settings.params, &self.lighting, &settings.mode());
        }
        self.settings = *settings;
        Ok(())
    }

    /// Encodes and submits one frame: skinning, receivers at both resolutions, the proxy
    /// accumulation, the composite. Per-pass GPU times of an earlier frame are collected
    /// without blocking (see [`Self::timings`]).
    ///
    /// # Errors
    /// A pose that does not fit the scene ([`crate::error::SceneError::MissingPalette`],
    /// [`crate::error::SceneError::JointOutOfRange`]), an invalid camera, too many proxies, or a GPU
    /// error during the frame. Nothing is submitted on error.
    pub fn render(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        pose: &ScenePose,
        camera: &Camera,
    ) -> Result<FrameStats, RenderError> {
        let start = Instant::now();
        let view = FrameView::new(camera, self.settings.size())?;
        self.skinning.write_pose(device, queue, &mut self.scene.geometry, pose)?;
        // Full resolution accumulates into the display receivers.
        let coarse = (self.settings.upsample != Upsample::Full).then_some(self.settings.coarse_receivers);
        let placed_coarse = coarse.map(|source| (&mut self.coarse, source));
        self.receivers.place(queue, &view, &mut self.display, placed_coarse);
        let command_buffer = scoped(device, "encoding the frame", || {
            let mut encoder = device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("renderer::frame") });
            let scene = ScenePasses {
                skinning: &self.skinning,
                geometry: &self.scene.geometry,
                receivers: &self.receivers,
                materials: &self.scene.materials,
                coarse,
            };
            let frame = AccumulationFrame {
                coarse: &self.coarse,
                display: &self.display,
                proxies: &pose.proxies,
                planes: &self.scene.planes,
                composite: CompositeFrame {
                    view: &view,
                    environment: &self.scene.environment,
                    sh: &self.background_sh,
                    settings: &self.settings.composite(),
                    targets: &self.output,
                },
            };
            let mut rec = Recorder { device, queue, encoder: &mut encoder, timer: &mut self.timer };
            encode_frame(&mut rec, Some(&scene), &mut self.accumulation, &frame, Through::FinalImage)?;
            self.timer.resolve(&mut encoder);
            Ok(encoder.finish())
        })?;
        queue.submit([command_buffer]);
        self.captured = self.accumulation.captures();
        if let Some(times) = self.timer.try_read_ms(device) {
            self.timings = times;
        }
        self.frame += 1;
        Ok(FrameStats {
            frame: self.frame,
            cpu_ms: start.elapsed().as_secs_f64() * 1e3,
            proxies: pose.proxies.len(),
            display_size: self.settings.size(),
            receiver_size: self.coarse.size,
        })
    }

    /// The receiver samples the latest frame shaded, per level of the adaptive pyramid (the
    /// receiver buffer alone under uniform sampling), read back from the GPU (blocking): the
    /// device-independent cost of a frame's accumulation.
    ///
    /// # Errors
    /// [`OutputError::Readback`] when mapping fails.
    pub fn samples_shaded(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<crate::accumulate::SamplesShaded, OutputError> {
        self.accumulation.samples_shaded(device, queue)
    }

    /// Which images the following frames write besides the final one ([`Capture`]): the EXR
    /// layers ([`Self::read_layers`]) under [`Capture::Layers`], also every intermediate
    /// [`Self::buffers`] lists under [`Capture::All`]. Off by default, so that a normal frame
    /// writes only the final image; the inspector asks for what it shows or reads, headless
    /// renders for the EXR layers.
    pub fn set_capture(&mut self, capture: Capture) {
        self.accumulation.set_capture(capture);
    }

    /// What the latest frame captured ([`Self::set_capture`]).
    #[must_use]
    pub fn captured(&self) -> Capture {
        self.captured
    }

    /// Per-pass GPU milliseconds of the latest frame whose timestamps have arrived (passes
    /// with the same label summed); empty without `TIMESTAMP_QUERY`.
    #[must_use]
    pub fn timings(&self) -> Vec<(String, f64)> {
        self.timings.clone()
    }

    /// How many GPU passes the latest frame submitted ([`PassTimer::frame_passes`]).
    #[must_use]
    pub fn frame_passes(&self) -> usize {
        self.timer.frame_passes()
    }

    /// Blocks until the latest submitted frame's timestamps are read, and returns them
    /// (for benchmarks and headless runs).
    pub fn wait_timings(&mut self, device: &wgpu::Device) -> Vec<(String, f64)> {
        self.timings = self.timer.read_ms(device);
        self.timings.clone()
    }

    /// The tone-mapped sRGB result (an `Rgba8UnormSrgb` view), for egui.
    #[must_use]
    pub fn final_view(&self) -> &wgpu::TextureView {
        &self.output.display_view
    }

    /// The texture behind [`Self::final_view`].
    #[must_use]
    pub fn final_texture(&self) -> &wgpu::Texture {
        &self.output.display
    }

    /// Every intermediate image of the frame, for the inspector: receivers, the
    /// accumulation's buffers, and the outputs. All but the receivers and the final image
    /// hold the latest captured frame's ([`Self::set_capture`]).
    #[must_use]
    pub fn buffers(&self) -> Vec<NamedBuffer> {
        let mut out = Vec::from(self.display.named());
        if self.settings.upsample != Upsample::Full {
            out.extend(self.coarse.named());
        }
        out.extend(self.display.named_albedo());
        out.extend(self.accumulation.buffers());
        out.extend(self.output.named());
        out
    }

    /// Bytes of GPU memory this renderer holds in textures and buffers.
    ///
    /// The accumulation's textures are counted through its [`ProxyAccumulation::buffers`];
    /// its few uniform, table and proxy buffers are not visible from here.
    #[must_use]
    pub fn gpu_bytes(&self) -> u64 {
        let accumulation: u64 =
            self.accumulation.buffers().iter().map(|b| gpu::texture_bytes(&b.texture)).sum();
        self.timer.gpu_bytes()
            + self.scene.geometry.gpu_bytes()
            + self.scene.materials.gpu_bytes()
            + self.scene.environment.gpu_bytes()
            + self.receivers.gpu_bytes()
            + self.display.gpu_bytes()
            + self.coarse.gpu_bytes()
            + self.output.gpu_bytes()
            + accumulation
            + self.accumulation.pyramid.gpu_bytes()
    }

    /// Reads the latest frame back as the layers of an EXR (row 0 at the top; direct,
    /// indirect, irradiance, position and normal zero on the background).
    ///
    /// # Errors
    /// [`OutputError::NotCaptured`] when the latest frame was not captured
    /// ([`Self::set_capture`]), [`OutputError::Readback`] when mapping fails.
    pub fn read_layers(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<FrameLayers, OutputError> {
        if !self.captured.layers() {
            return Err(OutputError::NotCaptured);
        }
        let outputs = self.accumulation.outputs();
        let beauty = readback::read_rgba32f(device, queue, &self.output.beauty, "the beauty")?;
        let position = readback::read_rgba32f(device, queue, &self.display.position, "the positions")?;
        let normal_depth = readback::read_rgba32f(device, queue, &self.display.normal_depth, "the normals")?;
        let direct = readback::read_rgb32f(device, queue, outputs.direct.texture(), "the direct light")?;
        let indirect =
            readback::read_rgb32f(device, queue, outputs.indirect.texture(), "the indirect light")?;
        let size = self.settings.size();
        let mut layers = FrameLayers::zeroed(size.x, size.y);
        for i in 0..layers.pixel_count() {
            layers.beauty[i] = beauty[i].truncate();
            if position[i].w > 0.5 {
                layers.alpha[i] = 1.0;
                layers.position[i] = position[i].truncate();
                layers.normal[i] = normal_depth[i].truncate();
                layers.direct[i] = direct[i];
                layers.indirect[i] = indirect[i];
                layers.irradiance[i] = direct[i] + indirect[i];
            }
        }
        Ok(layers)
    }

    /// The latest frame's tone-mapped sRGB image: `width * height * 4` bytes, RGBA, row 0
    /// at the top.
    ///
    /// # Errors
    /// [`OutputError::Readback`] when mapping fails.
    pub fn read_rgba8(&self, device: &wgpu::Device, queue: &wgpu::Queue) -> Result<Vec<u8>, OutputError> {
        readback::read_texture_bytes(device, queue, &self.output.display, "the final image")
    }

    /// The skinned world-space positions of the latest frame, one per vertex of the
    /// scene's meshes in order (for tests against the CPU skinning).
    ///
    /// # Errors
    /// [`OutputError::Readback`] when mapping fails.
    pub fn read_skinned_positions(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<Vec<Vec3>, OutputError> {
        let bytes =
            readback::read_buffer(device, queue, &self.scene.geometry.positions, "skinned positions")?;
        let all: Vec<[f32; 4]> = bytemuck::pod_collect_to_vec(&bytes);
        Ok(all
            .iter()
            .take(self.scene.geometry.vertex_count as usize)
            .map(|p| Vec3::new(p[0], p[1], p[2]))
            .collect())
    }

    /// The display-resolution receiver targets (for tests and the inspector's probe).
    #[must_use]
    pub fn display_receivers(&self) -> &ReceiverTargets {
        &self.display
    }

    /// The receiver-buffer targets.
    #[must_use]
    pub fn coarse_receivers(&self) -> &ReceiverTargets {
        &self.coarse
    }

    /// The current settings.
    #[must_use]
    pub fn settings(&self) -> &RenderSettings {
        &self.settings
    }

    /// The lighting the passes shade with: the scene's SH radiance with the settings'
    /// intensity and rotation applied.
    #[must_use]
    pub fn lighting(&self) -> &Lighting {
        &self.lighting
    }

    /// The scene's planes, the ground the shadowed bounce's proxies are shadowed by.
    #[must_use]
    pub fn blocking_planes(&self) -> &[BlockingPlane] {
        &self.scene.planes
    }
}

/// The settings [`lighting`] reads: it is made again exactly when one of them changes.
#[derive(PartialEq)]
struct LightingKey {
    env_intensity: f32,
    env_rotation_deg: f32,
    sun: proxygi_core::sun::SunModel,
    transfer: TransferModel,
    ground: GroundModel,
    indirect_on: bool,
}

impl LightingKey {
    fn of(settings: &RenderSettings) -> Self {
        Self {
            env_intensity: settings.env_intensity,
            env_rotation_deg: settings.env_rotation_deg,
            sun: settings.params.sun,
            transfer: settings.params.transfer,
            ground: settings.params.ground,
            indirect_on: settings.params.indirect != proxygi_core::IndirectOperator::Off,
        }
    }
}

/// The lighting the accumulation shades with: the scene's SH radiance, sun and exact
/// transfer, scaled by the settings' intensity and turned by their extra rotation about +Y,
/// each used as `settings.params` asks; and the environment's SH radiance so scaled and turned
/// (the background without an image).
fn lighting(scene: &SceneResources, settings: &RenderSettings) -> (Lighting, [Vec3; 16]) {
    let mut out = scene.sh.map(|c| c * settings.env_intensity);
    let mut sun = scene.sun.map(|sun| sun.scaled(settings.env_intensity));
    let turn = DMat3::from_rotation_y(f64::from(settings.env_rotation_deg).to_radians());
    if settings.env_rotation_deg != 0.0 {
        let rotation = ShRotation::new(4, turn);
        for channel in 0..3 {
            let rotated = rotation.apply16(&out.map(|c| c[channel]));
            for (c, r) in out.iter_mut().zip(rotated) {
                c[channel] = r;
            }
        }
        sun = sun.map(|sun| sun.rotated(turn));
    }
    let ground = scene.ground.filter(|_| settings.params.ground == GroundModel::Reflecting);
    let turned = scene.light_samples.as_ref().map(|samples| -> Arc<Vec<(DVec3, DVec3)>> {
        if settings.env_rotation_deg == 0.0 {
            samples.clone()
        } else {
            Arc::new(samples.iter().map(|&(d, p)| (turn * d, p)).collect())
        }
    });
    let light = ground.map(|g| {
        g.light(turned.as_ref().map_or_else(
            || g.irradiance_from_sh(&out),
            |samples| g.irradiance_from_samples(samples) * settings.env_intensity,
        ))
    });
    let lit = (settings.params.transfer == TransferModel::Exact)
        .then(|| {
            let samples = turned.as_ref()?;
            let make = || {
                let above = ground.map(|g| g.samples_above(samples));
                Arc::new(LitCosine::from_samples(above.as_deref().unwrap_or(samples)))
            };
            let lit = if settings.env_rotation_deg == 0.0 {
                scene.lit_cosine[usize::from(ground.is_some())].get_or_init(make).clone()
            } else {
                make()
            };
            Some(Arc::new(lit.scaled(f64::from(settings.env_intensity))))
        })
        .flatten();
    (Lighting::of_environment(out, sun.as_ref(), lit, &settings.params, light), out)
}

/// Uploads geometry, materials and the environment of `scene`.
fn upload_scene(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    skinning: &SkinningPass,
    receivers: &ReceiverPass,
    scene: &Scene,
) -> Result<SceneResources, RenderError> {
    let geometry = skinning.upload(device, &scene.meshes)?;
    let materials = receivers.upload_materials(device, queue, &scene.meshes);
    let environment = EnvironmentTexture::new(device, queue, &scene.environment);
    Ok(SceneResources {
        geometry,
        materials,
        environment,
        sh: scene.environment.sh,
        sun: scene.environment.sun,
        light_samples: scene.environment.light_samples().map(Arc::new),
        lit_cosine: [OnceLock::new(), OnceLock::new()],
        planes: scene.blocking_planes(),
        ground: scene.ground_plane(),
    })
}

/// Checks a device created elsewhere (by eframe) for the features and limits.
fn check_device(device: &wgpu::Device) -> Result<(), RenderError> {
    let missing = gpu::missing_requirements(device.features(), &device.limits());
    if missing.is_empty() {
        Ok(())
    } else {
        Err(RenderError::Gpu(gpu::GpuError::Unsupported {
            adapter: "the given device".to_owned(),
            missing: missing.join(", "),
        }))
    }
}
