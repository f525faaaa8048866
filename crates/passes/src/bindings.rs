//! Bind group layouts and bind groups, one constructor per kind of binding the passes and
//! the inspector use, so that each layout reads as its list of bindings.
//!
//! The passes describe their layouts as data ([`LayoutSpec`]) before creating them, so that a
//! test (`layout_check`) compares every entry with the WGSL globals of the shaders that bind it.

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

/// A bind group layout as data: its label and its entries.
#[derive(Clone, Debug)]
pub(crate) struct LayoutSpec {
    pub label: &'static str,
    pub entries: Vec<wgpu::BindGroupLayoutEntry>,
}

impl LayoutSpec {
    /// `types[i]` at binding `i`, visible to `visibility`.
    pub fn sequential(
        label: &'static str,
        visibility: wgpu::ShaderStages,
        types: &[wgpu::BindingType],
    ) -> Self {
        let entries =
            types.iter().enumerate().map(|(binding, ty)| entry(binding as u32, visibility, *ty)).collect();
        Self { label, entries }
    }

    /// `count` [`FLOAT_TEXTURE`]s at bindings `0..count`, visible to the fragment stage.
    pub fn textures(label: &'static str, count: usize) -> Self {
        Self::sequential(label, wgpu::ShaderStages::FRAGMENT, &vec![FLOAT_TEXTURE; count])
    }

    /// The layout on `device`.
    pub fn create(&self, device: &wgpu::Device) -> wgpu::BindGroupLayout {
        device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some(self.label),
            entries: &self.entries,
        })
    }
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

/// A bind group of `views` at bindings `0..views.len()` for a [`LayoutSpec::textures`].
#[must_use]
pub fn textures_bind_group(
    device: &wgpu::Device,
    label: &str,
    layout: &wgpu::BindGroupLayout,
    views: &[&wgpu::TextureView],
) -> wgpu::BindGroup {
    bind_group(device, label, layout, views.iter().map(|v| wgpu::BindingResource::TextureView(v)).collect())
}
