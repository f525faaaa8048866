//! The `proxygi` application: the command line and the egui inspector over the library
//! crates, and the reproduction of the paper's evaluation (`figures`, `bench`).
//!
//! In a browser (wasm32, `crates/web`) only the inspector exists: the command line, the
//! figures and the runtime folder are native.

#[cfg(not(target_arch = "wasm32"))]
pub mod cli;
#[cfg(not(target_arch = "wasm32"))]
pub mod commands;
#[cfg(not(target_arch = "wasm32"))]
pub mod figures;
pub mod inspector;
#[cfg(not(target_arch = "wasm32"))]
pub mod runtime_dir;
