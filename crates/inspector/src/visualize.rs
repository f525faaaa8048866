//! The "visualize" pass: turns any pipeline buffer (float, depth or integer texture) into
//! an 8-bit display image egui can draw, texel for texel.
//!
//! A channel goes through a false-colour map over a value range; RGB mode maps each
//! channel over the range and sRGB-encodes linear sources. egui 0.37 expects user textures
//! to hold display (gamma-encoded) values in a non-sRGB format, so targets are
//! `Rgba8Unorm`. Sources are read with `textureLoad`, never sampled, so `Rgba32Float`
//! needs no `FLOAT32_FILTERABLE` here. The shader is `visualize.wgsl` beside this file.

use bytemuck::{Pod, Zeroable};
use proxygi_passes::bindings::{entry, texture, UNIFORM};
use wgpu::util::DeviceExt as _;

use super::colormap::Colormap;

/// Format of every display image this pass writes.
pub const DISPLAY_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// What to show of a source texel.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Channels {
    /// One channel (0 = R .. 3 = A) through a colour map.
    Single(u32),
    /// R, G, B mapped over the range; `linear` sources are sRGB-encoded for display.
    Rgb {
        /// Whether the source holds linear values (float and sRGB formats do).
        linear: bool,
    },
}

/// Parameters of one visualize draw.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VisualizeParams {
    /// Which channels.
    pub channels: Channels,
    /// Value shown as the colour map's start (or black).
    pub range_min: f32,
    /// Value shown as the colour map's end (or white).
    pub range_max: f32,
    /// Colour map of single-channel views.
    pub colormap: Colormap,
}

/// The uniforms: `Params` of `visualize.wgsl` (`params_match_the_wgsl` compares the layouts).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct GpuParams {
    channel: u32,
    colormap: u32,
    encode_srgb: u32,
    _pad: u32,
    range_min: f32,
    range_max: f32,
    _pad2: [f32; 2],
}

const _: () = assert!(std::mem::size_of::<GpuParams>() == 32);

impl GpuParams {
    fn new(params: &VisualizeParams) -> Self {
        let (channel, encode_srgb) = match params.channels {
            Channels::Single(c) => (c.min(3), 0),
            Channels::Rgb { linear } => (4, u32::from(linear)),
        };
        Self {
            channel,
            colormap: params.colormap.shader_index(),
            encode_srgb,
            _pad: 0,
            range_min: params.range_min,
            range_max: params.range_max,
            _pad2: [0.0; 2],
        }
    }
}

/// How the shader reads a source format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum SourceKind {
    Float,
    Depth,
    Uint,
    Sint,
}

impl SourceKind {
    const ALL: [Self; 4] = [Self::Float, Self::Depth, Self::Uint, Self::Sint];

    fn binding(self) -> u32 {
        match self {
            Self::Float => 1,
            Self::Depth => 2,
            Self::Uint => 3,
            Self::Sint => 4,
        }
    }

    fn entry_point(self) -> &'static str {
        match self {
            Self::Float => "fs_float",
            Self::Depth => "fs_depth",
            Self::Uint => "fs_uint",
            Self::Sint => "fs_sint",
        }
    }

    fn sample_type(self) -> wgpu::TextureSampleType {
        match self {
            Self::Float => wgpu::TextureSampleType::Float { filterable: false },
            Self::Depth => wgpu::TextureSampleType::Depth,
            Self::Uint => wgpu::TextureSampleType::Uint,
            Self::Sint => wgpu::TextureSampleType::Sint,
        }
    }

    /// The kind and view aspect for `format` (the depth aspect of depth-stencil formats).
    fn of(format: wgpu::TextureFormat) -> Option<(Self, wgpu::TextureAspect)> {
        let aspect =
            if format.has_depth_aspect() { wgpu::TextureAspect::DepthOnly } else { wgpu::TextureAspect::All };
        let kind = match format.sample_type(Some(aspect), None)? {
            wgpu::TextureSampleType::Float { .. } => Self::Float,
            wgpu::TextureSampleType::Depth => Self::Depth,
            wgpu::TextureSampleType::Uint => Self::Uint,
            wgpu::TextureSampleType::Sint => Self::Sint,
        };
        Some((kind, aspect))
    }
}

/// Why a texture cannot be visualized.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum VisualizeError {
    /// The format has no readable aspect this pass knows (e.g. a stencil-only format).
    #[error("texture format {0:?} cannot be read by the visualize pass")]
    Format(wgpu::TextureFormat),
    /// The source was created without `TEXTURE_BINDING`.
    #[error("the texture was created without TEXTURE_BINDING usage")]
    NotBindable,
    /// The requested array layer does not exist.
    #[error("array layer {layer} requested, the texture has {layers}")]
    Layer { layer: u32, layers: u32 },
}

struct KindPipeline {
    kind: SourceKind,
    layout: wgpu::BindGroupLayout,
    pipeline: wgpu::RenderPipeline,
}

/// The compiled visualize pipelines (one per source kind).
pub struct Visualizer {
    pipelines: Vec<KindPipeline>,
}

/// An `Rgba8Unorm` display image the pass renders into, sized like its last source.
pub struct DisplayTarget {
    label: &'static str,
    texture: wgpu::Texture,
    view: wgpu::TextureView,
}

impl DisplayTarget {
    /// A 1x1 target; [`Visualizer::draw`] resizes it to its source.
    #[must_use]
    pub fn new(device: &wgpu::Device, label: &'static str) -> Self {
        let (texture, view) = create_display_texture(device, label, 1, 1);
        Self { label, texture, view }
    }

    /// The view egui draws.
    #[must_use]
    pub fn view(&self) -> &wgpu::TextureView {
        &self.view
    }

    /// The texture (for copies and read-backs).
    #[must_use]
    pub fn texture(&self) -> &wgpu::Texture {
        &self.texture
    }

    /// Size in texels.
    #[must_use]
    pub fn size(&self) -> (u32, u32) {
        (self.texture.width(), self.texture.height())
    }

    /// Re-creates the texture when `(width, height)` changed; returns whether it did (the
    /// egui registration must then be updated).
    fn ensure_size(&mut self, device: &wgpu::Device, width: u32, height: u32) -> bool {
        if self.size() == (width, height) {
            return false;
        }
        (self.texture, self.view) = create_display_texture(device, self.label, width, height);
        true
    }
}

fn create_display_texture(
    device: &wgpu::Device,
    label: &str,
    width: u32,
    height: u32,
) -> (wgpu::Texture, wgpu::TextureView) {
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d { width: width.max(1), height: height.max(1), depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: DISPLAY_FORMAT,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT
            | wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    });
    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
    (texture, view)
}

impl Visualizer {
    /// Compiles `visualize.wgsl` and builds one pipeline per source kind.
    #[must_use]
    pub fn new(device: &wgpu::Device) -> Self {
        let module = device.create_shader_module(wgpu::include_wgsl!("visualize.wgsl"));
        let pipelines = SourceKind::ALL
            .into_iter()
            .map(|kind| {
                let fragment = wgpu::ShaderStages::FRAGMENT;
                let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                    label: Some("visualize::bind_group_layout"),
                    entries: &[
                        entry(0, fragment, UNIFORM),
                        entry(kind.binding(), fragment, texture(kind.sample_type())),
                    ],
                });
                let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                    label: Some("visualize::pipeline_layout"),
                    bind_group_layouts: &[Some(&layout)],
                    immediate_size: 0,
                });
                let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                    label: Some("visualize::pipeline"),
                    layout: Some(&pipeline_layout),
                    vertex: wgpu::VertexState {
                        module: &module,
                        entry_point: Some("vs_main"),
                        compilation_options: wgpu::PipelineCompilationOptions::default(),
                        buffers: &[],
                    },
                    primitive: wgpu::PrimitiveState::default(),
                    depth_stencil: None,
                    multisample: wgpu::MultisampleState::default(),
                    fragment: Some(wgpu::FragmentState {
                        module: &module,
                        entry_point: Some(kind.entry_point()),
                        compilation_options: wgpu::PipelineCompilationOptions::default(),
                        targets: &[Some(wgpu::ColorTargetState {
                            format: DISPLAY_FORMAT,
                            blend: None,
                            write_mask: wgpu::ColorWrites::ALL,
                        })],
                    }),
                    multiview_mask: None,
                    cache: None,
                });
                KindPipeline { kind, layout, pipeline }
            })
            .collect();
        Self { pipelines }
    }

    /// Records a draw of `source` (array layer `layer`, mip 0) into `target`, resizing
    /// the target to the source. Returns whether the target was re-created (so its egui
    /// texture registration must be updated). `timestamp_writes` time the pass.
    ///
    /// # Errors
    /// When the source's format or usage cannot be read, or `layer` is out of range.
    pub fn draw(
        &self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        (source, layer): (&wgpu::Texture, u32),
        params: &VisualizeParams,
        target: &mut DisplayTarget,
        timestamp_writes: Option<wgpu::RenderPassTimestampWrites<'_>>,
    ) -> Result<bool, VisualizeError> {
        let format = source.format();
        let (kind, aspect) = SourceKind::of(format).ok_or(VisualizeError::Format(format))?;
        if !source.usage().contains(wgpu::TextureUsages::TEXTURE_BINDING) {
            return Err(VisualizeError::NotBindable);
        }
        let layers = source.depth_or_array_layers();
        if layer >= layers {
            return Err(VisualizeError::Layer { layer, layers });
        }
        let pipeline =
            self.pipelines.iter().find(|p| p.kind == kind).ok_or(VisualizeError::Format(format))?;
        let resized = target.ensure_size(device, source.width(), source.height());

        let source_view = source.create_view(&wgpu::TextureViewDescriptor {
            label: Some("visualize::source"),
            dimension: Some(wgpu::TextureViewDimension::D2),
            aspect,
            base_mip_level: 0,
            mip_level_count: Some(1),
            base_array_layer: layer,
            array_layer_count: Some(1),
            ..Default::default()
        });
        let uniforms = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("visualize::params"),
            contents: bytemuck::bytes_of(&GpuParams::new(params)),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("visualize::bind_group"),
            layout: &pipeline.layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: uniforms.as_entire_binding() },
                wgpu::BindGroupEntry {
                    binding: kind.binding(),
                    resource: wgpu::BindingResource::TextureView(&source_view),
                },
            ],
        });
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("visualize::pass"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &target.view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store: wgpu::StoreOp::Store,
                },
            })],
            timestamp_writes,
            ..Default::default()
        });
        pass.set_pipeline(&pipeline.pipeline);
        pass.set_bind_group(0, &bind_group, &[]);
        pass.draw(0..3, 0..1);
        Ok(resized)
    }
}

/// Whether a format holds linear values (so an RGB view must sRGB-encode them): float,
/// sRGB and depth formats do; plain `Unorm` formats are taken to hold display values.
#[must_use]
pub fn holds_linear_values(format: wgpu::TextureFormat) -> bool {
    format.is_srgb()
        || !matches!(
            format,
            wgpu::TextureFormat::Rgba8Unorm
                | wgpu::TextureFormat::Bgra8Unorm
                | wgpu::TextureFormat::Rgb10a2Unorm
        )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shader_validates_with_naga() {
        let module = naga::front::wgsl::parse_str(include_str!("visualize.wgsl"))
            .unwrap_or_else(|e| panic!("{}", e.emit_to_string(include_str!("visualize.wgsl"))));
        naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all())
            .validate(&module)
            .unwrap_or_else(|e| panic!("visualize.wgsl: {e:?}"));
    }

    /// `GpuParams`' field offsets and size are those naga gives `Params` in the WGSL.
    #[test]
    fn params_match_the_wgsl() {
        use std::mem::offset_of;
        let module = naga::front::wgsl::parse_str(include_str!("visualize.wgsl")).expect("parses");
        let (_, ty) = module.types.iter().find(|(_, t)| t.name.as_deref() == Some("Params")).expect("Params");
        let naga::TypeInner::Struct { members, span } = &ty.inner else { panic!("Params is not a struct") };
        let wgsl: Vec<usize> = members.iter().map(|m| m.offset as usize).collect();
        let rust = [
            offset_of!(GpuParams, channel),
            offset_of!(GpuParams, colormap),
            offset_of!(GpuParams, encode_srgb),
            offset_of!(GpuParams, _pad),
            offset_of!(GpuParams, range_min),
            offset_of!(GpuParams, range_max),
            offset_of!(GpuParams, _pad2),
        ];
        assert_eq!(wgsl, rust);
        assert_eq!(*span as usize, std::mem::size_of::<GpuParams>());
    }

    #[test]
    fn params_pack_channel_and_encoding() {
        let params = VisualizeParams {
            channels: Channels::Single(9),
            range_min: -1.0,
            range_max: 2.0,
            colormap: Colormap::Turbo,
        };
        let gpu = GpuParams::new(&params);
        assert_eq!((gpu.channel, gpu.colormap, gpu.encode_srgb), (3, 2, 0), "channel clamps to A");
        let rgb = GpuParams::new(&VisualizeParams { channels: Channels::Rgb { linear: true }, ..params });
        assert_eq!((rgb.channel, rgb.encode_srgb), (4, 1));
    }

    /// A headless device of the passes (lavapipe where there is no GPU).
    fn gpu() -> proxygi_passes::Gpu {
        proxygi_passes::Gpu::new_headless().unwrap_or_else(|e| panic!("this test needs a wgpu device: {e}"))
    }

    /// An `R32Float` row texture holding `values`.
    fn row_texture(gpu: &proxygi_passes::Gpu, values: &[f32]) -> wgpu::Texture {
        use wgpu::util::DeviceExt as _;
        gpu.device.create_texture_with_data(
            &gpu.queue,
            &wgpu::TextureDescriptor {
                label: Some("visualize::test_source"),
                size: wgpu::Extent3d { width: values.len() as u32, height: 1, depth_or_array_layers: 1 },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::R32Float,
                usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_SRC,
                view_formats: &[],
            },
            wgpu::util::TextureDataOrder::LayerMajor,
            bytemuck::cast_slice(values),
        )
    }

    fn draw(gpu: &proxygi_passes::Gpu, source: &wgpu::Texture, params: &VisualizeParams) -> Vec<u8> {
        let visualizer = Visualizer::new(&gpu.device);
        let mut target = DisplayTarget::new(&gpu.device, "visualize::test_target");
        let mut encoder = gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor::default());
        let recreated =
            visualizer.draw(&gpu.device, &mut encoder, (source, 0), params, &mut target, None).expect("draw");
        assert!(recreated, "the 1x1 target grows to the source");
        gpu.queue.submit([encoder.finish()]);
        assert_eq!(target.size(), (source.width(), source.height()));
        proxygi_passes::readback::read_texture_bytes(&gpu.device, &gpu.queue, target.texture(), "test target")
            .expect("read back")
    }

    #[test]
    fn gpu_colour_maps_match_the_cpu_ones() {
        let gpu = gpu();
        // Values over and beyond the range [-1, 3], so clamping is exercised too.
        let values: Vec<f32> = (0..24).map(|i| -1.5 + 5.0 * i as f32 / 23.0).collect();
        let source = row_texture(&gpu, &values);
        for colormap in Colormap::ALL {
            let params =
                VisualizeParams { channels: Channels::Single(0), range_min: -1.0, range_max: 3.0, colormap };
            let bytes = draw(&gpu, &source, &params);
            for (i, v) in values.iter().enumerate() {
                let want = colormap.eval((v + 1.0) / 4.0).map(|c| c * 255.0);
                let got = &bytes[4 * i..4 * i + 3];
                // Unorm8 rounding (half a step) plus f32 polynomial evaluation order on the
                // GPU (fused multiply-adds): one step of 1/255.
                for (g, w) in got.iter().zip(want) {
                    assert!(
                        (f32::from(*g) - w).abs() <= 1.0,
                        "{colormap:?} at {v}: GPU {got:?}, CPU {want:?}"
                    );
                }
                assert_eq!(bytes[4 * i + 3], 255, "opaque");
            }
        }
    }

    #[test]
    fn gpu_rgb_mode_encodes_linear_values_and_flags_non_finite_ones() {
        let gpu = gpu();
        let source = row_texture(&gpu, &[0.0, 0.5, 1.0, f32::NAN, f32::INFINITY]);
        let params = VisualizeParams {
            channels: Channels::Rgb { linear: true },
            range_min: 0.0,
            range_max: 1.0,
            colormap: Colormap::Grey,
        };
        let bytes = draw(&gpu, &source, &params);
        // An R32Float texel loads as (r, 0, 0, 1); sRGB(0.5) = 0.7354 = 187.5 / 255.
        assert_eq!(&bytes[0..4], &[0, 0, 0, 255]);
        assert!((i32::from(bytes[4]) - 188).abs() <= 1, "sRGB(0.5) = {}", bytes[4]);
        assert_eq!(&bytes[8..12], &[255, 0, 0, 255]);
        assert_eq!(&bytes[12..16], &[255, 0, 255, 255], "NaN shows magenta");
        assert_eq!(&bytes[16..20], &[255, 0, 255, 255], "infinity shows magenta");
    }

    #[test]
    fn source_kinds_follow_the_format() {
        use wgpu::TextureFormat as F;
        assert_eq!(SourceKind::of(F::Rgba32Float).map(|k| k.0), Some(SourceKind::Float));
        assert_eq!(SourceKind::of(F::Depth32Float).map(|k| k.0), Some(SourceKind::Depth));
        assert_eq!(
            SourceKind::of(F::Depth24PlusStencil8),
            Some((SourceKind::Depth, wgpu::TextureAspect::DepthOnly))
        );
        assert_eq!(SourceKind::of(F::R32Uint).map(|k| k.0), Some(SourceKind::Uint));
        assert!(holds_linear_values(F::Rgba16Float));
        assert!(holds_linear_values(F::Rgba8UnormSrgb));
        assert!(!holds_linear_values(F::Rgba8Unorm));
    }
}
