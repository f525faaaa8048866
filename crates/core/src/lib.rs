//! Spherical-harmonics mathematics for *Image-Based Proxy Accumulation for Real-Time Soft
//! Global Illumination* (Sloan, Govindaraju, Nowrouzezahrai, Snyder, PG 2007; "PG07").
//!
//! Pure math: glam and small pure crates only, never wgpu or egui.

pub mod basis;
pub mod codegen;
pub mod eta;
pub mod exp;
pub mod gaunt;
pub mod indirect;
pub mod log;
pub mod lut;
pub mod ol;
pub mod product;
pub mod project;
pub mod proxy;
pub mod quadrature;
pub mod report;
pub mod rotation;
pub mod rules;
pub mod shader;
pub mod shading_tables;
pub mod zonal;

pub use lut::Lut;
pub use proxy::{IndirectOperator, Proxy, ShadeParams};
pub use shading_tables::ShadingTables;
