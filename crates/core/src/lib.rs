//! Spherical-harmonics mathematics for *Image-Based Proxy Accumulation for Real-Time Soft
//! Global Illumination* (Sloan, Govindaraju, Nowrouzezahrai, Snyder, PG 2007; "PG07").
//!
//! Pure math: glam and small pure crates only, never wgpu or egui. The equations, the SH
//! conventions and what is taken from SHEXP (Ren et al. 2006) are derived in docs/method.md;
//! each module's doc cites the equations it implements.
//!
//! **Precision names.** Where a computation exists in both precisions, the f32 fast path (in
//! the GPU's order of operations) is unsuffixed and the f64 reference ends in `_f64`
//! (`sh16` / `sh16_f64`, `apply_rules` / `apply_rules_f64`, `xi` / `xi_f64`). Functions that
//! exist only in f64 (quadrature, closed forms, table generation) carry no suffix.

pub mod basis;
pub mod bounce;
pub mod choice;
pub mod codegen;
pub mod eta;
pub mod exp;
pub mod far_field;
pub mod gaunt;
pub mod ground;
pub mod indirect;
pub mod influence;
pub mod lit_cosine;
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
pub mod sun;
pub mod tone_map;
pub mod zonal;

pub use choice::Choice;
pub use lut::Lut;
pub use proxy::{same_object, IndirectOperator, ObjectId, Proxy, ShadeParams, MAX_OBJECT_ID, NO_OBJECT};
pub use rules::RuleSet;
pub use shading_tables::ShadingTables;
