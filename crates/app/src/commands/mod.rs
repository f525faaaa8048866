//! One module per subcommand; each `run` returns `anyhow::Result` and the binary prints
//! the error chain once.

pub mod compare;
pub mod export;
pub mod figures;
pub mod inspect;
pub mod reference;
pub mod render;
pub mod sh_report;
pub mod tables;

use std::path::Path;

use proxygi_scene::Scene;

/// The scene named on the command line, or the embedded default scene. Every error names
/// the file it is about; one about a file the scene refers to also names the scene.
pub fn load_scene(path: Option<&Path>) -> anyhow::Result<Scene> {
    let Some(p) = path else { return Ok(Scene::default_scene()) };
    Scene::load(p).map_err(|e| {
        let about_the_scene_file = e.path() == p;
        let e = anyhow::Error::new(e);
        if about_the_scene_file {
            e.context("cannot load the scene")
        } else {
            e.context(format!("cannot load scene {}", p.display()))
        }
    })
}
