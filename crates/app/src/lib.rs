//! proxygi's application layer: the egui inspector (and, from the lead, the command line).

pub mod figures;
pub mod inspector;
