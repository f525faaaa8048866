//! Scenes for proxygi: scene files, loaders (glTF, OBJ, EXR/HDR), animation, sphere
//! proxies and the Monte Carlo reference renderer.

pub mod model;

pub use model::*;
