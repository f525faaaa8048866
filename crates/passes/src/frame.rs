//! One frame, pass by pass: [`encode_frame`] lists every pass in the order it runs, with
//! what it reads and what it writes at the call (PG07 section 4; docs/method.md section 8).
//!
//! A plain function over the passes and their targets, in the manner of kajiya's
//! `world_render_passes`: no render graph. Captured frames ([`ProxyAccumulation::set_capture`])
//! also write the intermediate images; a normal frame writes only the coarse samples and the
//! final image.

use proxygi_core::IndirectOperator;

use crate::accumulate::{Accumulation, AccumulationFrame, Fallback, ProxyAccumulation};
use crate::accumulate::{Intermediates, SplatFrame};
use crate::composite::Background;
use crate::error::FrameError;
use crate::overrides::Specialization;
use crate::receivers::{ReceiverPass, ReceiverTargets, SceneMaterials};
use crate::settings::CoarseReceivers;
use crate::skinning::{SceneGeometry, SkinningPass};
use crate::timing::PassTimer;

/// What every pass records with: the device (bind groups, pipelines on first use), the queue
/// (uniforms), the frame's encoder and its timer.
pub struct Recorder<'a> {
    pub device: &'a wgpu::Device,
    pub queue: &'a wgpu::Queue,
    pub encoder: &'a mut wgpu::CommandEncoder,
    pub timer: &'a mut PassTimer,
}

impl Recorder<'_> {
    /// A compute pass named and timed as `label`.
    pub(crate) fn compute_pass(&mut self, label: &'static str) -> wgpu::ComputePass<'_> {
        self.encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some(label),
            timestamp_writes: self.timer.compute_writes(label),
        })
    }

    /// A render pass named and timed as `label`, into `color_attachments` (and `depth`).
    pub(crate) fn render_pass(
        &mut self,
        label: &'static str,
        color_attachments: &[Option<wgpu::RenderPassColorAttachment<'_>>],
        depth: Option<wgpu::RenderPassDepthStencilAttachment<'_>>,
    ) -> wgpu::RenderPass<'_> {
        self.encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some(label),
            color_attachments,
            depth_stencil_attachment: depth,
            timestamp_writes: self.timer.render_writes(label),
            occlusion_query_set: None,
            multiview_mask: None,
        })
    }
}

/// The renderer's part of a frame: skinning and the receivers it rasterizes into the frame's
/// receiver targets (placed first by [`ReceiverPass::place`]). Frames without it accumulate
/// into receivers made otherwise (tests, benchmarks).
pub(crate) struct ScenePasses<'a> {
    pub skinning: &'a SkinningPass,
    pub geometry: &'a SceneGeometry,
    pub receivers: &'a ReceiverPass,
    pub materials: &'a SceneMaterials,
    /// How the receiver buffer is made; `None` when the frame accumulates at display
    /// resolution (`Upsample::Full`).
    pub coarse: Option<CoarseReceivers>,
}

/// How far a frame goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Through {
    /// The accumulation alone, into the coarse samples (benchmarks of the accumulation).
    CoarseSamples,
    /// The whole frame, to the final image.
    FinalImage,
}

/// Encodes one frame: `scene`'s skinning and receivers when given, then `acc`'s accumulation
/// of `frame.proxies` into the receivers and, `through` the final image, the resolve. Returns
/// the receivers accumulated into (the receiver buffer, or the display's at full resolution).
///
/// # Errors
/// [`FrameError::TooManyProxies`] or [`FrameError::TooManySamples`] when the proxies or the
/// coarse samples do not fit one storage binding; nothing is encoded then.
pub(crate) fn encode_frame<'f>(
    rec: &mut Recorder<'_>,
    scene: Option<&ScenePasses<'_>>,
    acc: &mut ProxyAccumulation,
    frame: &AccumulationFrame<'f>,
    through: Through,
) -> Result<&'f ReceiverTargets, FrameError> {
    // Group 0 (parameters, lighting, tables, proxies) for the accumulation's receivers; the
    // targets follow the receivers' sizes.
    let (receivers, proxy_count) = acc.prepare(rec.device, rec.queue, frame)?;
    let (display, layers, intermediates) = (frame.display, acc.capture.layers(), acc.capture.intermediates());
    let globals = acc.inputs.bind_group();
    let shading = Specialization::shading(&acc.params);
    let (t, d) = (&acc.accum, &acc.display);

    if let Some(scene) = scene {
        // skinning (compute): bind pose, palettes -> world-space positions and normals
        scene.skinning.encode(rec, scene.geometry);
        // receivers.display (raster): world-space meshes, materials -> display position,
        // N_p/z_p, albedo (PG07 sec. 4)
        scene.receivers.encode_display(rec, scene.geometry, scene.materials, display);
        // receivers.reduce (compute, from the display's) or receivers.coarse (raster) ->
        // receiver-buffer position, N_p/z_p
        if let Some(source) = scene.coarse {
            scene.receivers.encode_coarse(
                rec,
                scene.geometry,
                scene.materials,
                display,
                frame.coarse,
                source,
            );
        }
    }

    match acc.mode.accumulation {
        Accumulation::Raster => {
            let splat_receivers = acc.splat_receivers(rec.device, receivers);
            let splats = |count| SplatFrame {
                globals,
                receivers: &splat_receivers,
                mesh: &acc.mesh,
                proxies: acc.inputs.proxy_buffer(),
                count,
            };
            // As `shade_point`: the log is accumulated for xi even with shadows off.
            let log_needed = acc.params.shadows || acc.params.indirect != IndirectOperator::Off;
            // shadow_splat (raster): receivers, proxies -> log_sh = sum_i O_i^log (PG07 eq. 4, 8)
            acc.shadow_splat.encode(rec, &splats(if log_needed { proxy_count } else { 0 }), &t.log_sh);
            // indirect_splat (raster): receivers, proxies -> indirect_sum = sum_i rho_i/pi
            // I_i . H(N), omega_p (PG07 eq. 13-17); indirect_extras = sum_i ln(1 - F_i)
            // (method 6.7) and the solid angles outside the shadow spheres (6.5)
            acc.indirect_splat.encode(
                rec,
                &splats(proxy_count),
                shading,
                (&t.indirect_sum, &t.indirect_extras),
            );
            // exponentiate (raster, captured frames): log_sh -> occlusion = O_p (eq. 4)
            if intermediates {
                acc.exponentiate.encode(rec, globals, &t.log_sh, &t.occlusion);
            }
            // coarse_shade (compute): log_sh, indirect_sum, indirect_extras, receivers' N_p/z_p -> samples
            // (e = O_p T, xi_p, the normalized indirect; eq. 4, 10, 12), on captured frames
            // also direct, indirect, xi
            let key = Specialization { transfer: shading.transfer, ..Specialization::default() }
                .captured(intermediates);
            let layers = [&t.direct, &t.indirect, &t.xi];
            acc.coarse_shade.encode(
                rec,
                globals,
                key,
                (&t.log_sh, (&t.indirect_sum, &t.indirect_extras), receivers),
                (&t.samples, layers),
            );
        }
        Accumulation::Tiled => {
            // tiled (compute): receivers, proxies -> samples, as the raster path's passes in
            // one; a captured frame runs it once per group of intermediates (log_sh, occlusion,
            // indirect_sum/direct/indirect/xi, indirect_extras), at most four storage textures each
            let groups: &[Intermediates] =
                if intermediates { &Intermediates::CAPTURED } else { &[Intermediates::None] };
            for &group in groups {
                acc.tiled.encode(
                    rec,
                    globals,
                    (group, shading),
                    receivers,
                    &t.samples,
                    &t.intermediates(group),
                );
            }
        }
    }
    // The adaptive pyramid's finer levels (docs/method.md 8.1), coarse to fine: refine
    // (compute): level j's samples -> level j+1's tiles; tiled.levels (compute, indirect):
    // level j+1's samples in those tiles
    if acc.pyramid.active() {
        acc.pyramid.reset(rec.encoder);
        for level in 1..=acc.pyramid.levels.len() {
            acc.pyramid.encode_refine(rec, globals, level, (&t.samples, receivers));
            acc.tiled.encode_level(rec, globals, shading, display, &acc.pyramid.levels[level - 1]);
        }
    }
    if through == Through::CoarseSamples {
        return Ok(receivers);
    }

    // The resolve's inputs (samples, the receivers' normals and depths, the display's albedo,
    // the environment) and outputs (final image; beauty, direct, indirect when captured).
    let io = acc.resolve.bind(rec, (&t.samples, receivers), display, &frame.composite, d, &acc.pyramid);
    // resolve (compute): -> final image (eq. 11 weights, e . H(N), composite; sec. 4.2) and,
    // under `Fallback::Reshade`, the list of unmatched pixels
    let fallback = acc.mode.fallback;
    let key = Specialization {
        fallback: Some(fallback),
        background: Some(frame.composite.background()),
        ..Specialization::default()
    };
    acc.resolve.encode_resolve(rec, globals, &io, key.captured(layers), receivers.size);
    // resolve_weights (compute, captured frames): -> weights, fallback mask (eq. 11)
    if layers {
        acc.resolve.encode_weights(rec, globals, &io, [&d.weights, &d.mask], display.size);
    }
    // resolve.levels (compute, indirect): each finer level's trusted blocks overwrite the
    // pixels they serve, coarse to fine; levels_map (captured frames): the level images
    for (i, level) in acc.pyramid.levels.iter().enumerate() {
        acc.resolve.encode_level(rec, globals, &io, key.captured(layers), (i + 1, level));
    }
    if acc.pyramid.active() && intermediates {
        acc.pyramid.encode_map(rec);
    }
    // reshade (compute, dispatched over the list): unmatched pixels -> final image, shaded from
    // scratch with the proxies culled to each workgroup's box (`shade_point`); reshaded pixels
    // are receivers: no background
    if fallback == Fallback::Reshade {
        let key = Specialization { background: Some(Background::Black), ..shading }.captured(layers);
        acc.resolve.encode_reshade(rec, globals, &io, key, &d.fallback_list);
    }
    Ok(receivers)
}
