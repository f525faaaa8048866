//! Proxy accumulation: passes 2-8 of PG07 section 4 (NOTES.md section 3), from the receiver
//! buffers to display-resolution direct and indirect irradiance.
//!
//! ```text
//!  receivers (coarse)  proxies
//!        |                |
//!        +--> shadow_splat ----> sum_i O_i^log (4 x Rgba32Float)      PG07 eq. 4, 8, sec. 4.1
//!        +--> indirect_splat --> sum_i rho_i/pi I_i.H(N), omega_p      PG07 eq. 13-17
//!                 exponentiate -> O_p = exp*(sum) (4 x Rgba32Float)     PG07 eq. 4 (HYB)
//!                 coarse_shade (compute) -> O_p.Ltilde(N), xi_p, xi_p sum    PG07 eq. 10, 12
//!  receivers (display) --> upsample (compute) -> direct, indirect at display res  eq. 11
//!                            |  unmatched pixels (list, indirect dispatch)
//!                            +--> reshade (compute): shade_point from scratch   sec. 4.2
//! ```
//!
//! With [`Accumulation::Tiled`] the four passes from `shadow_splat` to `coarse_shade` are one
//! compute pass, `accumulate.tiled` (`tiled`): per 8 x 8 tile, the proxies culled against the
//! tile's receiver points, summed in registers, exponentiated and shaded, written once as
//! coarse samples, plus the [`Intermediates`] asked for.
//!
//! With [`Upsample::Full`] the proxies are accumulated at display resolution and the coarse
//! shading is the output (no upsampling). Every pass mirrors `proxygi_core::shader::shade_point`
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
pub(crate) mod shader;
mod shadow_splat;
mod splat;
mod target;
mod tiled;
mod upsample;
mod variants;

use glam::UVec2;
use proxygi_core::shader::Lighting;
use proxygi_core::{Proxy, ShadeParams, ShadingTables};
use thiserror::Error;

use crate::buffers::{BufferKind, NamedBuffer};
use crate::receivers::ReceiverTargets;
use crate::timing::PassTimer;
use exponentiate::{CoarseShadeTargets, Exponentiate};
use gpu_data::{GpuLighting, GpuParams, GpuProxy};
use gpu_tables::GpuShadingTables;
use indirect_splat::IndirectSplat;
use shadow_splat::ShadowSplat;
use splat::SplatMesh;
use target::{textures_bind_group, textures_layout, Target};
use upsample::{CoarseInputs, UpsampleTargets, Upsampler};

pub use gpu_data::GpuCoarseSample;
pub use tiled::Intermediates;
use tiled::{IntermediateTargets, TiledAccumulation, TiledInputs};

/// How the proxies are accumulated at the accumulation resolution.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Accumulation {
    /// PG07 section 4's raster splatting, the reference method: bounding meshes of the spheres
    /// of influence blended into four `Rgba32Float` targets, then exponentiation and coarse
    /// shading.
    #[default]
    Raster,
    /// The tiled compute accumulation (`accumulate.tiled`): per screen tile, the proxies
    /// culled against the tile's receivers, summed in registers, exponentiated and shaded in
    /// one pass that writes the coarse samples ([`ProxyAccumulation::coarse_samples_buffer`])
    /// and the textures of the selected [`Intermediates`] only.
    Tiled,
}

/// How the receiver-buffer results reach display resolution.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Upsample {
    /// PG07 eq. 11: bilinear, normal and depth weights; occlusion vectors interpolated and
    /// shaded with the display normal.
    #[default]
    Bilateral,
    /// Plain bilinear weights (the comparison of PG07 Fig. 7).
    Bilinear,
    /// No upsampling: accumulate and shade at display resolution.
    Full,
}

/// What display pixels without a matching coarse sample get (PG07 section 4.2). The
/// discriminants are the upsampling's WGSL constant `FALLBACK`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Fallback {
    /// Shade from scratch with the whole proxy list.
    #[default]
    Reshade = 0,
    /// Interpolate the shaded coarse results bilinearly instead of the vectors.
    InterpolateShaded = 1,
}

/// The upsampling mode and its constants.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AccumulationMode {
    /// Bilateral, bilinear or full resolution.
    pub upsample: Upsample,
    /// The fallback of unmatched display pixels.
    pub fallback: Fallback,
    /// `eps` of eq. 11's depth weight as a fraction of the display pixel's depth `z_p`.
    pub depth_epsilon: f32,
    /// A display pixel takes the fallback when its unnormalized weights (each in `[0, 1]`)
    /// sum below this.
    pub fallback_threshold: f32,
}

impl Default for AccumulationMode {
    fn default() -> Self {
        Self::new(Upsample::default(), Fallback::default())
    }
}

impl AccumulationMode {
    /// `upsample` and `fallback` with the default constants: `eps = 0.01 z_p` (a smooth
    /// surface's neighbouring samples differ by a few percent of the depth even at grazing
    /// angles, a silhouette by far more) and a fallback threshold of 0.05.
    #[must_use]
    pub fn new(upsample: Upsample, fallback: Fallback) -> Self {
        Self { upsample, fallback, depth_epsilon: 0.01, fallback_threshold: 0.05 }
    }
}

/// One frame's inputs.
#[derive(Clone, Copy, Debug)]
pub struct AccumulationFrame<'a> {
    /// Receivers at receiver-buffer resolution (unused with [`Upsample::Full`]).
    pub coarse: &'a ReceiverTargets,
    /// Receivers at display resolution.
    pub display: &'a ReceiverTargets,
    /// The proxies, world space.
    pub proxies: &'a [Proxy],
}

/// The display-resolution results: `Rgba32Float`, irradiance in `rgb` (the units of
/// `proxygi_core::shader::PointShade`), `a` = 1 where a receiver exists.
#[derive(Clone, Copy, Debug)]
pub struct AccumulationOutputs<'a> {
    /// Shadowed direct irradiance `O_p . Ltilde(N)`.
    pub direct: &'a wgpu::TextureView,
    /// Indirect irradiance `xi_p sum_i rho_i/pi I_i . H(N)`.
    pub indirect: &'a wgpu::TextureView,
}

/// Errors of [`ProxyAccumulation::encode`].
#[derive(Debug, Error)]
pub enum AccumulationError {
    /// The proxy list does not fit one storage-buffer binding of the device.
    #[error("{count} proxies exceed the device's limit of {max} per frame")]
    TooManyProxies {
        /// Proxies given.
        count: usize,
        /// Proxies that fit.
        max: u64,
    },
    /// The coarse-sample buffer does not fit one storage-buffer binding of the device.
    #[error("{texels} coarse samples exceed the device's limit of {max} per frame")]
    TooManySamples {
        /// Texels at the accumulation resolution.
        texels: u64,
        /// Samples that fit.
        max: u64,
    },
}

/// Textures at the accumulation resolution (receiver buffer, or display when full).
#[derive(Debug)]
struct AccumTargets {
    size: UVec2,
    log_sh: [Target; 4],
    indirect_sum: Target,
    occlusion: [Target; 4],
    direct: Target,
    indirect: Target,
    xi: Target,
    /// `GpuCoarseSample` per texel, `y * width + x`; allocated on first use, as it fits a
    /// storage binding only up to about 1000 x 1000 texels with WebGPU's default limits.
    coarse_samples: Option<wgpu::Buffer>,
}

impl AccumTargets {
    fn new(device: &wgpu::Device, size: UVec2) -> Self {
        // Storage textures too: the tiled accumulation writes them on demand.
        let four = |name: &str, format| {
            std::array::from_fn(|i| Target::storage(device, &format!("accumulate.{name}.{i}"), size, format))
        };
        Self {
            size,
            log_sh: four("log_sh", shadow_splat::FORMAT),
            indirect_sum: Target::storage(device, "accumulate.indirect_sum", size, indirect_splat::FORMAT),
            occlusion: four("occlusion", exponentiate::FORMAT),
            direct: Target::storage(device, "accumulate.shade.direct", size, exponentiate::FORMAT),
            indirect: Target::storage(device, "accumulate.shade.indirect", size, exponentiate::FORMAT),
            xi: Target::storage(device, "accumulate.xi", size, exponentiate::XI_FORMAT),
            coarse_samples: None,
        }
    }

    /// The coarse-sample buffer, allocated on first use.
    fn coarse_samples(&mut self, device: &wgpu::Device) -> Result<wgpu::Buffer, AccumulationError> {
        let stride = std::mem::size_of::<GpuCoarseSample>() as u64;
        let limits = device.limits();
        let max = limits.max_storage_buffer_binding_size.min(limits.max_buffer_size) / stride;
        let texels = u64::from(self.size.x) * u64::from(self.size.y);
        if texels > max {
            return Err(AccumulationError::TooManySamples { texels, max });
        }
        let buffer = self.coarse_samples.get_or_insert_with(|| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("accumulate.coarse_samples"),
                size: texels * stride,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            })
        });
        Ok(buffer.clone())
    }
}

/// Textures at display resolution (not allocated with [`Upsample::Full`]).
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
            direct: Target::storage(device, "accumulate.upsampled.direct", size, upsample::FORMAT),
            indirect: Target::storage(device, "accumulate.upsampled.indirect", size, upsample::FORMAT),
            weights: Target::storage(device, "accumulate.upsample.weights", size, upsample::FORMAT),
            mask: Target::storage(device, "accumulate.upsample.fallback", size, upsample::MASK_FORMAT),
            fallback_list: upsample::fallback_list(device, u64::from(size.x) * u64::from(size.y)),
        }
    }
}

/// The proxy list on the GPU (storage buffer and splat instance buffer), grown as needed.
#[derive(Debug)]
struct ProxyBuffer {
    buffer: wgpu::Buffer,
    capacity: u64,
}

impl ProxyBuffer {
    fn new(device: &wgpu::Device, capacity: u64) -> Self {
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("accumulate::proxies"),
            size: capacity * std::mem::size_of::<GpuProxy>() as u64,
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Self { buffer, capacity }
    }
}

/// The accumulation passes, their targets and their uniforms.
#[derive(Debug)]
pub struct ProxyAccumulation {
    globals_layout: wgpu::BindGroupLayout,
    globals: wgpu::BindGroup,
    params_buffer: wgpu::Buffer,
    lighting_buffer: wgpu::Buffer,
    tables: GpuShadingTables,
    proxies: ProxyBuffer,
    receivers_layout: wgpu::BindGroupLayout,
    mesh: SplatMesh,
    shadow_splat: ShadowSplat,
    indirect_splat: IndirectSplat,
    exponentiate: Exponentiate,
    tiled: TiledAccumulation,
    accumulation: Accumulation,
    intermediates: Intermediates,
    upsampler: Upsampler,
    params: ShadeParams,
    mode: AccumulationMode,
    accum: AccumTargets,
    display: Option<DisplayTargets>,
    receiver_size: UVec2,
    display_size: UVec2,
}

/// Group 0 of every pass: `params`, `lighting`, `shading_tables`, `proxies` (`common.wgsl`).
pub(crate) fn globals_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    let entry = |binding, visibility, ty| wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Buffer { ty, has_dynamic_offset: false, min_binding_size: None },
        count: None,
    };
    let storage = wgpu::BufferBindingType::Storage { read_only: true };
    // Storage buffers stay out of the vertex stage (the splats read proxies as instances).
    let per_pixel = wgpu::ShaderStages::FRAGMENT | wgpu::ShaderStages::COMPUTE;
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("accumulate::globals_layout"),
        entries: &[
            entry(0, wgpu::ShaderStages::VERTEX | per_pixel, wgpu::BufferBindingType::Uniform),
            entry(1, per_pixel, wgpu::BufferBindingType::Uniform),
            entry(2, per_pixel, storage),
            entry(3, per_pixel, storage),
        ],
    })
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
        let globals_layout = globals_layout(device);
        let receivers_layout = textures_layout(device, "splat::receivers_layout", 2);
        let splat_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("splat::pipeline_layout"),
            bind_group_layouts: &[Some(&globals_layout), Some(&receivers_layout)],
            immediate_size: 0,
        });
        let uniform = |label, size| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        let params_buffer = uniform("accumulate::params", std::mem::size_of::<GpuParams>() as u64);
        let lighting_buffer = uniform("accumulate::lighting", std::mem::size_of::<GpuLighting>() as u64);
        let tables = GpuShadingTables::new(device, queue, tables, &params);
        let proxies = ProxyBuffer::new(device, 64);
        let globals = Self::globals_bind_group(
            device,
            &globals_layout,
            &params_buffer,
            &lighting_buffer,
            &tables,
            &proxies,
        );
        let one = UVec2::ONE;
        Self {
            shadow_splat: ShadowSplat::new(device, &splat_layout),
            indirect_splat: IndirectSplat::new(device, &splat_layout),
            exponentiate: Exponentiate::new(device, &globals_layout),
            tiled: TiledAccumulation::new(device, &globals_layout),
            accumulation: Accumulation::default(),
            intermediates: Intermediates::default(),
            upsampler: Upsampler::new(device, &globals_layout),
            mesh: SplatMesh::new(device),
            globals_layout,
            globals,
            params_buffer,
            lighting_buffer,
            tables,
            proxies,
            receivers_layout,
            params,
            mode,
            accum: AccumTargets::new(device, one),
            display: Some(DisplayTargets::new(device, one)),
            receiver_size: one,
            display_size: one,
        }
    }

    fn globals_bind_group(
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        params: &wgpu::Buffer,
        lighting: &wgpu::Buffer,
        tables: &GpuShadingTables,
        proxies: &ProxyBuffer,
    ) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("accumulate::globals"),
            layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: params.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: lighting.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 2, resource: tables.buffer().as_entire_binding() },
                wgpu::BindGroupEntry { binding: 3, resource: proxies.buffer.as_entire_binding() },
            ],
        })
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
        self.tables.update(queue, params);
        queue.write_buffer(&self.lighting_buffer, 0, bytemuck::bytes_of(&GpuLighting::from(lighting)));
        self.params = *params;
        self.mode = *mode;
        self.allocate(device);
    }

    /// Selects the accumulation method and, for [`Accumulation::Tiled`], which intermediate
    /// textures it also writes (the group holding the buffer the inspector shows or reads
    /// back, [`Intermediates::writing`]; [`Intermediates::None`] in a normal frame). The raster
    /// path writes every intermediate regardless.
    pub fn set_accumulation(&mut self, accumulation: Accumulation, intermediates: Intermediates) {
        self.accumulation = accumulation;
        self.intermediates = intermediates;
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
        if full {
            self.display = None;
        } else if self.display.as_ref().is_none_or(|d| d.size != self.display_size) {
            self.display = Some(DisplayTargets::new(device, self.display_size));
        }
    }

    /// The tables currently on the GPU (smoothly clamped for the current parameters): the
    /// ones a CPU reference must shade with to match the passes.
    #[must_use]
    pub fn shading_tables(&self) -> &ShadingTables {
        self.tables.clamped()
    }

    /// How many times the tables were uploaded since [`Self::new`] (1 plus one per change of
    /// `eta_shadow`, `eta_indirect` or `smooth_clamp`).
    #[must_use]
    pub fn table_uploads(&self) -> u32 {
        self.tables.uploads()
    }

    /// Uploads the proxies, growing the buffer (and rebuilding the globals) when needed.
    fn upload_proxies(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        proxies: &[Proxy],
    ) -> Result<u32, AccumulationError> {
        let stride = std::mem::size_of::<GpuProxy>() as u64;
        let limits = device.limits();
        let max = limits.max_storage_buffer_binding_size.min(limits.max_buffer_size) / stride;
        let count = proxies.len() as u64;
        if count > max {
            return Err(AccumulationError::TooManyProxies { count: proxies.len(), max });
        }
        if count > self.proxies.capacity {
            self.proxies = ProxyBuffer::new(device, count.next_power_of_two().min(max));
            self.globals = Self::globals_bind_group(
                device,
                &self.globals_layout,
                &self.params_buffer,
                &self.lighting_buffer,
                &self.tables,
                &self.proxies,
            );
        }
        if !proxies.is_empty() {
            let gpu: Vec<GpuProxy> = proxies.iter().map(GpuProxy::from).collect();
            queue.write_buffer(&self.proxies.buffer, 0, bytemuck::cast_slice(&gpu));
        }
        // `count <= max`, and `max` fits u32 for every real device; saturate regardless.
        Ok(u32::try_from(count).unwrap_or(u32::MAX))
    }

    /// Encodes the frame's passes. Reallocates the targets first when the frame's receivers
    /// differ in size from those given to [`Self::resize`].
    ///
    /// With [`Accumulation::Tiled`], the accumulation-resolution textures that the upsampling
    /// and [`Self::outputs`] (with [`Upsample::Full`]) read are written only as far as the
    /// selected [`Intermediates`] include them; the coarse samples are always written.
    ///
    /// # Errors
    /// [`AccumulationError::TooManyProxies`] when the proxies do not fit one storage binding;
    /// [`AccumulationError::TooManySamples`] when, with [`Accumulation::Tiled`], the coarse
    /// samples do not.
    pub fn encode(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        frame: &AccumulationFrame<'_>,
        timer: &mut PassTimer,
    ) -> Result<(), AccumulationError> {
        if frame.coarse.size != self.receiver_size || frame.display.size != self.display_size {
            self.resize(device, frame.coarse.size, frame.display.size);
        }
        let count = self.upload_proxies(device, queue, frame.proxies)?;
        let full = self.mode.upsample == Upsample::Full;
        let receivers = if full { frame.display } else { frame.coarse };
        let scale = if full { 1 } else { (frame.coarse.scale / frame.display.scale).max(1) };
        let gpu_params = GpuParams::new(&self.params, &self.mode, receivers.clip_from_world, count, scale);
        queue.write_buffer(&self.params_buffer, 0, bytemuck::bytes_of(&gpu_params));

        if self.accumulation == Accumulation::Tiled {
            let coarse_samples = self.accum.coarse_samples(device)?;
            let accum = &self.accum;
            let inputs = TiledInputs {
                globals: &self.globals,
                receivers,
                coarse_samples: &coarse_samples,
                targets: IntermediateTargets {
                    log_sh: &accum.log_sh,
                    occlusion: &accum.occlusion,
                    indirect_sum: &accum.indirect_sum,
                    direct: &accum.direct,
                    indirect: &accum.indirect,
                    xi: &accum.xi,
                },
                operator: self.params.indirect,
            };
            self.tiled.encode(device, encoder, timer, &inputs, self.intermediates);
        } else {
            self.encode_raster(device, encoder, timer, receivers, count);
        }
        let accum = &self.accum;
        if let Some(display) = &self.display {
            self.upsampler.encode(
                device,
                encoder,
                timer,
                &self.globals,
                CoarseInputs {
                    occlusion: &accum.occlusion,
                    direct: &accum.direct,
                    indirect: &accum.indirect,
                    receivers: frame.coarse,
                },
                frame.display,
                UpsampleTargets {
                    direct: &display.direct,
                    indirect: &display.indirect,
                    weights: &display.weights,
                    mask: &display.mask,
                    fallback_list: &display.fallback_list,
                },
                (self.mode.fallback == Fallback::Reshade).then_some(self.params.indirect),
            );
        }
        Ok(())
    }

    /// PG07 section 4's raster path into the accumulation targets: shadow splat, indirect
    /// splat, exponentiation, coarse shading.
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
        self.shadow_splat.encode(
            encoder,
            timer,
            &self.globals,
            &splat_receivers,
            &accum.log_sh,
            &self.mesh,
            &self.proxies.buffer,
            if log_needed { count } else { 0 },
        );
        self.indirect_splat.encode(
            device,
            encoder,
            timer,
            &self.globals,
            &splat_receivers,
            &accum.indirect_sum,
            &self.mesh,
            &self.proxies.buffer,
            count,
            self.params.indirect,
        );
        self.exponentiate.encode(
            device,
            encoder,
            timer,
            &self.globals,
            &accum.log_sh,
            &accum.occlusion,
            receivers,
            &accum.indirect_sum,
            CoarseShadeTargets { direct: &accum.direct, indirect: &accum.indirect, xi: &accum.xi },
        );
    }

    /// The coarse samples of the latest tiled frame (`GpuCoarseSample` per accumulation texel,
    /// `y * width + x`; `STORAGE | COPY_SRC`), or `None` before the first tiled frame at the
    /// current size.
    #[must_use]
    pub fn coarse_samples_buffer(&self) -> Option<&wgpu::Buffer> {
        self.accum.coarse_samples.as_ref()
    }

    /// Reads [`Self::coarse_samples_buffer`] back (blocking), row-major; empty when it does not
    /// exist.
    ///
    /// # Errors
    /// [`crate::RenderError::Readback`] when mapping fails.
    pub fn read_coarse_samples(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<Vec<GpuCoarseSample>, crate::RenderError> {
        let Some(buffer) = self.coarse_samples_buffer() else { return Ok(Vec::new()) };
        let bytes = crate::readback::read_buffer(device, queue, buffer, "the coarse samples")?;
        Ok(bytemuck::pod_collect_to_vec(&bytes))
    }

    /// The display-resolution direct and indirect irradiance of the latest frame.
    #[must_use]
    pub fn outputs(&self) -> AccumulationOutputs<'_> {
        match &self.display {
            Some(display) => {
                AccumulationOutputs { direct: &display.direct.view, indirect: &display.indirect.view }
            }
            None => {
                AccumulationOutputs { direct: &self.accum.direct.view, indirect: &self.accum.indirect.view }
            }
        }
    }

    /// Every intermediate texture, for the inspector.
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
        if let Some(d) = &self.display {
            out.push(NamedBuffer::new(
                "accumulate.upsampled.direct",
                &d.direct.texture,
                BufferKind::Rgb,
                "direct irradiance at display resolution, shaded from upsampled O_p (PG07 sec. 4.2)",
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
