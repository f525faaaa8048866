//! One module per subcommand; each `run` returns `anyhow::Result` and the binary prints
//! the error chain once.

pub mod accuracy;
pub mod bench;
pub mod compare;
pub mod figures;
pub mod inspect;
pub mod reference;
pub mod render;
pub mod sh_report;
pub mod tables;

use std::path::Path;

use anyhow::Context;
use proxygi_scene::Scene;

/// The scene named on the command line, or the embedded default scene.
pub fn load_scene(path: Option<&Path>) -> anyhow::Result<Scene> {
    match path {
        Some(p) => Scene::load(p).with_context(|| format!("cannot load scene {}", p.display())),
        None => Ok(Scene::default_scene()),
    }
}
