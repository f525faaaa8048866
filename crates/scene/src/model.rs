//! The in-memory scene: what loaders produce and what the GPU passes and the Monte Carlo
//! reference consume.
//!
//! World space is right-handed, +Y up, metres. Every drawable surface (mesh primitive,
//! plane, sphere) becomes one [`RenderMesh`] whose vertices are skinned by a palette of
//! matrices: unskinned meshes use a one-matrix palette, so the GPU has one vertex path.

use std::sync::Arc;

use glam::{Mat4, Vec2, Vec3};
use proxygi_core::sun::Sun;
use proxygi_core::{ObjectId, Proxy};

/// Camera, as in the scene file.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub eye: Vec3,
    pub target: Vec3,
    pub up: Vec3,
    pub fov_y_deg: f32,
}

impl Camera {
    /// `view_from_world` (right-handed look-at).
    #[must_use]
    pub fn view_from_world(&self) -> Mat4 {
        glam::camera::rh::view::look_at_mat4(self.eye, self.target, self.up)
    }

    /// `clip_from_view`, wgpu depth range [0, 1], reversed-Z is not used (glam's
    /// right-handed `directx` convention: NDC z in [0, 1], y up, as wgpu expects).
    #[must_use]
    pub fn clip_from_view(&self, aspect: f32, near: f32, far: f32) -> Mat4 {
        glam::camera::rh::proj::directx::perspective(self.fov_y_deg.to_radians(), aspect, near, far)
    }
}

/// A linear RGB equirectangular image (row 0 at +Y; see the crate docs for the mapping).
#[derive(Clone, Debug, PartialEq)]
pub struct EnvImage {
    pub width: u32,
    pub height: u32,
    /// Row-major, `width * height` texels.
    pub pixels: Vec<[f32; 3]>,
}

/// Distant environment lighting.
#[derive(Clone, Debug, PartialEq)]
pub struct Environment {
    /// Radiance projected to SH order 4 (16 RGB coefficients, the core's convention),
    /// with intensity and rotation already applied.
    pub sh: [Vec3; 16],
    /// The source image, when the lighting came from one (drawn as the background).
    pub image: Option<Arc<EnvImage>>,
    /// The sun split off the image ([`crate::sun::extract_sun`]), part of `sh`, with
    /// intensity and rotation applied; `None` for SH-only environments and images with none.
    pub sun: Option<Sun>,
    /// Scale applied to the source radiance.
    pub intensity: f32,
    /// Rotation of the source about +Y, degrees.
    pub rotation_y_deg: f32,
}

/// An sRGB8 RGBA texture (glTF base colour).
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    pub width: u32,
    pub height: u32,
    /// Row-major RGBA8, sRGB encoded.
    pub rgba8: Vec<u8>,
}

/// One vertex as the GPU skins it: `p_world = sum_k weights[k] * palette[joints[k]] * position`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SkinnedVertex {
    pub position: Vec3,
    pub normal: Vec3,
    pub uv: Vec2,
    pub joints: [u32; 4],
    pub weights: [f32; 4],
}

/// A triangle list with one material, in the bind pose of its palette.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderMesh {
    /// For labels and error messages ("CesiumMan.glb: mesh 0 primitive 0").
    pub name: String,
    pub vertices: Vec<SkinnedVertex>,
    pub indices: Vec<u32>,
    /// Linear albedo (base colour factor times the scene's albedo).
    pub albedo: Vec3,
    pub texture: Option<Arc<Texture>>,
    /// Index of the palette (see [`ScenePose::palettes`]) that skins this mesh.
    pub palette: usize,
    /// The scene object the mesh belongs to (a plane, a sphere, a mesh instance): the
    /// receiver-aware rules tell a receiver on a proxy's own object by it.
    pub object: ObjectId,
}

/// The scene at one instant: what changes from frame to frame.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenePose {
    /// Skinning palettes, `world_from_bind` matrices; indexed by [`RenderMesh::palette`].
    pub palettes: Vec<Vec<Mat4>>,
    /// All proxies in world space: the scene's spheres first, then each mesh's rig.
    pub proxies: Vec<Proxy>,
}

/// One [`RenderMesh`] skinned on the CPU at one pose (see [`crate::posed_triangles`]): what
/// the Monte Carlo reference ray-traces and what GPU skinning is tested against.
#[derive(Clone, Debug, PartialEq)]
pub struct PosedMesh {
    /// World-space positions, one per vertex of the render mesh.
    pub positions: Vec<Vec3>,
    /// World-space unit normals, one per vertex.
    pub normals: Vec<Vec3>,
    /// Triangle list, as in the render mesh.
    pub indices: Vec<u32>,
    /// Linear albedo of the render mesh.
    pub albedo: Vec3,
    /// Index of the render mesh in [`crate::Scene::meshes`].
    pub mesh: usize,
}
