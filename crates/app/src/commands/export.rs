//! `proxygi export`: the scene written for another renderer (`--format mitsuba`: Mitsuba 3's
//! XML, PLY meshes and lat-long EXR, `proxygi_scene::export::mitsuba`), posed at one time.

use std::path::Path;

use anyhow::Context;
use proxygi_scene::export::mitsuba::{MitsubaScene, MitsubaSettings};

use crate::cli::{ExportArgs, ExportFormat};

/// The largest film side the command accepts (as `proxygi reference`).
const MAX_SIZE: u32 = 8192;

fn validate(args: &ExportArgs) -> anyhow::Result<()> {
    anyhow::ensure!(
        (1..=MAX_SIZE).contains(&args.width) && (1..=MAX_SIZE).contains(&args.height),
        "--width and --height must be between 1 and {MAX_SIZE} (got {}x{})",
        args.width,
        args.height
    );
    anyhow::ensure!((1..=1 << 20).contains(&args.spp), "--spp must be between 1 and 1048576");
    if let Some(t) = args.time {
        anyhow::ensure!(t.is_finite(), "--time must be finite (got {t})");
    }
    Ok(())
}

pub fn run(scene: Option<&Path>, args: &ExportArgs) -> anyhow::Result<()> {
    validate(args)?;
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
