//! The exact lighting transfer on the GPU (docs/method.md section 5.2): `Ltilde_i(N)`, the
//! order-4 projection of `L(s) max(0, N.s)` ([`LitCosine`]), tabulated over the normal in a
//! cube-map array that group 0 binds (`lit_cosine` in `shade.wgsl`) and sampled bilinearly
//! (seamless across faces) by the passes that shade a receiver. With a sun split off
//! (section 5.1) the transfer is the sky's without it (`Lighting::of_environment`): the sun is
//! shaded separately, exactly.
//!
//! Layout: [`FACE`]^2 texels per face, `rgba32float`, 12 cubes of 6 faces. Cube `4 c + q`
//! holds coefficients `4 q .. 4 q + 3` of colour channel `c`, so a channel's `O . Ltilde` is
//! four `vec4` dot products. Face order and orientation are WebGPU's (and Vulkan's):
//! `+X, -X, +Y, -Y, +Z, -Z`, texel `(s, t)` of face `+X` at direction `(1, -t', -s')` with
//! `s' = 2 s - 1`, and so on ([`face_direction`]).

use std::sync::Arc;

use glam::DVec3;
use proxygi_core::lit_cosine::LitCosine;
use proxygi_core::shader::Lighting;

/// Texels per face side. `Ltilde(N)` is the cosine convolution of the lit sky, smooth in `N`
/// (a face texel spans under 3 degrees).
pub const FACE: u32 = 32;
/// Cubes in the array: 16 coefficients x 3 channels / 4 per texel.
const CUBES: u32 = 12;

/// The unit direction of texel `(x, y)` of cube face `face` (`+X, -X, +Y, -Y, +Z, -Z`), `size`
/// texels a side, at its centre.
#[must_use]
pub fn face_direction(face: u32, x: u32, y: u32, size: u32) -> DVec3 {
    let s = 2.0 * (f64::from(x) + 0.5) / f64::from(size) - 1.0;
    let t = 2.0 * (f64::from(y) + 0.5) / f64::from(size) - 1.0;
    let d = match face {
        0 => DVec3::new(1.0, -t, -s),
        1 => DVec3::new(-1.0, -t, s),
        2 => DVec3::new(s, 1.0, t),
        3 => DVec3::new(s, -1.0, -t),
        4 => DVec3::new(s, -t, 1.0),
        _ => DVec3::new(-s, -t, -1.0),
    };
    d.normalize()
}

/// The table's texels, layer after layer (`6 cube + face`), row-major.
fn texels(lit: &LitCosine, size: u32) -> Vec<[f32; 4]> {
    let per_face = (size * size) as usize;
    let mut out = vec![[0.0f32; 4]; per_face * 6 * CUBES as usize];
    for face in 0..6u32 {
        for y in 0..size {
            for x in 0..size {
                let ltilde = lit.at(face_direction(face, x, y, size));
                for cube in 0..CUBES as usize {
                    let (channel, quarter) = (cube / 4, cube % 4);
                    let texel = std::array::from_fn(|k| ltilde[4 * quarter + k][channel] as f32);
                    let layer = cube * 6 + face as usize;
                    out[layer * per_face + (y * size + x) as usize] = texel;
                }
            }
        }
    }
    out
}

/// The table's texture, view and sampler (group 0, bindings 5 and 6).
#[derive(Debug)]
pub(crate) struct LitCosineTable {
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    sampler: wgpu::Sampler,
    /// What the table was made from, to skip unchanged uploads.
    made_for: Option<Arc<LitCosine>>,
}

impl LitCosineTable {
    /// A 1-texel table of zeros, bound while the lighting has no exact transfer.
    pub fn new(device: &wgpu::Device, queue: &wgpu::Queue) -> Self {
        let (texture, view) = cube_array(device, queue, 1, &vec![[0.0; 4]; 6 * CUBES as usize]);
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("lit_cosine_table::sampler"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        Self { texture, view, sampler, made_for: None }
    }

    /// Tabulates `lighting`'s exact transfer when it has one and it changed; returns whether
    /// the texture was replaced (the bind group must be rebuilt).
    pub fn update(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, lighting: &Lighting) -> bool {
        let Some(lit) = lighting.lit_cosine() else { return false };
        if self.made_for.as_ref() == Some(lit) {
            return false;
        }
        let key = lit.clone();
        let data = texels(lit, FACE);
        if self.texture.width() == FACE {
            write_layers(queue, &self.texture, FACE, &data);
            self.made_for = Some(key);
            return false;
        }
        (self.texture, self.view) = cube_array(device, queue, FACE, &data);
        self.made_for = Some(key);
        true
    }

    pub fn view(&self) -> &wgpu::TextureView {
        &self.view
    }

    pub fn sampler(&self) -> &wgpu::Sampler {
        &self.sampler
    }
}

fn write_layers(queue: &wgpu::Queue, texture: &wgpu::Texture, size: u32, data: &[[f32; 4]]) {
    queue.write_texture(
        texture.as_image_copy(),
        bytemuck::cast_slice(data),
        wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(size * 16), rows_per_image: Some(size) },
        wgpu::Extent3d { width: size, height: size, depth_or_array_layers: 6 * CUBES },
    );
}

fn cube_array(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    size: u32,
    data: &[[f32; 4]],
) -> (wgpu::Texture, wgpu::TextureView) {
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("lit_cosine_table"),
        size: wgpu::Extent3d { width: size, height: size, depth_or_array_layers: 6 * CUBES },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba32Float,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    write_layers(queue, &texture, size, data);
    let view = texture.create_view(&wgpu::TextureViewDescriptor {
        label: Some("lit_cosine_table::view"),
        dimension: Some(wgpu::TextureViewDimension::CubeArray),
        ..Default::default()
    });
    (texture, view)
}
