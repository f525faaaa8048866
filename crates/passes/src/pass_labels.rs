//! The label of every pass, defined once: its wgpu label and its name in the per-pass timings
//! ([`crate::timing::PassTimer`]). Passes of one label are timed as one line.

/// GPU skinning (compute).
pub const SKINNING: &str = "skinning";
/// The receivers at display resolution (raster).
pub const RECEIVERS_DISPLAY: &str = "receivers.display";
/// The receivers rasterized at receiver-buffer resolution (`CoarseReceivers::Raster`).
pub const RECEIVERS_COARSE: &str = "receivers.coarse";
/// The receivers reduced from the display's (`CoarseReceivers::Reduce`, compute).
pub const RECEIVERS_REDUCE: &str = "receivers.reduce";
/// PG07's shadow splat (raster).
pub const SHADOW_SPLAT: &str = "accumulate.shadow_splat";
/// PG07's indirect splat (raster).
pub const INDIRECT_SPLAT: &str = "accumulate.indirect_splat";
/// `O_p` of captured frames (raster, full screen).
pub const EXPONENTIATE: &str = "accumulate.exponentiate";
/// Exponentiation and coarse shading into the coarse samples (compute).
pub const COARSE_SHADE: &str = "accumulate.coarse_shade";
/// The tiled accumulation (compute).
pub const TILED: &str = "accumulate.tiled";
/// The display-resolution resolve and composite (compute).
pub const RESOLVE: &str = "accumulate.resolve";
/// The upsampling weights and fallback mask of captured frames (compute).
pub const RESOLVE_WEIGHTS: &str = "accumulate.resolve_weights";
/// The reshade of the listed fallback pixels (compute, indirect dispatch).
pub const RESHADE: &str = "accumulate.reshade";
/// The adaptive pyramid's refinement into the next finer level (compute).
pub const REFINE: &str = "accumulate.refine";
/// The adaptive pyramid's finer levels shaded in their listed tiles (compute, indirect).
pub const TILED_LEVELS: &str = "accumulate.tiled.levels";
/// The adaptive pyramid's finer levels resolved over their listed tiles (compute, indirect).
pub const RESOLVE_LEVELS: &str = "accumulate.resolve.levels";
/// The adaptive pyramid's level images of captured frames (compute).
pub const LEVELS_MAP: &str = "accumulate.levels_map";
/// The vertex baseline's per-vertex shading (compute).
pub const VERTEX_SHADE: &str = "vertex.shade";
/// The vertex baseline's rasterization (raster).
pub const VERTEX_RASTER: &str = "vertex.raster";

/// Every label.
pub const ALL: [&str; 18] = [
    SKINNING,
    RECEIVERS_DISPLAY,
    RECEIVERS_COARSE,
    RECEIVERS_REDUCE,
    SHADOW_SPLAT,
    INDIRECT_SPLAT,
    EXPONENTIATE,
    COARSE_SHADE,
    TILED,
    RESOLVE,
    RESOLVE_WEIGHTS,
    RESHADE,
    REFINE,
    TILED_LEVELS,
    RESOLVE_LEVELS,
    LEVELS_MAP,
    VERTEX_SHADE,
    VERTEX_RASTER,
];
