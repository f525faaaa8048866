//! The `proxygi` application: the command line and the egui inspector over the library
//! crates, and the reproduction of the paper's evaluation (`figures`, `bench`).

pub mod cli;
pub mod commands;
pub mod figures;
pub mod inspector;
pub mod runtime_dir;
