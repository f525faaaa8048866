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

/// The largest film side `reference` and `export` accept.
const MAX_FILM_SIDE: u32 = 8192;

/// The film and sampling flags `reference` and `export` share: a `width x height` film of at
/// most [`MAX_FILM_SIDE`] a side, 1 to 2^20 samples per pixel, a finite time when given.
pub fn validate_film(width: u32, height: u32, spp: u32, time: Option<f32>) -> anyhow::Result<()> {
    anyhow::ensure!(
        (1..=MAX_FILM_SIDE).contains(&width) && (1..=MAX_FILM_SIDE).contains(&height),
        "--width and --height must be between 1 and {MAX_FILM_SIDE} (got {width}x{height})"
    );
    anyhow::ensure!((1..=1 << 20).contains(&spp), "--spp must be between 1 and 1048576");
    if let Some(t) = time {
        anyhow::ensure!(t.is_finite(), "--time must be finite (got {t})");
    }
    Ok(())
}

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
