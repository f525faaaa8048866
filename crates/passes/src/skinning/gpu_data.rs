//! GPU structs of the skinning pass (`skinning.wgsl`; the layout test, `layout_check`, compares
//! them).

use bytemuck::{Pod, Zeroable};

/// One bind-pose vertex (`SkinVertex` in WGSL): 64 bytes, all fields 16-byte aligned.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct GpuSkinVertex {
    /// Bind-pose position.
    pub position: [f32; 3],
    /// Which palette skins this vertex (an index into the per-frame offset table).
    pub palette: u32,
    /// Bind-pose normal.
    pub normal: [f32; 3],
    pub _pad: u32,
    /// Joint indices within the vertex's palette.
    pub joints: [u32; 4],
    /// Blend weights, normalized to sum 1.
    pub weights: [f32; 4],
}

/// The pass's uniform block (`Params` in WGSL).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct GpuSkinParams {
    pub vertex_count: u32,
    /// Total matrices in the concatenated palette array.
    pub matrix_count: u32,
    /// Number of palettes (entries of the offset table).
    pub palette_count: u32,
    pub _pad: u32,
}

const _: () = assert!(std::mem::size_of::<GpuSkinVertex>() == 64);
const _: () = assert!(std::mem::size_of::<GpuSkinParams>() == 16);
