//! The inputs every shading method binds as group 0 (`accumulate/common.wgsl`): the
//! technique's parameters, the lighting, the smoothly clamped shading tables, the proxy
//! list, what each proxy re-radiates (`Bounce::Shadowed`), the exact lighting transfer's
//! table (`TransferModel::Exact`, [`crate::lit_cosine_table`]) and the objects' far clusters
//! (`proxygi_core::far_field`), with the bind group over them.
//! One home for PG07's raster splatting, the tiled accumulation, the reshade fallback and the
//! vertex baseline.

use proxygi_core::bounce::{proxy_irradiance, BlockingPlane, Bounce, SkyAbovePlanes};
use proxygi_core::far_field::{clusters_for, Grouping};
use proxygi_core::shader::Lighting;
use proxygi_core::{Proxy, ShadeParams, ShadingTables};

use crate::accumulate::gpu_data::{GpuFarCluster, GpuLighting, GpuParams, GpuProxy, GpuProxyIrradiance};
use crate::accumulate::gpu_tables::GpuShadingTables;
use crate::bindings::{entry, storage_buffer, LayoutSpec, UNIFORM};
use crate::error::FrameError;
use crate::lit_cosine_table::LitCosineTable;

/// Group 0's layout: `params`, `lighting`, `shading_tables`, `proxies`, `proxy_irradiance`,
/// `lit_cosine` and its sampler, `far_clusters` (`common.wgsl`).
pub(crate) fn layout() -> LayoutSpec {
    let storage = storage_buffer(true);
    // Storage buffers stay out of the vertex stage (the splats read proxies as instances).
    let per_pixel = wgpu::ShaderStages::FRAGMENT | wgpu::ShaderStages::COMPUTE;
    LayoutSpec {
        label: "shading_inputs::layout",
        entries: vec![
            entry(0, wgpu::ShaderStages::VERTEX | per_pixel, UNIFORM),
            entry(1, per_pixel, UNIFORM),
            entry(2, per_pixel, storage),
            entry(3, per_pixel, storage),
            entry(4, per_pixel, storage),
            entry(
                5,
                per_pixel,
                wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Float { filterable: true },
                    view_dimension: wgpu::TextureViewDimension::CubeArray,
                    multisampled: false,
                },
            ),
            entry(6, per_pixel, wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering)),
            entry(7, per_pixel, storage),
        ],
    }
}

/// The proxy list on the GPU (storage buffer and splat instance buffer), each proxy's
/// re-radiated irradiance and the far clusters (at most one per proxy), grown as needed.
#[derive(Debug)]
struct ProxyBuffer {
    buffer: wgpu::Buffer,
    irradiance: wgpu::Buffer,
    far: wgpu::Buffer,
    capacity: u64,
}

impl ProxyBuffer {
    fn new(device: &wgpu::Device, capacity: u64) -> Self {
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("shading_inputs::proxies"),
            size: capacity * std::mem::size_of::<GpuProxy>() as u64,
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let irradiance = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("shading_inputs::proxy_irradiance"),
            size: capacity * std::mem::size_of::<GpuProxyIrradiance>() as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        // A tree of at most one leaf per proxy: fewer than two nodes per proxy.
        let far = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("shading_inputs::far_clusters"),
            size: 2 * capacity * std::mem::size_of::<GpuFarCluster>() as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Self { buffer, irradiance, far, capacity }
    }
}

/// Group 0 of every shading pass and the buffers behind it.
#[derive(Debug)]
pub(crate) struct ShadingInputs {
    layout: wgpu::BindGroupLayout,
    bind_group: wgpu::BindGroup,
    params: wgpu::Buffer,
    lighting: wgpu::Buffer,
    tables: GpuShadingTables,
    proxies: ProxyBuffer,
    lit_cosine: LitCosineTable,
    /// The latest `set_params`, for the shadowed bounce's per-proxy irradiance.
    shade: ShadeParams,
    environment: Lighting,
    /// The shadowed bounce's sky above the planes it was made for, kept until the lighting
    /// or the planes change.
    sky: Option<(Vec<BlockingPlane>, SkyAbovePlanes)>,
    /// The far clusters of the latest `upload_proxies`.
    far_cluster_count: u32,
}

impl ShadingInputs {
    /// The buffers for `tables` (unclamped, as `proxygi_tables::generate` makes them;
    /// smoothly clamped here for `params`), zero lighting and room for 64 proxies.
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        tables: &ShadingTables,
        params: &ShadeParams,
    ) -> Self {
        let uniform = |label, size| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        let layout = layout().create(device);
        let params_buffer = uniform("shading_inputs::params", std::mem::size_of::<GpuParams>() as u64);
        let lighting = uniform("shading_inputs::lighting", std::mem::size_of::<GpuLighting>() as u64);
        let tables = GpuShadingTables::new(device, queue, tables, params);
        let proxies = ProxyBuffer::new(device, 64);
        let lit_cosine = LitCosineTable::new(device, queue);
        let bind_group =
            bind_group(device, &layout, &params_buffer, &lighting, &tables, &proxies, &lit_cosine);
        let environment = Lighting::new([glam::Vec3::ZERO; 16]);
        Self {
            layout,
            bind_group,
            params: params_buffer,
            lighting,
            tables,
            proxies,
            lit_cosine,
            shade: *params,
            environment,
            sky: None,
            far_cluster_count: 0,
        }
    }

    /// Group 0's layout, for the passes' pipeline layouts.
    pub fn layout(&self) -> &wgpu::BindGroupLayout {
        &self.layout
    }

    /// Group 0.
    pub fn bind_group(&self) -> &wgpu::BindGroup {
        &self.bind_group
    }

    /// The proxy list (also the splats' instance buffer).
    pub fn proxy_buffer(&self) -> &wgpu::Buffer {
        &self.proxies.buffer
    }

    /// New parameters and lighting: the tables are re-clamped and re-uploaded only when
    /// `eta_shadow`, `eta_indirect` or `smooth_clamp` changed, the exact transfer's table only
    /// when the lighting's changed.
    pub fn set_params(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        params: &ShadeParams,
        lighting: &Lighting,
    ) {
        self.tables.update(queue, params);
        if self.lit_cosine.update(device, queue, lighting) {
            self.rebuild_bind_group(device);
        }
        queue.write_buffer(&self.lighting, 0, bytemuck::bytes_of(&GpuLighting::from(lighting)));
        self.shade = *params;
        if self.environment != *lighting {
            self.environment = lighting.clone();
            self.sky = None;
        }
    }

    fn rebuild_bind_group(&mut self, device: &wgpu::Device) {
        self.bind_group = bind_group(
            device,
            &self.layout,
            &self.params,
            &self.lighting,
            &self.tables,
            &self.proxies,
            &self.lit_cosine,
        );
    }

    /// The frame's `Params` uniform.
    pub fn write_params(&self, queue: &wgpu::Queue, params: &GpuParams) {
        queue.write_buffer(&self.params, 0, bytemuck::bytes_of(params));
    }

    /// Uploads the proxies, growing the buffers (and rebuilding the bind group) when needed,
    /// and under [`Bounce::Shadowed`] what each re-radiates, shadowed by the others and by
    /// `planes` ([`proxy_irradiance`] with the clamped tables); returns their count.
    ///
    /// # Errors
    /// [`FrameError::TooManyProxies`] when they do not fit one storage binding.
    pub fn upload_proxies(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        proxies: &[Proxy],
        planes: &[BlockingPlane],
    ) -> Result<u32, FrameError> {
        let stride = [
            std::mem::size_of::<GpuProxyIrradiance>(),
            std::mem::size_of::<GpuProxy>(),
            2 * std::mem::size_of::<GpuFarCluster>(),
        ]
        .into_iter()
        .max()
        .unwrap_or(0) as u64;
        let limits = device.limits();
        let max = limits.max_storage_buffer_binding_size.min(limits.max_buffer_size) / stride;
        let count = proxies.len() as u64;
        if count > max {
            return Err(FrameError::TooManyProxies { count: proxies.len(), max });
        }
        if count > self.proxies.capacity {
            self.proxies = ProxyBuffer::new(device, count.next_power_of_two().min(max));
            self.rebuild_bind_group(device);
        }
        if !proxies.is_empty() {
            let gpu: Vec<GpuProxy> = proxies.iter().map(GpuProxy::from).collect();
            queue.write_buffer(&self.proxies.buffer, 0, bytemuck::cast_slice(&gpu));
        }
        let mut irradiance = None;
        if self.shade.bounce == Bounce::Shadowed && !proxies.is_empty() {
            if self.sky.as_ref().is_none_or(|(made_for, _)| made_for != planes) {
                self.sky = Some((planes.to_vec(), SkyAbovePlanes::new(&self.environment, planes)));
            }
            let sky = self.sky.as_ref().map(|(_, sky)| sky).expect("made above");
            let lit = proxy_irradiance(proxies, sky, &self.shade, self.tables.clamped());
            let gpu: Vec<GpuProxyIrradiance> = lit.iter().map(GpuProxyIrradiance::from).collect();
            queue.write_buffer(&self.proxies.irradiance, 0, bytemuck::cast_slice(&gpu));
            irradiance = Some(lit);
        }
        let far = clusters_for(
            &self.shade,
            proxies,
            irradiance.as_deref(),
            self.environment.irradiance(),
            Grouping::Objects,
        );
        if !far.is_empty() {
            let gpu: Vec<GpuFarCluster> = far.iter().map(GpuFarCluster::from).collect();
            queue.write_buffer(&self.proxies.far, 0, bytemuck::cast_slice(&gpu));
        }
        self.far_cluster_count = u32::try_from(far.len()).unwrap_or(u32::MAX);
        // `count <= max`, and `max` fits u32 for every real device; saturate regardless.
        Ok(u32::try_from(count).unwrap_or(u32::MAX))
    }

    /// The far clusters of the latest [`ShadingInputs::upload_proxies`], for `Params`.
    pub fn far_cluster_count(&self) -> u32 {
        self.far_cluster_count
    }

    /// The tables on the GPU (smoothly clamped for the current parameters): the ones a CPU
    /// reference must shade with to match the passes.
    pub fn shading_tables(&self) -> &ShadingTables {
        self.tables.clamped()
    }

    /// How many times the tables were uploaded (1 plus one per change of the clamping).
    pub fn table_uploads(&self) -> u32 {
        self.tables.uploads()
    }
}

fn bind_group(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    params: &wgpu::Buffer,
    lighting: &wgpu::Buffer,
    tables: &GpuShadingTables,
    proxies: &ProxyBuffer,
    lit_cosine: &LitCosineTable,
) -> wgpu::BindGroup {
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("shading_inputs::bind_group"),
        layout,
        entries: &[
            wgpu::BindGroupEntry { binding: 0, resource: params.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 1, resource: lighting.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 2, resource: tables.buffer().as_entire_binding() },
            wgpu::BindGroupEntry { binding: 3, resource: proxies.buffer.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 4, resource: proxies.irradiance.as_entire_binding() },
            wgpu::BindGroupEntry {
                binding: 5,
                resource: wgpu::BindingResource::TextureView(lit_cosine.view()),
            },
            wgpu::BindGroupEntry {
                binding: 6,
                resource: wgpu::BindingResource::Sampler(lit_cosine.sampler()),
            },
            wgpu::BindGroupEntry { binding: 7, resource: proxies.far.as_entire_binding() },
        ],
    })
}
