//! The receiver buffers (PG07 section 4, "receiver setup"): world position and
//! `(N_p, z_p)` per pixel, at display resolution and at the coarser receiver-buffer
//! resolution.

use glam::{Mat4, UVec2};

use crate::buffers::{self, BufferId, NamedBuffer};

/// Format of [`ReceiverTargets::position`] and [`ReceiverTargets::normal_depth`].
pub const RECEIVER_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;
/// Format of [`ReceiverTargets::albedo`] (linear albedo; `a` = 1 where a receiver exists).
pub const ALBEDO_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// Format of [`ReceiverTargets::depth`].
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// The receiver-buffer size for a display of `display` pixels and `scale` display pixels
/// per receiver texel per axis: `ceil(display / scale)`.
///
/// Receiver texel `(i, j)` has its centre at display pixel coordinates
/// `((i + 0.5) * scale, (j + 0.5) * scale)` (row 0 at the top); when `scale` does not
/// divide the display size, the last row and column reach past the display's edge.
///
/// # Panics
/// If `scale` is 0.
#[must_use]
pub fn receiver_size(display: UVec2, scale: u32) -> UVec2 {
    assert!(scale >= 1, "receiver scale must be at least 1");
    (display + UVec2::splat(scale - 1)) / scale
}

/// The clip-space adjustment that maps display clip space onto a receiver buffer of
/// `scale` display pixels per texel ([`receiver_size`]); identity when `scale` divides the
/// display size. `clip_from_world_receiver = receiver_from_display_clip(..) *
/// clip_from_world_display`.
#[must_use]
pub fn receiver_from_display_clip(display: UVec2, scale: u32) -> Mat4 {
    let covered = (receiver_size(display, scale) * scale).as_vec2();
    let s = display.as_vec2() / covered;
    // x: NDC -1 (left edge) stays fixed, the covered width maps to [-1, 1];
    // y: NDC +1 (top edge) stays fixed. Written for clip coordinates (times w).
    Mat4::from_cols_array(&[
        s.x,
        0.0,
        0.0,
        0.0,
        0.0,
        s.y,
        0.0,
        0.0,
        0.0,
        0.0,
        1.0,
        0.0,
        s.x - 1.0,
        1.0 - s.y,
        0.0,
        1.0,
    ])
}

/// The buffers of one set of receivers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ReceiverSet {
    pub position: BufferId,
    pub normal_depth: BufferId,
    /// The albedo, which only the display set has.
    pub albedo: Option<BufferId>,
    /// The label of the rasterization's depth buffer.
    pub depth: &'static str,
}

impl ReceiverSet {
    /// The receivers at display resolution.
    pub const DISPLAY: Self = Self {
        position: buffers::DISPLAY_POSITION,
        normal_depth: buffers::DISPLAY_NORMAL_DEPTH,
        albedo: Some(buffers::DISPLAY_ALBEDO),
        depth: "receivers.display.depth",
    };
    /// The receivers at receiver-buffer resolution.
    pub const COARSE: Self = Self {
        position: buffers::COARSE_POSITION,
        normal_depth: buffers::COARSE_NORMAL_DEPTH,
        albedo: None,
        depth: "receivers.coarse.depth",
    };
}

/// One set of receiver buffers.
///
/// - `position`: `Rgba32Float`, world-space `xyz`, `w` = 1 where a receiver exists and 0
///   for background.
/// - `normal_depth`: `Rgba32Float`, world-space unit normal `xyz` (facing the eye side of
///   the surface), `w` = eye-space depth `z_p = (p - e) . E` (PG07 section 4, `e` the eye,
///   `E` the unit view direction); all zero for background.
/// - `albedo` (display resolution only): linear albedo `rgb` (base colour factor times the
///   texture), `a` = 1 where a receiver exists.
///
/// All colour textures have `TEXTURE_BINDING | RENDER_ATTACHMENT | COPY_SRC | COPY_DST`
/// usage; read them with `textureLoad` (32-bit float textures are filterable only with
/// `FLOAT32_FILTERABLE`).
#[derive(Debug)]
pub struct ReceiverTargets {
    /// Which set these are.
    pub set: ReceiverSet,
    /// Size in texels.
    pub size: UVec2,
    /// Display pixels per texel per axis (1 for the display-resolution set).
    pub scale: u32,
    /// The transform these receivers were rasterized with in the latest frame (for the
    /// receiver buffer it includes [`receiver_from_display_clip`]).
    pub clip_from_world: Mat4,
    /// Display pixels by which texel `i`'s sample sits from `(i + 1/2) scale` along each axis:
    /// 0 when rasterized at this resolution; -1/2 when reduced from the display at an even
    /// scale (the display pixel nearest a cell's centre then lies up and left of it).
    pub sample_offset: f32,
    pub position: wgpu::Texture,
    pub position_view: wgpu::TextureView,
    pub normal_depth: wgpu::Texture,
    pub normal_depth_view: wgpu::TextureView,
    pub albedo: Option<wgpu::Texture>,
    pub albedo_view: Option<wgpu::TextureView>,
    /// The depth buffer of the rasterization.
    pub depth: wgpu::Texture,
    pub depth_view: wgpu::TextureView,
}

impl ReceiverTargets {
    /// Allocates the targets of `set` at `size` texels (`scale` display pixels per texel).
    ///
    /// # Panics
    /// If `size` has a zero component or `scale` is 0.
    #[must_use]
    pub fn new(device: &wgpu::Device, set: ReceiverSet, size: UVec2, scale: u32) -> Self {
        assert!(size.x > 0 && size.y > 0, "receiver targets need a non-empty size");
        assert!(scale >= 1, "receiver scale must be at least 1");
        let colour_usage = wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::RENDER_ATTACHMENT
            | wgpu::TextureUsages::COPY_SRC
            | wgpu::TextureUsages::COPY_DST;
        // The coarse set may be reduced from the display set by a compute pass.
        let receiver_usage = colour_usage | wgpu::TextureUsages::STORAGE_BINDING;
        let make =
            |label: &str, format, usage| crate::gpu::texture_2d(device, label, size, format, usage, &[]);
        let position = make(&set.position.name(), RECEIVER_FORMAT, receiver_usage);
        let normal_depth = make(&set.normal_depth.name(), RECEIVER_FORMAT, receiver_usage);
        let albedo = set.albedo.map(|albedo| make(&albedo.name(), ALBEDO_FORMAT, colour_usage));
        let depth = make(
            set.depth,
            DEPTH_FORMAT,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
        );
        let view = |t: &wgpu::Texture| t.create_view(&wgpu::TextureViewDescriptor::default());
        Self {
            set,
            size,
            scale,
            clip_from_world: Mat4::IDENTITY,
            sample_offset: 0.0,
            position_view: view(&position),
            normal_depth_view: view(&normal_depth),
            albedo_view: albedo.as_ref().map(view),
            depth_view: view(&depth),
            position,
            normal_depth,
            albedo,
            depth,
        }
    }

    /// The set's position and normal-depth textures as [`NamedBuffer`]s.
    #[must_use]
    pub fn named(&self) -> [NamedBuffer; 2] {
        [
            NamedBuffer::new(self.set.position, &self.position),
            NamedBuffer::new(self.set.normal_depth, &self.normal_depth),
        ]
    }

    /// The albedo texture as its [`NamedBuffer`], where the set has one.
    #[must_use]
    pub fn named_albedo(&self) -> Option<NamedBuffer> {
        Some(NamedBuffer::new(self.set.albedo?, self.albedo.as_ref()?))
    }

    /// GPU bytes of all textures of this set.
    #[must_use]
    pub fn gpu_bytes(&self) -> u64 {
        let mut textures = vec![&self.position, &self.normal_depth, &self.depth];
        textures.extend(self.albedo.as_ref());
        textures.into_iter().map(crate::gpu::texture_bytes).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{UVec2, Vec4};

    #[test]
    fn receiver_size_rounds_up() {
        assert_eq!(receiver_size(UVec2::new(1024, 768), 1), UVec2::new(1024, 768));
        assert_eq!(receiver_size(UVec2::new(1024, 768), 4), UVec2::new(256, 192));
        assert_eq!(receiver_size(UVec2::new(1023, 10), 4), UVec2::new(256, 3));
        assert_eq!(receiver_size(UVec2::new(5, 5), 8), UVec2::new(1, 1));
    }

    /// A display-space point at pixel coordinates `(px, py)` must land on receiver texel
    /// coordinates `(px / scale, py / scale)`: texel centres sit at display pixel
    /// `(i + 0.5) * scale`. Exact up to f32 rounding of a few operations.
    #[test]
    fn receiver_clip_keeps_texel_centres_on_the_display_grid() {
        let display = UVec2::new(1023, 17);
        for scale in [1, 2, 3, 4, 8] {
            let m = receiver_from_display_clip(display, scale);
            let coarse = receiver_size(display, scale).as_vec2();
            for (px, py) in [(0.0, 0.0), (1023.0, 17.0), (12.5, 3.5), (700.25, 9.0)] {
                let w = 2.5;
                let ndc =
                    glam::Vec2::new(2.0 * px / display.x as f32 - 1.0, 1.0 - 2.0 * py / display.y as f32);
                let clip = m * Vec4::new(ndc.x * w, ndc.y * w, 0.3 * w, w);
                let c = clip / clip.w;
                let tx = (c.x + 1.0) * 0.5 * coarse.x;
                let ty = (1.0 - c.y) * 0.5 * coarse.y;
                let tol = 1e-4 * display.x as f32;
                assert!((tx - px / scale as f32).abs() < tol, "x {scale} {px}: {tx}");
                assert!((ty - py / scale as f32).abs() < tol, "y {scale} {py}: {ty}");
                assert!((c.z - 0.3).abs() < 1e-6);
            }
        }
    }
}
