//! Proxy accumulation: steps 2-8 of PG07 section 4 (docs/method.md section 8), from the receiver buffers to the final
//! image at display resolution.
//!
//! ```text
//!  receivers (coarse)  proxies
//!        |                |
//!        +--> shadow_splat ----> sum_i O_i^log (4 x Rgba32Float)      PG07 eq. 4, 8, sec. 4.1
//!        +--> indirect_splat --> sum_i rho_i/pi I_i.H(N), omega_p      PG07 eq. 13-17
//!                 coarse_shade (compute) -> per texel one CoarseSample:   PG07 eq. 4, 10, 12
//!                   O_p = exp*(sum), e = O_p T, xi_p, xi_p sum, N_p, z_p
//!  receivers (display) --> resolve (compute): eq. 11 weights, e interpolated, e . H(N),
//!                            composite -> final image (layers when captured)  sec. 4.2
//!                            |  unmatched pixels (list, indirect dispatch)
//!                            +--> reshade (compute): shade_point from scratch, composite
//! ```
//!
//! With [`Upsample::Full`] the proxies are accumulated at display resolution and the resolve
//! reads one sample per pixel (receiver scale 1). Intermediate images (the summed logs are
//! always drawn; `O_p`, the coarse and display-resolution layers, the weights) are written
//! only on captured frames ([`ProxyAccumulation::set_capture`]), so a normal frame pays
//! nothing for them. Every pass mirrors `proxygi_core::shader::shade_point`
//! (same coverage oracle, replacement rules, smoothly clamped tables and order of
//! operations), which the tests compare against texel by texel.
//!
//! Device requirements: `FLOAT32_BLENDABLE` (additive `Rgba32Float`) and 64 colour-attachment
//! bytes per sample (four `Rgba32Float` targets), as [`crate::gpu::required_limits`] asks.
//! Everything else is core WebGPU: compute passes with workgroup memory, storage buffers and
//! atomics (the fallback list), `rgba32float` and `r32float` write-only storage textures (at
//! most four per stage, the default limit), indirect dispatch (the reshade), and
//! pipeline-overridable constants ([`crate::overrides`]: each pass's pipelines are built on
//! first use per [`crate::overrides::Specialization`]).
//!
//! The passes run in the order [`crate::frame::encode_frame`] lists them.

mod bounding_mesh;
pub(crate) mod exponentiate;
mod fullscreen;
pub(crate) mod gpu_data;
pub(crate) mod gpu_tables;
pub(crate) mod indirect_splat;
pub(crate) mod pyramid;
pub(crate) mod resolve;
pub(crate) mod shader;
pub(crate) mod shadow_splat;
pub(crate) mod splat;
mod target;
pub(crate) mod tiled;

use glam::UVec2;
use proxygi_core::bounce::BlockingPlane;
use proxygi_core::shader::Lighting;
use proxygi_core::{Proxy, ShadeParams, ShadingTables};

use crate::bindings::textures_bind_group;
use crate::buffers::{self, NamedBuffer};
use crate::composite::CompositeFrame;
use crate::error::{FrameError, OutputError, RenderError};
use crate::frame::{encode_frame, Recorder, Through};
use crate::receivers::ReceiverTargets;
use crate::shading_inputs::ShadingInputs;
use crate::timing::PassTimer;
use exponentiate::{CoarseShade, Exponentiate};
pub use gpu_data::GpuCoarseSample;
use gpu_data::GpuParams;
use indirect_splat::IndirectSplat;
use resolve::Resolve;
use shadow_splat::ShadowSplat;
pub(crate) use splat::SplatFrame;
use splat::SplatMesh;
use target::Target;
pub(crate) use tiled::Intermediates;
use tiled::TiledAccumulation;

pub use crate::settings::{Accumulation, AccumulationMode, Fallback, Sampling, Upsample};
use pyramid::Pyramid;
pub use pyramid::SamplesShaded;

/// One frame's inputs.
#[derive(Clone, Copy)]
pub struct AccumulationFrame<'a> {
    /// Receivers at receiver-buffer resolution (unused with [`Upsample::Full`]).
    pub coarse: &'a ReceiverTargets,
    /// Receivers at display resolution.
    pub display: &'a ReceiverTargets,
    /// The proxies, world space.
    pub proxies: &'a [Proxy],
    /// The ground that shadows what the proxies re-radiate under `Bounce::Shadowed`
    /// (`Scene::blocking_planes`).
    pub planes: &'a [BlockingPlane],
    /// The final image's camera, environment, settings and targets.
    pub composite: CompositeFrame<'a>,
}

/// Which images a frame writes besides the final image.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Capture {
    /// The final image only (and the summed logs and indirect sums the raster splats draw
    /// anyway): a normal frame.
    #[default]
    Off,
    /// Also the display-resolution layers: the beauty, direct and indirect irradiance, the
    /// upsampling weights and fallback mask. They cost a few stores in the resolve; what the
    /// inspector's read-out of the final image and the EXR layers need.
    Layers,
    /// Also every intermediate at the accumulation resolution: `O_p`, the coarse direct,
    /// indirect and `xi_p`, the ground's shadow (the tiled path runs once per group of them).
    All,
}

impl Capture {
    /// Whether the display-resolution layers are written.
    #[must_use]
    pub fn layers(self) -> bool {
        self != Self::Off
    }

    /// Whether the accumulation-resolution intermediates are written.
    #[must_use]
    pub fn intermediates(self) -> bool {
        self == Self::All
    }
}

/// The display-resolution layers of the latest captured frame: `Rgba32Float`, irradiance in
/// `rgb` (the units of `proxygi_core::shader::PointShade`), `a` = 1 where a receiver exists.
#[derive(Clone, Copy, Debug)]
pub struct AccumulationOutputs<'a> {
    /// Shadowed direct irradiance `O_p . Ltilde(N)`.
    pub direct: &'a wgpu::TextureView,
    /// Indirect irradiance `xi_p sum_i rho_i/pi I_i . H(N)`.
    pub indirect: &'a wgpu::TextureView,
}

/// Textures at the accumulation resolution (receiver buffer, or display when full).
#[derive(Debug)]
pub(crate) struct AccumTargets {
    size: UVec2,
    /// One `GpuCoarseSample` per texel: what the resolve reads.
    pub samples: wgpu::Buffer,
    pub log_sh: [Target; 4],
    pub indirect_sum: Target,
    pub indirect_extras: Target,
    pub occlusion: [Target; 4],
    pub direct: Target,
    pub indirect: Target,
    pub xi: Target,
}

/// The label of the coarse samples' buffer.
const COARSE_SAMPLES_LABEL: &str = "accumulate.coarse_samples";

impl AccumTargets {
    fn new(device: &wgpu::Device, size: UVec2) -> Self {
        // Storage textures too: the tiled accumulation writes them on demand.
        let four = |family: buffers::BufferFamily, format| {
            family.members().map(|id| Target::storage(device, id, size, format))
        };
        // Sized to fit one storage binding (`check_samples` refuses larger frames first).
        let stride = std::mem::size_of::<GpuCoarseSample>() as u64;
        let texels = (u64::from(size.x) * u64::from(size.y)).min(max_samples(device));
        let samples = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(COARSE_SAMPLES_LABEL),
            size: texels * stride,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        Self {
            size,
            samples,
            log_sh: four(buffers::LOG_SH, shadow_splat::FORMAT),
            indirect_sum: Target::storage(device, buffers::INDIRECT_SUM, size, indirect_splat::FORMAT),
            indirect_extras: Target::storage(
                device,
                buffers::INDIRECT_EXTRAS,
                size,
                indirect_splat::EXTRAS_FORMAT,
            ),
            occlusion: four(buffers::OCCLUSION, exponentiate::FORMAT),
            direct: Target::storage(device, buffers::SHADE_DIRECT, size, exponentiate::FORMAT),
            indirect: Target::storage(device, buffers::SHADE_INDIRECT, size, exponentiate::FORMAT),
            xi: Target::storage(device, buffers::XI, size, exponentiate::XI_FORMAT),
        }
    }

    /// The textures `group` of the tiled accumulation writes, in the order of its bindings.
    pub fn intermediates(&self, group: Intermediates) -> Vec<&Target> {
        match group {
            Intermediates::None => Vec::new(),
            Intermediates::LogSh => self.log_sh.iter().collect(),
            Intermediates::Occlusion => self.occlusion.iter().collect(),
            Intermediates::Shading => vec![&self.indirect_sum, &self.direct, &self.indirect, &self.xi],
            Intermediates::Extras => vec![&self.indirect_extras],
        }
    }

    /// Every texture, in the order the inspector lists them.
    fn all(&self) -> impl Iterator<Item = &Target> {
        self.log_sh.iter().chain([&self.indirect_sum, &self.indirect_extras]).chain(&self.occlusion).chain([
            &self.direct,
            &self.indirect,
            &self.xi,
        ])
    }

    /// [`FrameError::TooManySamples`] when the coarse samples of this size do not fit one
    /// storage binding of `device`.
    fn check_samples(&self, device: &wgpu::Device) -> Result<(), FrameError> {
        let (texels, max) = (u64::from(self.size.x) * u64::from(self.size.y), max_samples(device));
        if texels > max {
            return Err(FrameError::TooManySamples { texels, max });
        }
        Ok(())
    }
}

/// The coarse samples one storage binding of `device` holds.
pub(crate) fn max_samples(device: &wgpu::Device) -> u64 {
    let limits = device.limits();
    limits.max_storage_buffer_binding_size.min(limits.max_buffer_size)
        / std::mem::size_of::<GpuCoarseSample>() as u64
}

/// Textures at display resolution: the captured layers and weights, the fallback list.
#[derive(Debug)]
pub(crate) struct DisplayTargets {
    size: UVec2,
    pub direct: Target,
    pub indirect: Target,
    pub weights: Target,
    pub mask: Target,
    pub fallback_list: wgpu::Buffer,
}

impl DisplayTargets {
    fn new(device: &wgpu::Device, size: UVec2) -> Self {
        Self {
            size,
            direct: Target::storage(device, buffers::UPSAMPLED_DIRECT, size, resolve::FORMAT),
            indirect: Target::storage(device, buffers::UPSAMPLED_INDIRECT, size, resolve::FORMAT),
            weights: Target::storage(device, buffers::UPSAMPLE_WEIGHTS, size, resolve::FORMAT),
            mask: Target::storage(device, buffers::UPSAMPLE_FALLBACK, size, resolve::MASK_FORMAT),
            fallback_list: resolve::fallback_list(device, u64::from(size.x) * u64::from(size.y)),
        }
    }
}

/// The accumulation passes, their targets and their uniforms (what
/// [`crate::frame::encode_frame`] runs after the receivers).
#[derive(Debug)]
pub struct ProxyAccumulation {
    pub(crate) inputs: ShadingInputs,
    receivers_layout: wgpu::BindGroupLayout,
    pub(crate) mesh: SplatMesh,
    pub(crate) shadow_splat: ShadowSplat,
    pub(crate) indirect_splat: IndirectSplat,
    pub(crate) exponentiate: Exponentiate,
    pub(crate) coarse_shade: CoarseShade,
    pub(crate) tiled: TiledAccumulation,
    pub(crate) resolve: Resolve,
    /// The adaptive pyramid's finer levels ([`Sampling::Adaptive`]).
    pub(crate) pyramid: Pyramid,
    pub(crate) params: ShadeParams,
    pub(crate) mode: AccumulationMode,
    pub(crate) accum: AccumTargets,
    pub(crate) display: DisplayTargets,
    /// Which images frames write besides the final one ([`Self::set_capture`]).
    pub(crate) capture: Capture,
    receiver_size: UVec2,
    display_size: UVec2,
    /// Display pixels per receiver texel of the latest frame.
    receiver_scale: u32,
}

impl ProxyAccumulation {
    /// Builds the pipelines and uploads `tables` (the unclamped tables of
    /// `proxygi_tables::generate`; they are smoothly clamped here for the parameters given to
    /// [`Self::set_params`], default [`ShadeParams`] until then). Until [`Self::set_params`]
    /// the lighting is zero; until [`Self::resize`] or the first [`Self::encode`] the targets
    /// are 1 x 1.
    #[must_use]
    pub fn new(device: &wgpu::Device, queue: &wgpu::Queue, tables: &ShadingTables) -> Self {
        let params = ShadeParams::default();
        let mode = AccumulationMode::default();
        let inputs = ShadingInputs::new(device, queue, tables, &params);
        let globals_layout = inputs.layout();
        let receivers_layout = splat::receivers_layout().create(device);
        let splat_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("splat::pipeline_layout"),
            bind_group_layouts: &[Some(globals_layout), Some(&receivers_layout)],
            immediate_size: 0,
        });
        let one = UVec2::ONE;
        Self {
            shadow_splat: ShadowSplat::new(device, &splat_layout),
            indirect_splat: IndirectSplat::new(device, &splat_layout),
            exponentiate: Exponentiate::new(device, globals_layout),
            coarse_shade: CoarseShade::new(device, globals_layout),
            tiled: TiledAccumulation::new(device, globals_layout),
            resolve: Resolve::new(device, globals_layout),
            pyramid: Pyramid::new(device, globals_layout),
            mesh: SplatMesh::new(device),
            inputs,
            receivers_layout,
            params,
            mode,
            accum: AccumTargets::new(device, one),
            display: DisplayTargets::new(device, one),
            capture: Capture::Off,
            receiver_size: one,
            display_size: one,
            receiver_scale: 1,
        }
    }

    /// Sets the technique's parameters, the lighting and the upsampling mode. Re-uploads the
    /// tables only when `eta_shadow`, `eta_indirect` or `smooth_clamp` changed, and
    /// reallocates targets only when switching to or from [`Upsample::Full`].
    pub fn set_params(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        params: &ShadeParams,
        lighting: &Lighting,
        mode: &AccumulationMode,
    ) {
        self.inputs.set_params(device, queue, params, lighting);
        // The pipelines sample the exact transfer's table only where the lighting made one.
        self.params = ShadeParams { transfer: lighting.transfer(), ..*params };
        self.mode = *mode;
        self.allocate(device);
    }

    /// Sizes the targets for a receiver buffer of `receiver_size` and a display of
    /// `display_size` texels, reallocating only what depends on a size that changed.
    pub fn resize(&mut self, device: &wgpu::Device, receiver_size: UVec2, display_size: UVec2) {
        self.receiver_size = receiver_size.max(UVec2::ONE);
        self.display_size = display_size.max(UVec2::ONE);
        self.allocate(device);
    }

    /// (Re)allocates whatever does not match the sizes and mode.
    fn allocate(&mut self, device: &wgpu::Device) {
        let full = self.mode.upsample == Upsample::Full;
        let accum_size = if full { self.display_size } else { self.receiver_size };
        if self.accum.size != accum_size {
            self.accum = AccumTargets::new(device, accum_size);
        }
        if self.display.size != self.display_size {
            self.display = DisplayTargets::new(device, self.display_size);
        }
    }

    /// Which images the following frames write besides the final one ([`Capture`]); off by
    /// default. [`Self::outputs`] and [`Self::buffers`] hold the latest captured frame's.
    pub fn set_capture(&mut self, capture: Capture) {
        self.capture = capture;
    }

    /// What frames capture ([`Self::set_capture`]).
    #[must_use]
    pub fn captures(&self) -> Capture {
        self.capture
    }

    /// The tables currently on the GPU (smoothly clamped for the current parameters): the
    /// ones a CPU reference must shade with to match the passes.
    #[must_use]
    pub fn shading_tables(&self) -> &ShadingTables {
        self.inputs.shading_tables()
    }

    /// How many times the tables were uploaded since [`Self::new`] (1 plus one per change of
    /// `eta_shadow`, `eta_indirect` or `smooth_clamp`).
    #[must_use]
    pub fn table_uploads(&self) -> u32 {
        self.inputs.table_uploads()
    }

    /// Encodes the frame's passes from the receivers on ([`crate::frame::encode_frame`]).
    /// Reallocates the targets first when the frame's receivers differ in size from those
    /// given to [`Self::resize`].
    ///
    /// # Errors
    /// [`FrameError::TooManyProxies`] when the proxies do not fit one storage binding;
    /// [`FrameError::TooManySamples`] when the coarse samples do not.
    pub fn encode(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        frame: &AccumulationFrame<'_>,
        timer: &mut PassTimer,
    ) -> Result<(), RenderError> {
        let mut rec = Recorder { device, queue, encoder, timer };
        encode_frame(&mut rec, None, self, frame, Through::FinalImage)?;
        Ok(())
    }

    /// The accumulation passes only: everything [`Self::encode`] encodes before the
    /// display-resolution resolve (the raster splats, exponentiation and coarse shading, or the
    /// tiled pass), into the coarse samples. For benchmarks of the accumulation alone; returns
    /// the receivers accumulated into.
    ///
    /// # Errors
    /// As [`Self::encode`].
    pub fn encode_coarse<'a>(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        frame: &AccumulationFrame<'a>,
        timer: &mut PassTimer,
    ) -> Result<&'a ReceiverTargets, RenderError> {
        let mut rec = Recorder { device, queue, encoder, timer };
        Ok(encode_frame(&mut rec, None, self, frame, Through::CoarseSamples)?)
    }

    /// Readies a frame: sizes the targets for its receivers, uploads its proxies and writes
    /// the parameters of group 0. Returns the receivers accumulated into (the receiver
    /// buffer, or the display's with [`Upsample::Full`]) and the proxy count.
    pub(crate) fn prepare<'a>(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        frame: &AccumulationFrame<'a>,
    ) -> Result<(&'a ReceiverTargets, u32), FrameError> {
        if frame.coarse.size != self.receiver_size || frame.display.size != self.display_size {
            self.resize(device, frame.coarse.size, frame.display.size);
        }
        self.accum.check_samples(device)?;
        let full = self.mode.upsample == Upsample::Full;
        let scale = if full { 1 } else { (frame.coarse.scale / frame.display.scale).max(1) };
        self.receiver_scale = scale;
        let adaptive = self.mode.sampling == Sampling::Adaptive && !full;
        self.pyramid.allocate(device, adaptive.then_some((frame.display.size, scale)))?;
        let count = self.inputs.upload_proxies(device, queue, frame.proxies, frame.planes)?;
        let receivers = if full { frame.display } else { frame.coarse };
        if self.pyramid.active() {
            self.pyramid.write_levels(queue, receivers, self.mode.refine_tolerance);
        }
        let gpu_params = GpuParams::new(
            &self.params,
            &self.mode,
            receivers.clip_from_world,
            (count, self.inputs.far_cluster_count()),
            scale,
            receivers.sample_offset,
        );
        self.inputs.write_params(queue, &gpu_params);
        Ok((receivers, count))
    }

    /// The splats' group 1: the position and normal-depth of `receivers`.
    pub(crate) fn splat_receivers(
        &self,
        device: &wgpu::Device,
        receivers: &ReceiverTargets,
    ) -> wgpu::BindGroup {
        textures_bind_group(
            device,
            "splat::receivers",
            &self.receivers_layout,
            &[&receivers.position_view, &receivers.normal_depth_view],
        )
    }

    /// The coarse samples of the latest frame (`GpuCoarseSample` per accumulation texel,
    /// `y * width + x`), read back (blocking).
    ///
    /// # Errors
    /// [`OutputError::Readback`] when mapping fails.
    pub fn read_coarse_samples(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<Vec<GpuCoarseSample>, OutputError> {
        let bytes = crate::readback::read_buffer(device, queue, &self.accum.samples, "the coarse samples")?;
        Ok(bytemuck::pod_collect_to_vec(&bytes))
    }

    /// The receiver samples the latest frame shaded, per level of the pyramid (one level under
    /// uniform sampling), read back (blocking).
    ///
    /// # Errors
    /// [`OutputError::Readback`] when mapping fails.
    pub fn samples_shaded(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<SamplesShaded, OutputError> {
        let full = self.mode.upsample == Upsample::Full;
        let (scale, size) =
            if full { (1, self.display_size) } else { (self.receiver_scale, self.receiver_size) };
        self.pyramid.samples_shaded(device, queue, (scale, u64::from(size.x) * u64::from(size.y)))
    }

    /// The display-resolution direct and indirect irradiance of the latest captured frame.
    #[must_use]
    pub fn outputs(&self) -> AccumulationOutputs<'_> {
        AccumulationOutputs { direct: &self.display.direct.view, indirect: &self.display.indirect.view }
    }

    /// Every intermediate texture, for the inspector: the latest captured frame's
    /// ([`Self::set_capture`]).
    #[must_use]
    pub fn buffers(&self) -> Vec<NamedBuffer> {
        let (d, p) = (&self.display, &self.pyramid);
        self.accum
            .all()
            .chain([&d.direct, &d.indirect, &d.weights, &d.mask, &p.level_image, &p.refined_image])
            .map(Target::named)
            .collect()
    }
}
