//! Per-mesh albedo: the base colour factor and, where the mesh has one, its sRGB texture
//! (uploaded with a CPU-built mip chain so minified textures do not alias).

use std::sync::Arc;

use bytemuck::{Pod, Zeroable};
use proxygi_scene::{RenderMesh, Texture};
use wgpu::util::DeviceExt as _;

/// `Material` in receivers.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(crate) struct GpuMaterial {
    /// rgb: linear albedo factor; a: 1 to multiply by the texture, 0 to ignore it.
    pub albedo: [f32; 4],
    /// x: the mesh's object id (`accumulate::gpu_data::object_id`), which the receivers
    /// store in their position's w; yzw: padding.
    pub object: [f32; 4],
}

const _: () = assert!(std::mem::size_of::<GpuMaterial>() == 32);

/// The scene's material bind groups, one per mesh, in mesh order.
pub struct SceneMaterials {
    pub(crate) bind_groups: Vec<wgpu::BindGroup>,
    textures: Vec<wgpu::Texture>,
    uniforms: Vec<wgpu::Buffer>,
}

impl SceneMaterials {
    /// Uploads the materials of `meshes`; textures shared between meshes (the same `Arc`)
    /// are uploaded once.
    pub(crate) fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        layout: &wgpu::BindGroupLayout,
        sampler: &wgpu::Sampler,
        meshes: &[RenderMesh],
    ) -> Self {
        let white = Arc::new(Texture { width: 1, height: 1, rgba8: vec![255; 4] });
        let mut sources: Vec<Arc<Texture>> = vec![Arc::clone(&white)];
        let mut textures = vec![upload_texture(device, queue, &white, "receivers::white")];
        let mut views = vec![textures[0].create_view(&wgpu::TextureViewDescriptor::default())];
        let mut bind_groups = Vec::with_capacity(meshes.len());
        let mut uniforms = Vec::with_capacity(meshes.len());
        for mesh in meshes {
            let slot = match &mesh.texture {
                None => 0,
                Some(texture) => match sources.iter().position(|t| Arc::ptr_eq(t, texture)) {
                    Some(slot) => slot,
                    None => {
                        let label = format!("receivers::texture[{}]", mesh.name);
                        let uploaded = upload_texture(device, queue, texture, &label);
                        views.push(uploaded.create_view(&wgpu::TextureViewDescriptor::default()));
                        textures.push(uploaded);
                        sources.push(Arc::clone(texture));
                        sources.len() - 1
                    }
                },
            };
            let material = GpuMaterial {
                albedo: [
                    mesh.albedo.x,
                    mesh.albedo.y,
                    mesh.albedo.z,
                    if mesh.texture.is_some() { 1.0 } else { 0.0 },
                ],
                object: [crate::accumulate::gpu_data::object_id(mesh.object), 0.0, 0.0, 0.0],
            };
            let uniform = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("receivers::material"),
                contents: bytemuck::bytes_of(&material),
                usage: wgpu::BufferUsages::UNIFORM,
            });
            bind_groups.push(device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("receivers::material_bind_group"),
                layout,
                entries: &[
                    wgpu::BindGroupEntry { binding: 0, resource: uniform.as_entire_binding() },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: wgpu::BindingResource::TextureView(&views[slot]),
                    },
                    wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::Sampler(sampler) },
                ],
            }));
            uniforms.push(uniform);
        }
        Self { bind_groups, textures, uniforms }
    }

    /// GPU bytes of the textures and uniforms.
    #[must_use]
    pub fn gpu_bytes(&self) -> u64 {
        self.textures.iter().map(crate::gpu::texture_bytes).sum::<u64>()
            + self.uniforms.iter().map(wgpu::Buffer::size).sum::<u64>()
    }
}

/// Uploads `texture` as `Rgba8UnormSrgb` with a full mip chain.
fn upload_texture(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &Texture,
    label: &str,
) -> wgpu::Texture {
    let levels = mip_chain(texture);
    let gpu = device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d { width: texture.width, height: texture.height, depth_or_array_layers: 1 },
        mip_level_count: u32::try_from(levels.len()).unwrap_or(1),
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba8UnormSrgb,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    for (mip, level) in (0..).zip(&levels) {
        queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &gpu,
                mip_level: mip,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            &level.rgba8,
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(4 * level.width),
                rows_per_image: Some(level.height),
            },
            wgpu::Extent3d { width: level.width, height: level.height, depth_or_array_layers: 1 },
        );
    }
    gpu
}

/// Mip levels 0.. of `texture`, each a 2x2 box filter of the previous one in linear
/// light (odd sizes round down, the last row/column is dropped), down to 1x1.
fn mip_chain(texture: &Texture) -> Vec<Texture> {
    let mut levels = vec![texture.clone()];
    while let Some(last) = levels.last() {
        if last.width == 1 && last.height == 1 {
            break;
        }
        let width = (last.width / 2).max(1);
        let height = (last.height / 2).max(1);
        let mut rgba8 = Vec::with_capacity(width as usize * height as usize * 4);
        for y in 0..height {
            for x in 0..width {
                for c in 0..4 {
                    let mut sum = 0.0;
                    for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                        let sx = (2 * x + dx).min(last.width - 1);
                        let sy = (2 * y + dy).min(last.height - 1);
                        let byte = last.rgba8[((sy * last.width + sx) * 4 + c) as usize];
                        sum += if c < 3 { srgb_to_linear(byte) } else { f32::from(byte) / 255.0 };
                    }
                    let mean = sum / 4.0;
                    let encoded = if c < 3 { linear_to_srgb(mean) } else { mean };
                    // The value lies in [0, 1]: the cast cannot truncate.
                    rgba8.push((encoded * 255.0).round().clamp(0.0, 255.0) as u8);
                }
            }
        }
        levels.push(Texture { width, height, rgba8 });
    }
    levels
}

/// The sRGB transfer function's inverse (IEC 61966-2-1).
fn srgb_to_linear(byte: u8) -> f32 {
    let c = f32::from(byte) / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// The sRGB transfer function (IEC 61966-2-1).
fn linear_to_srgb(c: f32) -> f32 {
    if c <= 0.003_130_8 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mip_chain_halves_to_one_texel_and_averages_in_linear_light() {
        // Black and white checker: the mean is linear 0.5, sRGB byte 188.
        let texture = Texture {
            width: 4,
            height: 2,
            rgba8: [0u8, 255, 0, 255, 255, 0, 255, 0].iter().flat_map(|&v| [v, v, v, 255]).collect(),
        };
        let levels = mip_chain(&texture);
        let sizes: Vec<_> = levels.iter().map(|l| (l.width, l.height)).collect();
        assert_eq!(sizes, vec![(4, 2), (2, 1), (1, 1)]);
        assert_eq!(&levels[2].rgba8, &[188, 188, 188, 255]);
        for byte in 0..=255u8 {
            let back = (linear_to_srgb(srgb_to_linear(byte)) * 255.0).round() as u8;
            assert_eq!(back, byte);
        }
    }
}
