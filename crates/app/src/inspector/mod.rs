//! The egui inspector: the live viewport of the PG07 pipeline, every intermediate buffer,
//! the technique's parameters, the scene, timings and exports.

pub mod colormap;
pub mod device;
pub mod errors;
pub mod export;
pub mod files;
pub mod glyph;
pub mod orbit;
pub mod overlay;
pub mod readback;
pub mod settings;
pub mod timings;
pub mod visualize;
