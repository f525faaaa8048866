//! Tiled compute accumulation (beyond PG07, what engines do for capsule shadows): the shadow
//! splat, indirect splat, exponentiation and coarse shading of PG07
//! section 4 as one compute pass, `accumulate.tiled`, at the accumulation resolution.
//!
//! One workgroup per 8 x 8 tile of the receiver buffer bounds its receiver points with a box,
//! culls the proxies against it 64 at a time (does the shadow sphere of influence `eta_s r`
//! reach the box, does the indirect one `eta_i r`?), and loops each texel over the survivors
//! only, in index order, accumulating the log-SH sum over the shadow survivors and the
//! indirect sums over the indirect ones, in registers (`culled_sums` of `cull.wgsl`, shared
//! with the reshade fallback). Then per texel: `O_p = exp*(sum)` (HYB, PG07 eq. 4), `xi_p` (eq. 12),
//! the normalized indirect and the exitance `e = O_p T` of the direct term (eq. 10), written
//! once into the coarse-sample buffer (`coarse_sample.wgsl`). The coverage oracle, replacement
//! rules, clamped tables and order of operations are `shade.wgsl`'s `add_shadow` and
//! `add_indirect` and `proxygi_core::shader::shade_point`'s; the cost is proportional to the covered
//! (tile, proxy) pairs; there is no bounding-mesh rasterization and no blending.
//!
//! **Intermediates on demand.** A normal frame ([`Intermediates::None`]) writes only the
//! coarse samples. A pipeline variant per [`Intermediates`] group also writes that group's
//! textures (at most four storage textures per stage, the core WebGPU limit), so the inspector
//! can show, and tests read back, the summed log vectors, `O_p` or the indirect sum, shaded
//! direct and indirect and `xi_p`, under the raster path's names, while nothing is paid for
//! them otherwise. Pipelines exist per (intermediates, shading [`Specialization`]) and are
//! built on first use.

use super::target::Target;
use crate::bindings::{entry, storage_buffer, storage_texture, LayoutSpec, FLOAT_TEXTURE, UNIFORM};
use crate::frame::Recorder;
use crate::overrides::Specialization;
use crate::pass_labels;
use crate::pipeline_cache::PipelineCache;
use crate::receivers::ReceiverTargets;

/// The pass's WGSL (after the shared snippets and `cull.wgsl`).
pub(crate) const SHADER: &str = include_str!("tiled.wgsl");

/// Texels per tile side (`@workgroup_size(8, 8)`, `SHADE_GROUP` = 64 invocations).
const TILE: u32 = 8;

/// Which intermediate buffers the tiled accumulation writes besides the coarse samples: at
/// most four storage textures, so one group per frame. Names are those of
/// [`super::ProxyAccumulation::buffers`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub(crate) enum Intermediates {
    /// The coarse samples only (a normal frame).
    #[default]
    None,
    /// `accumulate.log_sh.{0..3}`: the summed log visibility `sum_i O_i^log` (PG07 eq. 4).
    LogSh,
    /// `accumulate.occlusion.{0..3}`: `O_p = exp*(sum_i O_i^log)` (PG07 eq. 4, HYB).
    Occlusion,
    /// `accumulate.indirect_sum` (`sum_i rho_i/pi I_i . H(N)`, `omega_p`), `accumulate.shade.direct`,
    /// `accumulate.shade.indirect` and `accumulate.xi` (PG07 eq. 10, 12).
    Shading,
    /// `accumulate.indirect_extras`: the summed log of the ground's light the proxies leave
    /// (docs/method.md 6.7) and the solid angles outside the shadow spheres (6.5).
    Extras,
}

impl Intermediates {
    /// Every group, in the order of their pipelines.
    pub const ALL: [Self; 5] = [Self::None, Self::LogSh, Self::Occlusion, Self::Shading, Self::Extras];
    /// The groups a captured frame writes, one pass each.
    pub const CAPTURED: [Self; 4] = [Self::LogSh, Self::Occlusion, Self::Shading, Self::Extras];

    /// The buffers this group writes.
    #[cfg(test)]
    #[must_use]
    pub fn buffer_ids(self) -> Vec<crate::buffers::BufferId> {
        use crate::buffers::{
            INDIRECT_EXTRAS, INDIRECT_SUM, LOG_SH, OCCLUSION, SHADE_DIRECT, SHADE_INDIRECT, XI,
        };
        match self {
            Self::None => Vec::new(),
            Self::LogSh => LOG_SH.members().to_vec(),
            Self::Occlusion => OCCLUSION.members().to_vec(),
            Self::Shading => vec![INDIRECT_SUM, SHADE_DIRECT, SHADE_INDIRECT, XI],
            Self::Extras => vec![INDIRECT_EXTRAS],
        }
    }

    /// The WGSL entry point of the group.
    fn entry_point(self) -> &'static str {
        match self {
            Self::None => "tiled",
            Self::LogSh => "tiled_log_sh",
            Self::Occlusion => "tiled_occlusion",
            Self::Shading => "tiled_shading",
            Self::Extras => "tiled_extras",
        }
    }

    /// The group's storage textures: WGSL binding and format, in the order of
    /// `AccumTargets::intermediates`.
    fn outputs(self) -> &'static [(u32, wgpu::TextureFormat)] {
        use wgpu::TextureFormat::{R32Float, Rg32Float, Rgba32Float};
        match self {
            Self::None => &[],
            Self::LogSh => &[(3, Rgba32Float), (4, Rgba32Float), (5, Rgba32Float), (6, Rgba32Float)],
            Self::Occlusion => &[(7, Rgba32Float), (8, Rgba32Float), (9, Rgba32Float), (10, Rgba32Float)],
            Self::Shading => &[(11, Rgba32Float), (12, Rgba32Float), (13, Rgba32Float), (14, R32Float)],
            Self::Extras => &[(15, Rg32Float)],
        }
    }
}

/// Group 1 of `group`'s pipeline: receiver position, normal and depth, the coarse samples;
/// then the group's storage textures.
pub(crate) fn layout(group: Intermediates) -> LayoutSpec {
    let entry = |binding, ty| entry(binding, wgpu::ShaderStages::COMPUTE, ty);
    let mut entries = vec![entry(0, FLOAT_TEXTURE), entry(1, FLOAT_TEXTURE), entry(2, storage_buffer(false))];
    entries.extend(group.outputs().iter().map(|&(binding, format)| entry(binding, storage_texture(format))));
    LayoutSpec { label: "tiled::textures_layout", entries }
}

/// Group 1 of a finer pyramid level's shading (`tiled_level.wgsl`): the display's position
/// and normal-depth, the level's samples, its normal-depth (written), uniform and tile list.
pub(crate) fn level_layout() -> LayoutSpec {
    let entry = |binding, ty| entry(binding, wgpu::ShaderStages::COMPUTE, ty);
    let entries = vec![
        entry(0, FLOAT_TEXTURE),
        entry(1, FLOAT_TEXTURE),
        entry(2, storage_buffer(false)),
        entry(16, storage_texture(wgpu::TextureFormat::Rgba32Float)),
        entry(17, UNIFORM),
        entry(18, storage_buffer(true)),
    ];
    LayoutSpec { label: "tiled_level::textures_layout", entries }
}

/// The tiled accumulation's pipelines, one per ([`Intermediates`], shading
/// [`Specialization`]), and those of the pyramid's finer levels, one per shading
/// [`Specialization`], built on first use.
#[derive(Debug)]
pub(crate) struct TiledAccumulation {
    module: wgpu::ShaderModule,
    layouts: [wgpu::BindGroupLayout; Intermediates::ALL.len()],
    pipeline_layouts: [wgpu::PipelineLayout; Intermediates::ALL.len()],
    pipelines: PipelineCache<wgpu::ComputePipeline, (Intermediates, Specialization)>,
    level_module: wgpu::ShaderModule,
    level_layout: wgpu::BindGroupLayout,
    level_pipeline_layout: wgpu::PipelineLayout,
    level_pipelines: PipelineCache<wgpu::ComputePipeline, Specialization>,
}

impl TiledAccumulation {
    /// `globals_layout`: group 0 of the accumulation passes.
    pub fn new(device: &wgpu::Device, globals_layout: &wgpu::BindGroupLayout) -> Self {
        let module = super::shader::module(device, "tiled::shader", &[super::shader::CULL, SHADER]);
        let layouts = Intermediates::ALL.map(|group| layout(group).create(device));
        let pipeline_layouts = layouts.each_ref().map(|layout| {
            device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("tiled::pipeline_layout"),
                bind_group_layouts: &[Some(globals_layout), Some(layout)],
                immediate_size: 0,
            })
        });
        let level_module = super::shader::module(
            device,
            "tiled_level::shader",
            &[super::shader::CULL, SHADER, super::pyramid::LEVELS, super::pyramid::TILED_LEVEL_SHADER],
        );
        let level_layout = level_layout().create(device);
        let level_pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("tiled_level::pipeline_layout"),
            bind_group_layouts: &[Some(globals_layout), Some(&level_layout)],
            immediate_size: 0,
        });
        Self {
            module,
            layouts,
            pipeline_layouts,
            pipelines: PipelineCache::default(),
            level_module,
            level_layout,
            level_pipeline_layout,
            level_pipelines: PipelineCache::default(),
        }
    }

    /// Shades the listed tiles of the pyramid's finer `level` at the `display` receivers'
    /// pixels its texels sample, into its samples and normal-depth, in one compute pass
    /// dispatched by the level's list, timed as `accumulate.tiled.levels`.
    pub fn encode_level(
        &mut self,
        rec: &mut Recorder<'_>,
        globals: &wgpu::BindGroup,
        key: Specialization,
        display: &ReceiverTargets,
        level: &super::pyramid::Level,
    ) {
        let (device, module, layout) = (rec.device, &self.level_module, &self.level_pipeline_layout);
        let pipeline = self.level_pipelines.get(key, |specialization| {
            crate::gpu::compute_pipeline(
                device,
                "tiled_level::pipeline",
                layout,
                module,
                "tiled_level",
                &specialization.constants(),
            )
        });
        let view = wgpu::BindingResource::TextureView;
        let (uniform, list) = level.bindings();
        let entries = [
            (0, view(&display.position_view)),
            (1, view(&display.normal_depth_view)),
            (2, level.samples.as_entire_binding()),
            (16, view(&level.normal_depth)),
            (17, uniform.as_entire_binding()),
            (18, list.as_entire_binding()),
        ]
        .map(|(binding, resource)| wgpu::BindGroupEntry { binding, resource });
        let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("tiled_level::bindings"),
            layout: &self.level_layout,
            entries: &entries,
        });
        let mut pass = rec.compute_pass(pass_labels::TILED_LEVELS);
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, globals, &[]);
        pass.set_bind_group(1, &group, &[]);
        pass.dispatch_workgroups_indirect(list, 0);
    }

    /// Accumulates, shades and writes the coarse `samples` of `receivers` and the textures
    /// of the key's [`Intermediates`] (`outputs`, in the order of its bindings), in one compute
    /// pass timed as `accumulate.tiled`.
    pub fn encode(
        &mut self,
        rec: &mut Recorder<'_>,
        globals: &wgpu::BindGroup,
        key: (Intermediates, Specialization),
        receivers: &ReceiverTargets,
        samples: &wgpu::Buffer,
        outputs: &[&Target],
    ) {
        let (intermediates, _) = key;
        let slot = intermediates as usize;
        let (device, module, layout) = (rec.device, &self.module, &self.pipeline_layouts[slot]);
        let pipeline = self.pipelines.get(key, |(intermediates, specialization)| {
            crate::gpu::compute_pipeline(
                device,
                "tiled::pipeline",
                layout,
                module,
                intermediates.entry_point(),
                &specialization.constants(),
            )
        });
        let mut entries = vec![
            wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::TextureView(&receivers.position_view),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: wgpu::BindingResource::TextureView(&receivers.normal_depth_view),
            },
            wgpu::BindGroupEntry { binding: 2, resource: samples.as_entire_binding() },
        ];
        entries.extend(intermediates.outputs().iter().zip(outputs).map(|(&(binding, _), target)| {
            wgpu::BindGroupEntry { binding, resource: wgpu::BindingResource::TextureView(&target.view) }
        }));
        let textures = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("tiled::textures"),
            layout: &self.layouts[slot],
            entries: &entries,
        });
        let mut pass = rec.compute_pass(pass_labels::TILED);
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, globals, &[]);
        pass.set_bind_group(1, &textures, &[]);
        let size = receivers.size;
        pass.dispatch_workgroups(size.x.div_ceil(TILE), size.y.div_ceil(TILE), 1);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The captured groups write each intermediate texture exactly once, and the groups'
    /// textures match their bindings in number (at most four storage textures per stage).
    #[test]
    fn captured_groups_write_every_intermediate_once() {
        let mut names: Vec<String> =
            Intermediates::CAPTURED.iter().flat_map(|group| group.buffer_ids()).map(|id| id.name()).collect();
        for group in Intermediates::ALL {
            assert_eq!(group.buffer_ids().len(), group.outputs().len());
            assert!(group.outputs().len() <= 4);
        }
        let count = names.len();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), count, "a texture is written by two groups");
        assert_eq!(
            count, 13,
            "log_sh x4, occlusion x4, indirect_sum, shade.direct, shade.indirect, xi, indirect_extras"
        );
    }
}
