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
//! pipeline-overridable constants (one pipeline per indirect operator).

mod bounding_mesh;
mod exponentiate;
mod fullscreen;
pub(crate) mod gpu_data;
pub(crate) mod gpu_tables;
mod indirect_splat;
mod resolve;
pub(crate) mod shader;
mod shadow_splat;
mod splat;
mod target;
mod tiled;
pub(crate) mod variants;

use glam::UVec2;
use proxygi_core::bounce::BlockingPlane;
use proxygi_core::shader::Lighting;
use proxygi_core::{Proxy, ShadeParams, ShadingTables};

use crate::bindings::{textures_bind_group, textures_layout};
use crate::buffers::{BufferKind, NamedBuffer};
use crate::composite::CompositeFrame;
use crate::error::RenderError;
use crate::receivers::ReceiverTargets;
use crate::shading_inputs::ShadingInputs;
use crate::timing::PassTimer;
use exponentiate::{CoarseShadeFrame, Exponentiate};
pub use gpu_data::GpuCoarseSample;
use gpu_data::GpuParams;
use indirect_splat::IndirectSplat;
use resolve::{Resolve, ResolveFrame};
use shadow_splat::ShadowSplat;
use splat::{SplatFrame, SplatMesh};
use target::Target;
use tiled::{IntermediateTargets, Intermediates, TiledAccumulation, TiledInputs};
use variants::ShaderVariant;

pub use crate::settings::{Accumulation, AccumulationMode, Fallback, Upsample};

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
struct AccumTargets {
    size: UVec2,
    /// One `GpuCoarseSample` per texel: what the resolve reads.
    samples: wgpu::Buffer,
    log_sh: [Target; 4],
    indirect_sum: Target,
    occlusion: [Target; 4],
    direct: Target,
    indirect: Target,
    xi: Target,
}

impl AccumTargets {
    fn new(device: &wgpu::Device, size: UVec2) -> Self {
        // Storage textures too: the tiled accumulation writes them on demand.
        let four = |name: &str, format| {
            std::array::from_fn(|i| Target::storage(device, &format!("accumulate.{name}.{i}"), size, format))
        };
        // Sized to fit one storage binding (`check_samples` refuses larger frames first).
        let stride = std::mem::size_of::<GpuCoarseSample>() as u64;
        let texels = (u64::from(size.x) * u64::from(size.y)).min(max_samples(device));
        let samples = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("accumulate.coarse_samples"),
            size: texels * stride,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        Self {
            size,
            samples,
            log_sh: four("log_sh", shadow_splat::FORMAT),
            indirect_sum: Target::storage(device, "accumulate.indirect_sum", size, indirect_splat::FORMAT),
            occlusion: four("occlusion", exponentiate::FORMAT),
            direct: Target::storage(device, "accumulate.shade.direct", size, exponentiate::FORMAT),
            indirect: Target::storage(device, "accumulate.shade.indirect", size, exponentiate::FORMAT),
            xi: Target::storage(device, "accumulate.xi", size, exponentiate::XI_FORMAT),
        }
    }

    /// [`RenderError::TooManySamples`] when the coarse samples of this size do not fit one
    /// storage binding of `device`.
    fn check_samples(&self, device: &wgpu::Device) -> Result<(), RenderError> {
        let (texels, max) = (u64::from(self.size.x) * u64::from(self.size.y), max_samples(device));
        if texels > max {
            return Err(RenderError::TooManySamples { texels, max });
        }
        Ok(())
    }
}

/// The coarse samples one storage binding of `device` holds.
fn max_samples(device: &wgpu::Device) -> u64 {
    let limits = device.limits();
    limits.max_storage_buffer_binding_size.min(limits.max_buffer_size)
        / std::mem::size_of::<GpuCoarseSample>() as u64
}

/// Textures at display resolution: the captured layers and weights, the fallback list.
#[derive(Debug)]
struct DisplayTargets {
    size: UVec2,
    direct: Target,
    indirect: Target,
    weights: Target,
    mask: Target,
    fallback_list: wgpu::Buffer,
}

impl DisplayTargets {
    fn new(device: &wgpu::Device, size: UVec2) -> Self {
        Self {
            size,
            direct: Target::storage(device, "accumulate.upsampled.direct", size, resolve::FORMAT),
            indirect: Target::storage(device, "accumulate.upsampled.indirect", size, resolve::FORMAT),
            weights: Target::storage(device, "accumulate.upsample.weights", size, resolve::FORMAT),
            mask: Target::storage(device, "accumulate.upsample.fallback", size, resolve::MASK_FORMAT),
            fallback_list: resolve::fallback_list(device, u64::from(size.x) * u64::from(size.y)),
        }
    }
}

/// The accumulation passes, their targets and their uniforms.
#[derive(Debug)]
pub struct ProxyAccumulation {
    inputs: ShadingInputs,
    receivers_layout: wgpu::BindGroupLayout,
    mesh: SplatMesh,
    shadow_splat: ShadowSplat,
    indirect_splat: IndirectSplat,
    exponentiate: Exponentiate,
    tiled: TiledAccumulation,
    resolve: Resolve,
    params: ShadeParams,
    mode: AccumulationMode,
    accum: AccumTargets,
    display: DisplayTargets,
    /// Whether frames write the intermediate images ([`Self::set_capture`]).
    capture: bool,
    receiver_size: UVec2,
    display_size: UVec2,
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
        let receivers_layout = textures_layout(device, "splat::receivers_layout", 2);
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
            tiled: TiledAccumulation::new(device, globals_layout),
            resolve: Resolve::new(device, globals_layout),
            mesh: SplatMesh::new(device),
            inputs,
            receivers_layout,
            params,
            mode,
            accum: AccumTargets::new(device, one),
            display: DisplayTargets::new(device, one),
            capture: false,
            receiver_size: one,
            display_size: one,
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

    /// Whether the following frames also write every intermediate image: the summed logs
    /// and indirect sums (which the raster splats draw anyway), `O_p`, the coarse and
    /// display-resolution direct and indirect, `xi_p`, the upsampling weights and fallback
    /// mask, the beauty. Off by default: a normal frame writes only the coarse samples and
    /// the final image. [`Self::outputs`] and [`Self::buffers`] hold the latest captured
    /// frame's.
    pub fn set_capture(&mut self, capture: bool) {
        self.capture = capture;
    }

    /// Whether frames are captured ([`Self::set_capture`]).
    #[must_use]
    pub fn captures(&self) -> bool {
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

    /// Encodes the frame's passes. Reallocates the targets first when the frame's receivers
    /// differ in size from those given to [`Self::resize`].
    ///
    /// # Errors
    /// [`RenderError::TooManyProxies`] when the proxies do not fit one storage binding;
    /// [`RenderError::TooManySamples`] when the coarse samples do not.
    pub fn encode(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        frame: &AccumulationFrame<'_>,
        timer: &mut PassTimer,
    ) -> Result<(), RenderError> {
        let receivers = self.encode_coarse(device, queue, encoder, frame, timer)?;
        let (accum, display) = (&self.accum, &self.display);
        self.resolve.encode(
            device,
            queue,
            encoder,
            timer,
            self.inputs.bind_group(),
            &ResolveFrame {
                samples: &accum.samples,
                coarse: receivers,
                display: frame.display,
                composite: &frame.composite,
                direct: &display.direct,
                indirect: &display.indirect,
                weights: &display.weights,
                mask: &display.mask,
                fallback_list: &display.fallback_list,
                fallback: self.mode.fallback,
                variant: ShaderVariant::of(&self.params),
                capture: self.capture,
            },
        );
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
        if frame.coarse.size != self.receiver_size || frame.display.size != self.display_size {
            self.resize(device, frame.coarse.size, frame.display.size);
        }
        self.accum.check_samples(device)?;
        let count = self.inputs.upload_proxies(device, queue, frame.proxies, frame.planes)?;
        let full = self.mode.upsample == Upsample::Full;
        let receivers = if full { frame.display } else { frame.coarse };
        let scale = if full { 1 } else { (frame.coarse.scale / frame.display.scale).max(1) };
        let gpu_params = GpuParams::new(
            &self.params,
            &self.mode,
            receivers.clip_from_world,
            count,
            scale,
            receivers.sample_offset,
        );
        self.inputs.write_params(queue, &gpu_params);
        match self.mode.accumulation {
            Accumulation::Raster => self.encode_raster(device, encoder, timer, receivers, count),
            Accumulation::Tiled => self.encode_tiled(device, encoder, timer, receivers),
        }
        Ok(receivers)
    }

    /// PG07 section 4's raster path into the coarse samples: shadow splat, indirect splat,
    /// then exponentiation and coarse shading.
    fn encode_raster(
        &mut self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        timer: &mut PassTimer,
        receivers: &ReceiverTargets,
        count: u32,
    ) {
        // As `shade_point`: the log is accumulated for xi even with shadows off.
        let log_needed = self.params.shadows || self.params.indirect != proxygi_core::IndirectOperator::Off;
        let splat_receivers = textures_bind_group(
            device,
            "splat::receivers",
            &self.receivers_layout,
            &[&receivers.position_view, &receivers.normal_depth_view],
        );
        let accum = &self.accum;
        let splats = |count| SplatFrame {
            globals: self.inputs.bind_group(),
            receivers: &splat_receivers,
            mesh: &self.mesh,
            proxies: self.inputs.proxy_buffer(),
            count,
        };
        self.shadow_splat.encode(encoder, timer, &splats(if log_needed { count } else { 0 }), &accum.log_sh);
        self.indirect_splat.encode(
            device,
            encoder,
            timer,
            &splats(count),
            &accum.indirect_sum,
            ShaderVariant::of(&self.params),
        );
        self.exponentiate.encode(
            device,
            encoder,
            timer,
            self.inputs.bind_group(),
            &CoarseShadeFrame {
                log_sh: &accum.log_sh,
                indirect_sum: &accum.indirect_sum,
                receivers,
                samples: &accum.samples,
                occlusion: &accum.occlusion,
                direct: &accum.direct,
                indirect: &accum.indirect,
                transfer: self.params.transfer,
                xi: &accum.xi,
                capture: self.capture,
            },
        );
    }

    /// The tiled compute accumulation into the coarse samples; a captured frame runs it once
    /// per group of intermediate textures (at most four storage textures per pass).
    fn encode_tiled(
        &mut self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        timer: &mut PassTimer,
        receivers: &ReceiverTargets,
    ) {
        let accum = &self.accum;
        let inputs = TiledInputs {
            globals: self.inputs.bind_group(),
            receivers,
            coarse_samples: &accum.samples,
            targets: IntermediateTargets {
                log_sh: &accum.log_sh,
                occlusion: &accum.occlusion,
                indirect_sum: &accum.indirect_sum,
                direct: &accum.direct,
                indirect: &accum.indirect,
                xi: &accum.xi,
            },
            variant: ShaderVariant::of(&self.params),
        };
        let groups: &[Intermediates] =
            if self.capture { &Intermediates::CAPTURED } else { &[Intermediates::None] };
        for &group in groups {
            self.tiled.encode(device, encoder, timer, &inputs, group);
        }
    }

    /// The coarse samples of the latest frame (`GpuCoarseSample` per accumulation texel,
    /// `y * width + x`), read back (blocking).
    ///
    /// # Errors
    /// [`RenderError::Readback`] when mapping fails.
    pub fn read_coarse_samples(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<Vec<GpuCoarseSample>, RenderError> {
        let bytes = crate::readback::read_buffer(device, queue, &self.accum.samples, "the coarse samples")?;
        Ok(bytemuck::pod_collect_to_vec(&bytes))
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
        let a = &self.accum;
        let mut out = Vec::new();
        for (i, t) in a.log_sh.iter().enumerate() {
            out.push(NamedBuffer::new(
                format!("accumulate.log_sh.{i}"),
                &t.texture,
                BufferKind::Sh16 { first_of_four: 4 * i as u32 },
                "accumulated log visibility sum_i O_i^log (PG07 eq. 4), four coefficients",
            ));
        }
        out.push(NamedBuffer::new(
            "accumulate.indirect_sum",
            &a.indirect_sum.texture,
            BufferKind::Rgb,
            "unnormalized indirect sum_i rho_i/pi I_i . H(N) (rgb) and omega_p = sum_i omega_i (a) (PG07 eq. 12)",
        ));
        for (i, t) in a.occlusion.iter().enumerate() {
            out.push(NamedBuffer::new(
                format!("accumulate.occlusion.{i}"),
                &t.texture,
                BufferKind::Sh16 { first_of_four: 4 * i as u32 },
                "O_p = exp*(sum_i O_i^log), HYB (PG07 eq. 4), four coefficients",
            ));
        }
        out.push(NamedBuffer::new(
            "accumulate.shade.direct",
            &a.direct.texture,
            BufferKind::Rgb,
            "direct irradiance O_p . Ltilde(N_p) at the accumulation resolution (PG07 eq. 10)",
        ));
        out.push(NamedBuffer::new(
            "accumulate.shade.indirect",
            &a.indirect.texture,
            BufferKind::Rgb,
            "indirect irradiance xi_p sum_i rho_i/pi I_i . H(N_p) at the accumulation resolution",
        ));
        out.push(NamedBuffer::new(
            "accumulate.xi",
            &a.xi.texture,
            BufferKind::Scalar,
            "overlap normalization xi_p = (1 - O_p)_0 / (omega_p / sqrt(4 pi)) (PG07 eq. 12)",
        ));
        {
            let d = &self.display;
            out.push(NamedBuffer::new(
                "accumulate.upsampled.direct",
                &d.direct.texture,
                BufferKind::Rgb,
                "direct irradiance at display resolution, e = O_p T upsampled and shaded with the display normal (PG07 sec. 4.2)",
            ));
            out.push(NamedBuffer::new(
                "accumulate.upsampled.indirect",
                &d.indirect.texture,
                BufferKind::Rgb,
                "indirect irradiance upsampled to display resolution (PG07 sec. 4.2)",
            ));
            out.push(NamedBuffer::new(
                "accumulate.upsample.weights",
                &d.weights.texture,
                BufferKind::Weights,
                "unnormalized upsampling weights of the 2x2 coarse block (PG07 eq. 11)",
            ));
            out.push(NamedBuffer::new(
                "accumulate.upsample.fallback",
                &d.mask.texture,
                BufferKind::Mask,
                "1 where no coarse sample matched and the fallback shaded the pixel (PG07 sec. 4.2)",
            ));
        }
        out
    }
}
