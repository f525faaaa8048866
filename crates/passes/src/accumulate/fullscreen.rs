//! The accumulation's render pipelines: full-screen passes ([`fullscreen`]: one triangle,
//! fragment `fs`: the exponentiation of captured frames) and the splats' instanced bounding
//! meshes (`splat::geometry`), both built by [`render_pipeline`].

/// One triangle over the whole target (`fullscreen_vs` of `common.wgsl`, no vertex buffers).
pub(crate) fn fullscreen() -> Geometry<'static> {
    Geometry { vertex_entry: "fullscreen_vs", buffers: &[], primitive: wgpu::PrimitiveState::default() }
}

/// What the accumulation's render pipelines (full-screen and splats) differ in.
pub(crate) struct Geometry<'a> {
    pub vertex_entry: &'a str,
    pub buffers: &'a [Option<wgpu::VertexBufferLayout<'a>>],
    pub primitive: wgpu::PrimitiveState,
}

/// A render pipeline of `module`'s vertex entry of `geometry` and fragment `fs`, with the
/// pipeline `constants` for both stages, no depth, into `targets`.
pub(crate) fn render_pipeline(
    device: &wgpu::Device,
    label: &str,
    layout: &wgpu::PipelineLayout,
    module: &wgpu::ShaderModule,
    geometry: &Geometry<'_>,
    targets: &[Option<wgpu::ColorTargetState>],
    constants: &[(&str, f64)],
) -> wgpu::RenderPipeline {
    let options = wgpu::PipelineCompilationOptions { constants, ..Default::default() };
    crate::gpu::create_render_pipeline(
        device,
        &wgpu::RenderPipelineDescriptor {
            label: Some(label),
            layout: Some(layout),
            vertex: wgpu::VertexState {
                module,
                entry_point: Some(geometry.vertex_entry),
                compilation_options: options.clone(),
                buffers: geometry.buffers,
            },
            primitive: geometry.primitive,
            depth_stencil: None,
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module,
                entry_point: Some("fs"),
                compilation_options: options,
                targets,
            }),
            multiview_mask: None,
            cache: None,
        },
    )
}

/// Runs `pipeline` over the whole of the pass's targets.
pub(crate) fn draw(
    pass: &mut wgpu::RenderPass<'_>,
    pipeline: &wgpu::RenderPipeline,
    globals: &wgpu::BindGroup,
    textures: &wgpu::BindGroup,
) {
    pass.set_pipeline(pipeline);
    pass.set_bind_group(0, globals, &[]);
    pass.set_bind_group(1, textures, &[]);
    pass.draw(0..3, 0..1);
}
