//! Spherical-harmonics mathematics for *Image-Based Proxy Accumulation for Real-Time Soft
//! Global Illumination* (Sloan, Govindaraju, Nowrouzezahrai, Snyder, PG 2007; "PG07").
//!
//! Pure math: glam and small pure crates only, never wgpu or egui.

pub mod lut;
pub mod proxy;

pub use lut::Lut;
pub use proxy::{IndirectOperator, Proxy, ShadeParams};
