//! `proxygi export`: the scene written for another renderer (`--format mitsuba`: Mitsuba 3's
//! XML, PLY meshes and lat-long EXR, `proxygi_scene::export::mitsuba`), posed at one time.

use std::path::Path;

use anyhow::Context;
use proxygi_scene::export::mitsuba::{MitsubaScene, MitsubaSettings};

use crate::cli::{ExportArgs, ExportFormat};

pub fn run(scene: Option<&Path>, args: &ExportArgs) -> anyhow::Result<()> {
    super::validate_film(args.width, args.height, args.spp, args.time)?;
    let scene = super::load_scene(scene)?;
    let time = args.time.unwrap_or(scene.time);
    match args.format {
        ExportFormat::Mitsuba => {
            let settings = MitsubaSettings { width: args.width, height: args.height, spp: args.spp, time };
            let export = MitsubaScene::new(&scene, &settings);
            let files = export
                .write(&args.out)
                .with_context(|| format!("cannot export {} for Mitsuba", scene.name))?;
            eprintln!(
                "wrote {} ({} meshes, environment {}x{}, t = {time} s): {} files",
                args.out.join(proxygi_scene::export::mitsuba::SCENE_FILE).display(),
                export.meshes.len(),
                export.environment.image.width,
                export.environment.image.height,
                files.len()
            );
        }
    }
    Ok(())
}
