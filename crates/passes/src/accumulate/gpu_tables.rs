//! The shading tables on the GPU: one storage buffer in `proxygi_tables::gpu`'s layout, read
//! by `tables.wgsl`'s lookups.
//!
//! The tables depend on the parameters only through the smooth clamping at
//! `sin(theta) = 1/eta` (PG07 section 4.1: the four entries around `1/eta` re-weighted smoothly
//! to zero, those below zeroed), so they are re-clamped and re-uploaded only when
//! `eta_shadow`, `eta_indirect` or `smooth_clamp` change.

use proxygi_core::{ShadeParams, ShadingTables};

/// What the uploaded tables were clamped for.
#[derive(Clone, Copy, Debug, PartialEq)]
struct ClampKey {
    eta_shadow: f32,
    eta_indirect: f32,
    smooth_clamp: bool,
}

impl From<&ShadeParams> for ClampKey {
    fn from(p: &ShadeParams) -> Self {
        Self { eta_shadow: p.eta_shadow, eta_indirect: p.eta_indirect, smooth_clamp: p.smooth_clamp }
    }
}

/// The unclamped tables, the clamped copy on the GPU and its buffer.
#[derive(Debug)]
pub(crate) struct GpuShadingTables {
    base: ShadingTables,
    clamped: ShadingTables,
    key: ClampKey,
    buffer: wgpu::Buffer,
    uploads: u32,
}

/// `base` clamped as `params` ask (`smooth_clamp` off: unchanged).
fn clamp_for(base: &ShadingTables, params: &ShadeParams) -> ShadingTables {
    if params.smooth_clamp {
        proxygi_tables::smooth_clamp(base, params.eta_shadow, params.eta_indirect)
    } else {
        base.clone()
    }
}

impl GpuShadingTables {
    /// Clamps `base` for `params` and uploads it.
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        base: &ShadingTables,
        params: &ShadeParams,
    ) -> Self {
        let clamped = clamp_for(base, params);
        let packed = proxygi_tables::gpu::pack(&clamped);
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("accumulate::shading_tables"),
            size: packed.bytes().len() as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        queue.write_buffer(&buffer, 0, packed.bytes());
        Self { base: base.clone(), clamped, key: ClampKey::from(params), buffer, uploads: 1 }
    }

    /// Re-clamps and re-uploads when the clamping parameters changed. The packed size depends
    /// on the table lengths only, so the buffer (and every bind group holding it) stays.
    pub fn update(&mut self, queue: &wgpu::Queue, params: &ShadeParams) {
        let key = ClampKey::from(params);
        if key == self.key {
            return;
        }
        self.clamped = clamp_for(&self.base, params);
        queue.write_buffer(&self.buffer, 0, proxygi_tables::gpu::pack(&self.clamped).bytes());
        self.key = key;
        self.uploads += 1;
    }

    /// The storage buffer.
    pub fn buffer(&self) -> &wgpu::Buffer {
        &self.buffer
    }

    /// The tables as uploaded.
    pub fn clamped(&self) -> &ShadingTables {
        &self.clamped
    }

    /// How many times the tables were uploaded (for the re-upload test).
    pub fn uploads(&self) -> u32 {
        self.uploads
    }
}
