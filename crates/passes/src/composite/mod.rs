//! The final image (PG07 eq. 10 times the diffuse BRDF): `albedo / pi * (direct +
//! indirect)` where a receiver exists, the environment behind (its equirect image when it
//! has one, else its SH radiance per view ray), then exposure (`2^EV`), the ACES filmic
//! tone map (Stephen Hill's fit) and sRGB encoding into an `Rgba8Unorm` texture (shown
//! through an `Rgba8UnormSrgb` view) the app shows and saves; a linear `Rgba32Float` beauty
//! (unexposed radiance, `a` = coverage) goes to the EXR.
//!
//! The arithmetic is `composite.wgsl`, run per display pixel by the resolve
//! (`accumulate/resolve/`), which writes these targets; this module holds its uniform,
//! targets and environment texture.

use bytemuck::{Pod, Zeroable};
use glam::{UVec2, Vec3};
use proxygi_scene::Environment;

use crate::buffers::{self, BufferId, NamedBuffer};
use crate::view::FrameView;

/// `composite.wgsl`: the composite's functions, included by the resolve.
pub(crate) const SHADER: &str = include_str!("composite.wgsl");

/// Format of [`CompositeTargets::beauty`].
pub const BEAUTY_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;
/// Format of [`CompositeTargets::display`]: sRGB-encoded bytes written by a compute pass
/// (storage textures cannot be sRGB).
pub const DISPLAY_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
/// Format of [`CompositeTargets::display_view`]: the same bytes, decoded when sampled.
pub const DISPLAY_VIEW_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// `Composite` in composite.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(crate) struct GpuComposite {
    pub world_from_clip: [f32; 16],
    pub eye: [f32; 4],
    pub exposure_env: [f32; 4],
    pub size: [f32; 4],
    pub sh: [[f32; 4]; 16],
}

const _: () = assert!(std::mem::size_of::<GpuComposite>() == 368);

/// How the final image is made from the irradiance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CompositeSettings {
    /// Exposure in stops: the radiance is multiplied by `2^exposure_ev` before the tone map.
    pub exposure_ev: f32,
    /// Multiplier of the environment image's radiance (the SH passed to
    /// [`CompositePass::encode`] has it applied already).
    pub env_intensity: f32,
    /// Extra rotation of the environment image about +Y, degrees, on top of the scene's
    /// (the SH has it applied already).
    pub env_rotation_deg: f32,
    /// Draw the environment behind the receivers (else black).
    pub show_background: bool,
}

/// The composite's outputs at display resolution.
#[derive(Debug)]
pub struct CompositeTargets {
    pub size: UVec2,
    /// Linear radiance (`rgb`), coverage (`a`); `Rgba32Float`.
    pub beauty: wgpu::Texture,
    pub beauty_view: wgpu::TextureView,
    /// Tone-mapped, sRGB-encoded colour; [`DISPLAY_FORMAT`].
    pub display: wgpu::Texture,
    /// [`Self::display`] as [`DISPLAY_VIEW_FORMAT`] (for egui, which samples it).
    pub display_view: wgpu::TextureView,
    /// [`Self::display`] as [`DISPLAY_FORMAT`] (the resolve's storage binding).
    pub(crate) display_storage_view: wgpu::TextureView,
}

impl CompositeTargets {
    /// Allocates both targets.
    #[must_use]
    pub fn new(device: &wgpu::Device, size: UVec2) -> Self {
        let usage = wgpu::TextureUsages::STORAGE_BINDING
            | wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::COPY_SRC;
        let make = |id: BufferId, format, view_formats: &[wgpu::TextureFormat]| {
            crate::gpu::texture_2d(device, &id.name(), size, format, usage, view_formats)
        };
        let beauty = make(buffers::BEAUTY, BEAUTY_FORMAT, &[]);
        let display = make(buffers::FINAL, DISPLAY_FORMAT, &[DISPLAY_VIEW_FORMAT]);
        Self {
            size,
            beauty_view: beauty.create_view(&wgpu::TextureViewDescriptor::default()),
            display_view: display.create_view(&wgpu::TextureViewDescriptor {
                format: Some(DISPLAY_VIEW_FORMAT),
                // sRGB formats cannot be storage bound: this view is for sampling only.
                usage: Some(wgpu::TextureUsages::TEXTURE_BINDING),
                ..Default::default()
            }),
            display_storage_view: display.create_view(&wgpu::TextureViewDescriptor::default()),
            beauty,
            display,
        }
    }

    /// The beauty and the final image as [`NamedBuffer`]s.
    #[must_use]
    pub fn named(&self) -> [NamedBuffer; 2] {
        [NamedBuffer::new(buffers::BEAUTY, &self.beauty), NamedBuffer::new(buffers::FINAL, &self.display)]
    }

    /// GPU bytes of both targets.
    #[must_use]
    pub fn gpu_bytes(&self) -> u64 {
        crate::gpu::texture_bytes(&self.beauty) + crate::gpu::texture_bytes(&self.display)
    }
}

/// The environment on the GPU: its equirect image (or a 1x1 stand-in) and SH.
pub struct EnvironmentTexture {
    texture: wgpu::Texture,
    pub(crate) view: wgpu::TextureView,
    has_image: bool,
    image_intensity: f32,
    rotation_rad: f32,
}

impl EnvironmentTexture {
    /// Uploads `env`'s image (`Rgba32Float`, filtered) when it has one.
    #[must_use]
    pub fn new(device: &wgpu::Device, queue: &wgpu::Queue, env: &Environment) -> Self {
        let (width, height, texels) = match &env.image {
            Some(image) if image.width > 0 && image.height > 0 => (
                image.width,
                image.height,
                image.pixels.iter().map(|p| [p[0], p[1], p[2], 1.0]).collect::<Vec<[f32; 4]>>(),
            ),
            _ => (1, 1, vec![[0.0; 4]]),
        };
        let texture = crate::gpu::texture_2d(
            device,
            "composite::environment",
            UVec2::new(width, height),
            wgpu::TextureFormat::Rgba32Float,
            wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            &[],
        );
        queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            bytemuck::cast_slice(&texels),
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(16 * width),
                rows_per_image: Some(height),
            },
            wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
        );
        Self {
            view: texture.create_view(&wgpu::TextureViewDescriptor::default()),
            texture,
            has_image: env.image.is_some(),
            image_intensity: env.intensity,
            rotation_rad: env.rotation_y_deg.to_radians(),
        }
    }

    /// GPU bytes of the image.
    #[must_use]
    pub fn gpu_bytes(&self) -> u64 {
        crate::gpu::texture_bytes(&self.texture)
    }
}

/// What pixels without a receiver show; the discriminants are composite.wgsl's pipeline
/// constant `BACKGROUND` ([`crate::overrides`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) enum Background {
    Black = 0,
    ShRadiance = 1,
    Image = 2,
}

/// One frame's composite: where and how the final image is made.
#[derive(Clone, Copy)]
pub struct CompositeFrame<'a> {
    /// The camera of the frame (view rays of the background).
    pub view: &'a FrameView,
    /// The environment image behind the receivers.
    pub environment: &'a EnvironmentTexture,
    /// The environment's SH radiance with rotation and intensity applied (the background
    /// without an image).
    pub sh: &'a [Vec3; 16],
    /// Exposure and background settings.
    pub settings: &'a CompositeSettings,
    /// The final image and the linear beauty.
    pub targets: &'a CompositeTargets,
}

impl CompositeFrame<'_> {
    /// The background the pipeline draws.
    pub(crate) fn background(&self) -> Background {
        match (self.settings.show_background, self.environment.has_image) {
            (false, _) => Background::Black,
            (true, false) => Background::ShRadiance,
            (true, true) => Background::Image,
        }
    }

    /// The uniform of composite.wgsl.
    pub(crate) fn uniform(&self) -> GpuComposite {
        let rotation = self.environment.rotation_rad + self.settings.env_rotation_deg.to_radians();
        let size = self.targets.size;
        GpuComposite {
            world_from_clip: self.view.world_from_clip.to_cols_array(),
            eye: self.view.eye.extend(1.0).to_array(),
            exposure_env: [
                self.settings.exposure_ev.exp2(),
                self.environment.image_intensity * self.settings.env_intensity,
                rotation.cos(),
                rotation.sin(),
            ],
            size: [size.x as f32, size.y as f32, 0.0, 0.0],
            sh: self.sh.map(|c| c.extend(0.0).to_array()),
        }
    }
}
