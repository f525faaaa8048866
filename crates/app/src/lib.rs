//! The `proxygi` application: command line and egui inspector over the library crates.

pub mod cli;
pub mod commands;
pub mod inspector;
