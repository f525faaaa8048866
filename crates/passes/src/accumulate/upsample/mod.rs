//! Bilateral upsampling to display resolution (PG07 section 4.2, eq. 11; pass 7-8 of NOTES.md
//! section 3).
//!
//! Each display pixel interpolates the 2x2 block of receiver-buffer samples around it with
//! `w_i = w_i^b (N_p . N_i)^32 eps/(eps + |z_p - z_i|)` (bilinear, normal and depth weights;
//! eq. 11's depth weight is scaled by `eps = depth_epsilon z_p` so each factor lies in
//! `[0, 1]`, which leaves the normalized interpolation unchanged). As PG07 does, it
//! interpolates the occlusion vectors `O_p` and the indirect shading, then shades the direct
//! term at display resolution, `O_p . Ltilde(N_display)`. Where the unnormalized weights sum
//! below `fallback_threshold` it either shades the pixel from scratch with the whole proxy
//! list ([`super::Fallback::Reshade`]: the upsampling appends the pixel to a list, and a
//! compute pass dispatched indirectly over that list runs the full per-point shader for those
//! pixels only, over the proxies that reach its workgroup's box of receiver points) or interpolates the shaded coarse results bilinearly
//! ([`super::Fallback::InterpolateShaded`]). The bilinear
//! comparison mode uses `w^b` alone (samples without a receiver excluded) and falls back
//! only where no sample has a receiver.
//!
//! Outputs: direct and indirect irradiance (`Rgba32Float`), the four unnormalized weights
//! (`Rgba32Float`) and the fallback mask (`R32Float`), all storage textures: the upsampling
//! is a compute pass, so that it can keep the lighting's transfer matrix in workgroup memory
//! (`load_transfer` in `shade.wgsl`; on lavapipe that made the pass 3-4x faster than the
//! fragment shader it replaced).

use proxygi_core::IndirectOperator;
use wgpu::util::DeviceExt;

use super::target::{bind_group, layout, storage_texture, Target, FLOAT_TEXTURE};
use super::variants::PerOperator;
use super::Fallback;
use crate::receivers::ReceiverTargets;
use crate::timing::PassTimer;

/// The upsampling's WGSL.
pub(crate) const SHADER: &str = include_str!("upsample.wgsl");
/// The reshade fallback's WGSL.
pub(crate) const RESHADE_SHADER: &str = include_str!("reshade.wgsl");

const LABEL: &str = "accumulate.upsample";
/// Threads per workgroup side of the upsampling (`@workgroup_size(8, 8)`).
const TILE: u32 = 8;
const RESHADE_LABEL: &str = "accumulate.reshade";

/// Format of the direct and indirect irradiance and of the weights.
pub(crate) const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;
/// Format of the fallback mask.
pub(crate) const MASK_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Float;

/// The fallback list's header: indirect dispatch counts `(x, 1, 1)` and the pixel count, as
/// each frame starts (`FallbackList` in `upsample.wgsl`).
const LIST_HEADER: [u32; 4] = [0, 1, 1, 0];

/// The fallback list for a display of `pixels` pixels (header, then one `u32` per pixel).
pub(crate) fn fallback_list(device: &wgpu::Device, pixels: u64) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("upsample::fallback_list"),
        size: std::mem::size_of_val(&LIST_HEADER) as u64 + 4 * pixels,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::INDIRECT | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

/// `target`'s view as a binding.
fn texture(target: &Target) -> wgpu::BindingResource<'_> {
    wgpu::BindingResource::TextureView(&target.view)
}

/// The coarse inputs of the upsampling.
pub(crate) struct CoarseInputs<'a> {
    pub occlusion: &'a [Target; 4],
    pub direct: &'a Target,
    pub indirect: &'a Target,
    pub receivers: &'a ReceiverTargets,
}

/// The display-resolution outputs, storage textures.
pub(crate) struct UpsampleTargets<'a> {
    pub direct: &'a Target,
    pub indirect: &'a Target,
    pub weights: &'a Target,
    pub mask: &'a Target,
    pub fallback_list: &'a wgpu::Buffer,
}

/// The upsampling pipelines (one per fallback: `[reshade, interpolate shaded]`, the WGSL
/// constant `FALLBACK`) and the reshade pipelines (one per indirect operator).
#[derive(Debug)]
pub(crate) struct Upsampler {
    pipelines: [wgpu::ComputePipeline; 2],
    textures_layout: wgpu::BindGroupLayout,
    reshade_module: wgpu::ShaderModule,
    reshade_layout: wgpu::PipelineLayout,
    reshade_textures_layout: wgpu::BindGroupLayout,
    reshade: PerOperator<wgpu::ComputePipeline>,
    list_header: wgpu::Buffer,
}

impl Upsampler {
    pub fn new(device: &wgpu::Device, globals: &wgpu::BindGroupLayout) -> Self {
        let storage_buffer = wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only: false },
            has_dynamic_offset: false,
            min_binding_size: None,
        };
        let mut types = vec![FLOAT_TEXTURE; 8];
        types.extend([
            storage_buffer,
            storage_texture(FORMAT),
            storage_texture(FORMAT),
            storage_texture(FORMAT),
            storage_texture(MASK_FORMAT),
        ]);
        let textures_layout =
            layout(device, "upsample::textures_layout", wgpu::ShaderStages::COMPUTE, &types);
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("upsample::pipeline_layout"),
            bind_group_layouts: &[Some(globals), Some(&textures_layout)],
            immediate_size: 0,
        });
        let module = super::shader::module(device, "upsample::shader", &[SHADER]);
        let pipelines = [Fallback::Reshade, Fallback::InterpolateShaded].map(|fallback| {
            let constants = [("FALLBACK", f64::from(fallback as u32))];
            device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some("upsample::pipeline"),
                layout: Some(&pipeline_layout),
                module: &module,
                entry_point: Some("upsample"),
                compilation_options: wgpu::PipelineCompilationOptions {
                    constants: &constants,
                    ..Default::default()
                },
                cache: None,
            })
        });
        let storage_texture = storage_texture(FORMAT);
        let reshade_textures_layout = layout(
            device,
            "reshade::textures_layout",
            wgpu::ShaderStages::COMPUTE,
            &[
                FLOAT_TEXTURE,
                FLOAT_TEXTURE,
                wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Storage { read_only: true },
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                storage_texture,
                storage_texture,
            ],
        );
        let reshade_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("reshade::pipeline_layout"),
            bind_group_layouts: &[Some(globals), Some(&reshade_textures_layout)],
            immediate_size: 0,
        });
        let list_header = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("upsample::fallback_list_header"),
            contents: bytemuck::cast_slice(&LIST_HEADER),
            usage: wgpu::BufferUsages::COPY_SRC,
        });
        Self {
            pipelines,
            textures_layout,
            reshade_module: super::shader::module(
                device,
                "reshade::shader",
                &[super::shader::CULL, RESHADE_SHADER],
            ),
            reshade_layout,
            reshade_textures_layout,
            reshade: PerOperator::default(),
            list_header,
        }
    }

    /// Upsamples `coarse` onto the `display` receivers into `out`; when `reshade`, then
    /// shades the listed fallback pixels from scratch with `op`'s pipeline (built on first
    /// use).
    #[allow(clippy::too_many_arguments)]
    pub fn encode(
        &mut self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        timer: &mut PassTimer,
        globals: &wgpu::BindGroup,
        coarse: CoarseInputs<'_>,
        display: &ReceiverTargets,
        out: UpsampleTargets<'_>,
        reshade: Option<IndirectOperator>,
    ) {
        encoder.copy_buffer_to_buffer(&self.list_header, 0, out.fallback_list, 0, self.list_header.size());
        let mut resources: Vec<wgpu::BindingResource> = coarse.occlusion.iter().map(texture).collect();
        resources.extend([
            texture(coarse.direct),
            texture(coarse.indirect),
            wgpu::BindingResource::TextureView(&coarse.receivers.normal_depth_view),
            wgpu::BindingResource::TextureView(&display.normal_depth_view),
            out.fallback_list.as_entire_binding(),
            texture(out.direct),
            texture(out.indirect),
            texture(out.weights),
            texture(out.mask),
        ]);
        let textures = bind_group(device, "upsample::textures", &self.textures_layout, resources);
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some(LABEL),
                timestamp_writes: timer.compute_writes(LABEL),
            });
            // Index 0 reshades, 1 interpolates the shaded results (`Fallback` as u32).
            pass.set_pipeline(&self.pipelines[usize::from(reshade.is_none())]);
            pass.set_bind_group(0, globals, &[]);
            pass.set_bind_group(1, &textures, &[]);
            pass.dispatch_workgroups(display.size.x.div_ceil(TILE), display.size.y.div_ceil(TILE), 1);
        }
        let Some(op) = reshade else { return };
        let pipeline = self.reshade.get(op, |constants| {
            device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some("reshade::pipeline"),
                layout: Some(&self.reshade_layout),
                module: &self.reshade_module,
                entry_point: Some("reshade"),
                compilation_options: wgpu::PipelineCompilationOptions { constants, ..Default::default() },
                cache: None,
            })
        });
        let textures = bind_group(
            device,
            "reshade::textures",
            &self.reshade_textures_layout,
            vec![
                wgpu::BindingResource::TextureView(&display.position_view),
                wgpu::BindingResource::TextureView(&display.normal_depth_view),
                out.fallback_list.as_entire_binding(),
                texture(out.direct),
                texture(out.indirect),
            ],
        );
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some(RESHADE_LABEL),
            timestamp_writes: timer.compute_writes(RESHADE_LABEL),
        });
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, globals, &[]);
        pass.set_bind_group(1, &textures, &[]);
        pass.dispatch_workgroups_indirect(out.fallback_list, 0);
    }
}
