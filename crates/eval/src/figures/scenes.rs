//! Scenes the evaluation builds in code (as scene-file JSON, through the same loader as any
//! scene file): PG07 Fig. 5's ground plane with a few proxies, the shadow-accuracy sphere
//! scenes, and crowds of mannequins for the proxy-count benchmark.

use std::path::Path;

use anyhow::Context;
use proxygi_scene::Scene;
use serde_json::{json, Value};

/// Proxies per built-in mannequin (its rig, `proxygi_scene::mannequin::mannequin_rig`).
pub const MANNEQUIN_PROXIES: usize = 16;

fn load(value: &Value, name: &str) -> anyhow::Result<Scene> {
    Scene::from_json_str(&value.to_string(), Path::new("evaluation"), name)
        .with_context(|| format!("building the {name} scene"))
}

/// PG07 Fig. 5's test case: a ground plane with four coloured spheres of different sizes
/// resting on it, under the built-in sunny sky (directional enough that the indirect
/// operators differ), seen obliquely from above.
///
/// # Errors
/// Only if the embedded JSON were invalid (a bug).
pub fn operator_scene() -> anyhow::Result<Scene> {
    let sphere = |x: f32, z: f32, r: f32, albedo: [f32; 3]| json!({"center": [x, r, z], "radius": r, "albedo": albedo});
    load(
        &json!({
            "description": "PG07 Fig. 5: indirect light of four sphere proxies on a ground plane",
            "camera": {"eye": [0.0, 3.2, 3.6], "target": [0.0, 0.2, 0.0], "up": [0, 1, 0], "fov_y_deg": 45.0},
            "environment": {"sky": {}},
            "planes": [{"point": [0, 0, 0], "normal": [0, 1, 0], "half_extent": 4.0, "albedo": [0.7, 0.7, 0.7]}],
            "spheres": [
                sphere(-0.9, -0.3, 0.45, [0.9, 0.15, 0.1]),
                sphere(0.5, -0.5, 0.3, [0.1, 0.7, 0.2]),
                sphere(0.9, 0.6, 0.2, [0.15, 0.3, 0.9]),
                sphere(-0.2, 0.7, 0.12, [0.9, 0.8, 0.2]),
            ],
        }),
        "operators",
    )
}

/// The shadow-accuracy scenes (geometry = proxies): the built-in `spheres` scene (one
/// black sphere over a plane under constant light, with a closed-form ground irradiance),
/// and a cluster of five strongly overlapping grey spheres under the sunny sky, where the
/// SH exponential's error under blocker overlap shows (PG07 Fig. 8's second error source).
///
/// # Errors
/// Only if the embedded JSON were invalid (a bug).
pub fn shadow_scenes() -> anyhow::Result<Vec<Scene>> {
    let single = Scene::builtin("spheres").context("the built-in spheres scene")?;
    let grey = [0.5, 0.5, 0.5];
    let cluster = load(
        &json!({
            "description": "five overlapping spheres above a ground plane under the sunny sky",
            "camera": {"eye": [0.0, 3.0, 3.4], "target": [0.0, 0.35, 0.0], "up": [0, 1, 0], "fov_y_deg": 45.0},
            "environment": {"sky": {}},
            "planes": [{"point": [0, 0, 0], "normal": [0, 1, 0], "half_extent": 4.0, "albedo": grey}],
            "spheres": [
                {"center": [0.0, 0.8, 0.0], "radius": 0.35, "albedo": grey},
                {"center": [0.35, 0.7, 0.1], "radius": 0.3, "albedo": grey},
                {"center": [-0.3, 0.75, 0.15], "radius": 0.28, "albedo": grey},
                {"center": [0.05, 0.6, -0.35], "radius": 0.3, "albedo": grey},
                {"center": [0.1, 1.1, 0.05], "radius": 0.25, "albedo": grey},
            ],
        }),
        "sphere cluster",
    )?;
    Ok(vec![single, cluster])
}

/// A crowd with `proxies` proxies: `proxies / 16` walking mannequins on a square grid (2 m
/// apart, each 16 proxies), plus `proxies % 16` spheres of radius 0.15 m between them,
/// under the sunny sky, framed from above.
///
/// # Errors
/// Only if the generated JSON were invalid (a bug).
pub fn crowd(proxies: usize) -> anyhow::Result<Scene> {
    let walkers = proxies / MANNEQUIN_PROXIES;
    let spheres = proxies % MANNEQUIN_PROXIES;
    let cells = walkers.max(spheres).max(1);
    let side = (cells as f64).sqrt().ceil() as usize;
    let spacing = 2.0f32;
    let half = 0.5 * spacing * side as f32;
    let at = |k: usize| {
        let (i, j) = ((k % side) as f32, (k / side) as f32);
        (-half + spacing * (i + 0.5), -half + spacing * (j + 0.5))
    };
    let meshes: Vec<Value> = (0..walkers)
        .map(|k| {
            let (x, z) = at(k);
            json!({
                "builtin": "mannequin",
                "name": format!("walker {k}"),
                // The walk clip circles a point; half a metre keeps neighbours apart.
                "transform": {"translation": [x, 0.0, z], "rotation_quat": [0, 0, 0, 1], "scale": 0.5},
                "albedo": [0.75, 0.72, 0.68],
                "time_offset": 0.37 * k as f32,
            })
        })
        .collect();
    let balls: Vec<Value> = (0..spheres)
        .map(|k| {
            let (x, z) = at(k);
            json!({"center": [x + 0.5 * spacing, 0.15, z + 0.5 * spacing], "radius": 0.15, "albedo": [0.8, 0.3, 0.2]})
        })
        .collect();
    let extent = half + spacing;
    load(
        &json!({
            "description": format!("benchmark crowd: {walkers} mannequins and {spheres} spheres ({proxies} proxies)"),
            "camera": {"eye": [0.0, 1.1 * extent + 1.0, 1.5 * extent + 1.0], "target": [0.0, 0.0, 0.0], "up": [0, 1, 0], "fov_y_deg": 45.0},
            "environment": {"sky": {}},
            "planes": [{"point": [0, 0, 0], "normal": [0, 1, 0], "half_extent": extent + 2.0, "albedo": [0.55, 0.55, 0.55]}],
            "spheres": balls,
            "meshes": meshes,
            "time": 1.0,
        }),
        "crowd",
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crowds_have_the_requested_proxy_count() {
        for n in [10, 16, 50, 200] {
            let scene = crowd(n).unwrap();
            assert_eq!(scene.pose_at(scene.time).proxies.len(), n, "{n}");
        }
    }

    #[test]
    fn evaluation_scenes_load() {
        assert_eq!(operator_scene().unwrap().pose_at(0.0).proxies.len(), 4);
        let shadows = shadow_scenes().unwrap();
        assert_eq!(shadows.len(), 2);
        assert_eq!(shadows[1].pose_at(0.0).proxies.len(), 5);
    }
}
