//! Bind group layouts and bind groups, one constructor per kind of binding the passes and
//! the inspector use, so that each layout reads as its list of bindings.

/// A uniform buffer binding (`var<uniform>`).
pub const UNIFORM: wgpu::BindingType = wgpu::BindingType::Buffer {
    ty: wgpu::BufferBindingType::Uniform,
    has_dynamic_offset: false,
    min_binding_size: None,
};

/// A storage buffer binding (`var<storage, read>` or `var<storage, read_write>`).
#[must_use]
pub const fn storage_buffer(read_only: bool) -> wgpu::BindingType {
    wgpu::BindingType::Buffer {
        ty: wgpu::BufferBindingType::Storage { read_only },
        has_dynamic_offset: false,
        min_binding_size: None,
    }
}

/// A 2D texture binding of `sample_type`.
#[must_use]
pub const fn texture(sample_type: wgpu::TextureSampleType) -> wgpu::BindingType {
    wgpu::BindingType::Texture {
        sample_type,
        view_dimension: wgpu::TextureViewDimension::D2,
        multisampled: false,
    }
}

/// An unfilterable 2D float texture binding (`texture_2d<f32>` read with `textureLoad`).
pub const FLOAT_TEXTURE: wgpu::BindingType = texture(wgpu::TextureSampleType::Float { filterable: false });

/// A write-only 2D storage texture binding of `format` (`texture_storage_2d<format, write>`).
#[must_use]
pub const fn storage_texture(format: wgpu::TextureFormat) -> wgpu::BindingType {
    wgpu::BindingType::StorageTexture {
        access: wgpu::StorageTextureAccess::WriteOnly,
        format,
        view_dimension: wgpu::TextureViewDimension::D2,
    }
}

/// The layout entry of `ty` at `binding`, visible to `visibility`.
#[must_use]
pub const fn entry(
    binding: u32,
    visibility: wgpu::ShaderStages,
    ty: wgpu::BindingType,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry { binding, visibility, ty, count: None }
}

/// A bind group layout with `types[i]` at binding `i`, visible to `visibility`.
#[must_use]
pub fn layout(
    device: &wgpu::Device,
    label: &str,
    visibility: wgpu::ShaderStages,
    types: &[wgpu::BindingType],
) -> wgpu::BindGroupLayout {
    let entries: Vec<wgpu::BindGroupLayoutEntry> =
        types.iter().enumerate().map(|(binding, ty)| entry(binding as u32, visibility, *ty)).collect();
    device
        .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some(label), entries: &entries })
}

/// A bind group layout of `count` [`FLOAT_TEXTURE`]s at bindings `0..count`, visible to the
/// fragment stage.
#[must_use]
pub fn textures_layout(device: &wgpu::Device, label: &str, count: usize) -> wgpu::BindGroupLayout {
    layout(device, label, wgpu::ShaderStages::FRAGMENT, &vec![FLOAT_TEXTURE; count])
}

/// A bind group with `resources[i]` at binding `i`.
#[must_use]
pub fn bind_group(
    device: &wgpu::Device,
    label: &str,
    layout: &wgpu::BindGroupLayout,
    resources: Vec<wgpu::BindingResource<'_>>,
) -> wgpu::BindGroup {
    let entries: Vec<wgpu::BindGroupEntry> = resources
        .into_iter()
        .enumerate()
        .map(|(binding, resource)| wgpu::BindGroupEntry { binding: binding as u32, resource })
        .collect();
    device.create_bind_group(&wgpu::BindGroupDescriptor { label: Some(label), layout, entries: &entries })
}

/// A bind group of `views` at bindings `0..views.len()` for a [`textures_layout`].
#[must_use]
pub fn textures_bind_group(
    device: &wgpu::Device,
    label: &str,
    layout: &wgpu::BindGroupLayout,
    views: &[&wgpu::TextureView],
) -> wgpu::BindGroup {
    bind_group(device, label, layout, views.iter().map(|v| wgpu::BindingResource::TextureView(v)).collect())
}
