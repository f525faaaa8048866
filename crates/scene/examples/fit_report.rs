//! Prints how well each mesh instance's proxies cover it, and every proxy at the scene time.
//!
//! `cargo run -p proxygi-scene --example fit_report -- SCENE.json|MODEL.glb|builtin:NAME`

use std::path::Path;

use proxygi_scene::Scene;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let arg = std::env::args().nth(1).ok_or("usage: fit_report SCENE.json|MODEL.glb|builtin:NAME")?;
    let scene = match arg.strip_prefix("builtin:") {
        Some(name) => Scene::builtin(name).ok_or_else(|| format!("no builtin scene {name:?}"))?,
        None => Scene::load(Path::new(&arg))?,
    };
    for r in scene.fit_report() {
        println!(
            "{}: {} proxies, {:.1}% of the volume covered, {:.1}% of the proxies' volume outside",
            r.mesh,
            r.proxies,
            100.0 * r.volume_covered_fraction,
            100.0 * r.volume_overshoot_fraction
        );
    }
    let pose = scene.pose_at(scene.time);
    for (label, p) in scene.proxy_labels().iter().zip(&pose.proxies) {
        println!("  {label}: centre {:.3} radius {:.3}", p.center, p.radius);
    }
    Ok(())
}
