//! Tests on the shipped models and environment maps (`assets/` and `tests/data/`, each with
//! its SOURCES.md), and on the full data set when `PROXYGI_EXTENDED_DATA` names it (the
//! extended run; without it the binary says once that it did not run).

mod common;

use std::path::{Path, PathBuf};

use common::*;
use glam::{Quat, Vec3};
use proxygi_scene::{load_environment, load_gltf, posed_triangles, Scene};

fn files_under(dir: &Path, ext: &str) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
        let path = entry.unwrap().path();
        if path.is_dir() {
            out.extend(files_under(&path, ext));
        } else if path.extension().and_then(|e| e.to_str()) == Some(ext) {
            out.push(path);
        }
    }
    out.sort();
    out
}

/// Every `.glb`, `.gltf` and `.obj` file under each of `dirs`.
fn models_under(dirs: &[PathBuf]) -> Vec<PathBuf> {
    let mut models = Vec::new();
    for dir in dirs {
        for ext in ["glb", "gltf", "obj"] {
            models.extend(files_under(dir, ext));
        }
    }
    models
}

/// Every `.exr` and `.hdr` file under each of `dirs`.
fn env_maps_under(dirs: &[PathBuf]) -> Vec<PathBuf> {
    let mut maps = Vec::new();
    for dir in dirs {
        maps.extend(files_under(dir, "exr"));
        maps.extend(files_under(dir, "hdr"));
    }
    maps
}

/// The shipped models: the examples' (`assets/models`) and the tests' (`tests/data/models`).
fn shipped_models() -> Vec<PathBuf> {
    models_under(&[assets_dir().join("models"), test_data_dir().join("models")])
}

/// Each model loads as a scene with triangles, proxies and finite, unit-normal posed meshes.
fn check_models_load_as_scenes(models: &[PathBuf]) {
    for path in models {
        let scene = Scene::load(path).unwrap_or_else(|e| panic!("{e}"));
        let triangles: usize = scene.meshes.iter().map(|m| m.indices.len() / 3).sum();
        assert!(triangles > 2, "{}: {triangles} triangles", path.display());
        let pose = scene.pose_at(0.3);
        assert!(!pose.proxies.is_empty(), "{}: no proxies fitted", path.display());
        assert!(pose.proxies.iter().all(|p| p.center.is_finite() && p.radius > 0.0), "{}", path.display());
        for mesh in posed_triangles(&scene, &pose) {
            assert!(mesh.positions.iter().all(|p| p.is_finite()), "{}", path.display());
            assert!(mesh.normals.iter().all(|n| (n.length() - 1.0).abs() < 1e-3), "{}", path.display());
        }
    }
}

/// Each map is a 2:1 equirect whose SH projection is finite with a positive DC term.
fn check_env_maps_project(maps: &[PathBuf]) {
    for path in maps {
        let env = load_environment(path, 1.0, 0.0).unwrap_or_else(|e| panic!("{e}"));
        let image = env.image.as_ref().unwrap();
        assert_eq!(image.width, 2 * image.height, "{}: equirect is 2:1", path.display());
        assert!(env.sh.iter().all(|c| c.is_finite()), "{}", path.display());
        // The DC term is the mean radiance times sqrt(4 pi): positive for any lit map.
        assert!(env.sh[0].min_element() > 0.0, "{}: {:?}", path.display(), env.sh[0]);
    }
}

#[test]
fn every_shipped_model_loads_as_a_scene() {
    let models = shipped_models();
    let names: Vec<_> =
        models.iter().map(|p| p.file_name().unwrap().to_string_lossy().into_owned()).collect();
    // The loader paths: GLB with a JPEG (CesiumMan) and a PNG (Fox) texture, skinned and
    // static GLB, glTF JSON with data-URI buffers (SimpleSkin), OBJ.
    assert_eq!(
        names,
        [
            "CesiumMan.glb",
            "Fox.glb",
            "CornellBox.glb",
            "RiggedFigure.glb",
            "RiggedSimple.glb",
            "SimpleSkin.gltf",
            "bunny_1k.obj"
        ],
        "assets/SOURCES.md and tests/data/SOURCES.md list these models"
    );
    check_models_load_as_scenes(&models);
}

#[test]
fn every_model_of_the_extended_set_loads_as_a_scene() {
    let Some(data) = extended_data_dir() else { return };
    let models = models_under(&[data.join("gltf"), data.join("obj")]);
    assert_eq!(models.len(), 9, "SOURCES.md lists 6 glTF and 3 OBJ models: {models:?}");
    check_models_load_as_scenes(&models);
}

#[test]
fn every_shipped_environment_map_loads_and_projects() {
    let maps = env_maps_under(&[assets_dir().join("skies"), test_data_dir().join("skies")]);
    // DWAB and ZIP OpenEXR, Radiance HDR.
    assert_eq!(
        maps.len(),
        5,
        "assets/SOURCES.md and tests/data/SOURCES.md list 4 EXR and 1 HDR maps: {maps:?}"
    );
    check_env_maps_project(&maps);
}

#[test]
fn every_environment_map_of_the_extended_set_loads_and_projects() {
    let Some(data) = extended_data_dir() else { return };
    let maps = env_maps_under(&[data.join("env")]);
    assert_eq!(maps.len(), 16, "SOURCES.md lists 14 EXR and 2 HDR maps: {maps:?}");
    check_env_maps_project(&maps);
}

#[test]
fn the_dwab_studio_and_its_downscaled_zip_copy_agree() {
    // studio_256x128_float_zip.exr is studio.exr box-filtered 4x4 (tests/data/SOURCES.md).
    // A box filter changes order-4 SH only by the texel-size blur of each basis function,
    // O((4 dtheta)^2): measured 4.1e-4 of the DC term's length at worst.
    let skies = test_data_dir().join("skies");
    let dwab = load_environment(&skies.join("studio.exr"), 1.0, 0.0).unwrap();
    let zip = load_environment(&skies.join("studio_256x128_float_zip.exr"), 1.0, 0.0).unwrap();
    assert_eq!(zip.image.as_ref().unwrap().width, 256);
    let worst = dwab.sh.iter().zip(&zip.sh).map(|(a, b)| (*a - *b).length()).fold(0.0, f32::max);
    println!("worst SH difference {:.3e} of the DC term", worst / dwab.sh[0].length());
    assert!(worst <= 1e-3 * dwab.sh[0].length(), "{worst}");
}

#[test]
fn the_dwab_and_zip_encodings_of_studio_agree() {
    // The ZIP half-float file is a lossless re-encode of the DWAB decode (SOURCES.md), so
    // both must project to the same SH up to half-float rounding (relative 1e-3).
    let Some(data) = extended_data_dir() else { return };
    let data = data.join("env/exr");
    let dwab = load_environment(&data.join("blender_world_dwab/studio.exr"), 1.0, 0.0).unwrap();
    let zip = load_environment(&data.join("zip/studio_1024x512_half_zip.exr"), 1.0, 0.0).unwrap();
    for (a, b) in dwab.sh.iter().zip(&zip.sh) {
        assert!((*a - *b).length() <= 1e-3 * dwab.sh[0].length(), "{a} vs {b}");
    }
}

#[test]
fn a_constant_equirect_projects_to_the_exact_constant() {
    // L = c everywhere: c_00 = c sqrt(4 pi), every other coefficient 0. The per-row solid
    // angles of the projection sum to 4 pi exactly, so c_00 is exact to f32 rounding; the
    // higher bands vanish to the accuracy of the midpoint rule in latitude, O(dtheta^2):
    // 4e-4 relative on a 64 x 32 grid, under 1e-4 on this 256 x 128 one.
    let dir = temp_dir("constant-env");
    let path = dir.join("constant.exr");
    std::fs::write(&path, small_exr(&dir, 256, 128, (0.25, 0.5, 2.0))).unwrap();
    let env = load_environment(&path, 1.0, 0.0).unwrap();
    let s = (4.0 * std::f32::consts::PI).sqrt();
    let expected = Vec3::new(0.25, 0.5, 2.0) * s;
    assert!((env.sh[0] - expected).length() < 1e-5 * expected.length(), "{} vs {expected}", env.sh[0]);
    for c in &env.sh[1..] {
        assert!(c.length() < 1e-4 * expected.length(), "{c}");
    }
    // Rotation and intensity: a constant is rotation-invariant and scales linearly.
    let turned = load_environment(&path, 3.0, 37.0).unwrap();
    assert!((turned.sh[0] - 3.0 * expected).length() < 1e-5 * 3.0 * expected.length());
}

/// Positions of every mesh at time `t`, flattened.
fn positions_at(scene: &Scene, t: f32) -> Vec<Vec3> {
    posed_triangles(scene, &scene.pose_at(t)).into_iter().flat_map(|m| m.positions).collect()
}

fn max_distance(a: &[Vec3], b: &[Vec3]) -> f32 {
    a.iter().zip(b).map(|(p, q)| (*p - *q).length()).fold(0.0, f32::max)
}

#[test]
fn cesium_man_and_fox_animate_and_their_proxies_follow_the_joints() {
    let models = assets_dir().join("models");
    for (file, animation) in [("CesiumMan.glb", None), ("Fox.glb", Some("Walk"))] {
        let json = match animation {
            Some(a) => format!(r#"{{"meshes": [{{"path": "{file}", "animation": "{a}"}}]}}"#),
            None => format!(r#"{{"meshes": [{{"path": "{file}"}}]}}"#),
        };
        let scene = Scene::from_json_str(&json, &models, "test.json").unwrap();
        let duration = scene.animation_duration();
        assert!(duration > 0.5, "{file}: duration {duration}");
        let times = [0.0, 0.13 * duration, 0.41 * duration, 0.77 * duration];
        let base = positions_at(&scene, times[0]);
        for &t in &times[1..] {
            // Limbs move by a good fraction of the body size between these phases; 1% of
            // the scene's size is far below that and far above rounding.
            let moved = max_distance(&base, &positions_at(&scene, t));
            assert!(moved > 0.01 * scene_size(&scene), "{file}: pose at {t} equals pose at 0 ({moved})");
        }
        // Looping: t and t + duration give the same pose (to f32 rounding of the time).
        let again = positions_at(&scene, times[2] + duration);
        assert!(max_distance(&positions_at(&scene, times[2]), &again) < 1e-3 * scene_size(&scene), "{file}");

        // Each proxy keeps its distance to its joint's origin: it is rigid in the joint's frame.
        let model = load_gltf(&models.join(file)).unwrap();
        let labels = scene.proxy_labels();
        let joint_origin = |t: f32, label: &str| -> Vec3 {
            let node_name = label.split_once('/').unwrap().1.rsplit_once(' ').unwrap().0;
            let node = model.node_index(node_name).unwrap();
            let clip = animation.map_or(Some(0), |a| model.clip_index(a));
            model.model_from_nodes(&model.local_pose(clip, t))[node].transform_point3(Vec3::ZERO)
        };
        let reference: Vec<f32> = {
            let pose = scene.pose_at(times[0]);
            labels
                .iter()
                .zip(&pose.proxies)
                .map(|(l, p)| (p.center - joint_origin(times[0], l)).length())
                .collect()
        };
        for &t in &times[1..] {
            let pose = scene.pose_at(t);
            for ((label, p), d0) in labels.iter().zip(&pose.proxies).zip(&reference) {
                let d = (p.center - joint_origin(t, label)).length();
                // f32 transforms of ~1 m (or ~100 units for the Fox) chains: 1e-4 relative.
                assert!((d - d0).abs() <= 1e-4 * scene_size(&scene).max(1.0), "{file} {label}: {d} vs {d0}");
            }
        }
    }
}

fn scene_size(scene: &Scene) -> f32 {
    let (lo, hi) = scene.bounds();
    (hi - lo).length()
}

#[test]
fn simple_skin_matches_its_keyframes() {
    // SimpleSkin.gltf: joint 1 (node 2) rotates about +Z with keys every 0.5 s:
    // 0 -> 0 deg, 0.5 s -> 45 deg (quaternion z = 0.383, w = 0.924), 1.0 s -> 90 deg,
    // 1.5 s -> 90 deg, 2.0 s -> 45 deg, 2.5 s -> 0. Both inverse bind matrices are
    // translate(-0.5, -1, 0) and joint 0 sits at (0, 1, 0), so a vertex bound fully to
    // joint 1 at bind position p lands at (0, 1, 0) + R_z(a) (p - (0.5, 1, 0)).
    let scene = Scene::load(&test_data_dir().join("models/SimpleSkin.gltf")).unwrap();
    let mesh = scene.meshes.iter().position(|m| m.name.contains("mesh 0")).unwrap();
    let top =
        scene.meshes[mesh].vertices.iter().position(|v| v.position == Vec3::new(0.0, 2.0, 0.0)).unwrap();
    assert_eq!(scene.meshes[mesh].vertices[top].weights[1], 1.0, "vertex 8 is bound to joint 1");
    let expect = |deg: f32| {
        Vec3::new(0.0, 1.0, 0.0) + Quat::from_rotation_z(deg.to_radians()) * Vec3::new(-0.5, 1.0, 0.0)
    };
    // The keys are stored to 3 decimals (0.383, 0.924 is 45.03 deg): 2e-3 in position.
    for (t, deg) in
        [(0.0, 0.0), (0.25, 22.5), (0.5, 45.0), (1.0, 90.0), (1.25, 90.0), (1.75, 67.5), (2.75, 0.0)]
    {
        let p = posed_triangles(&scene, &scene.pose_at(t))[mesh].positions[top];
        assert!((p - expect(deg)).length() < 2e-3, "t = {t}: {p} vs {}", expect(deg));
    }
    // A vertex half on each joint (bind y = 1) blends the two transforms linearly.
    let mid =
        scene.meshes[mesh].vertices.iter().position(|v| v.position == Vec3::new(0.0, 1.0, 0.0)).unwrap();
    let p = posed_triangles(&scene, &scene.pose_at(1.0))[mesh].positions[mid];
    let joint0 = Vec3::new(-0.5, 1.0, 0.0);
    let joint1 =
        Vec3::new(0.0, 1.0, 0.0) + Quat::from_rotation_z(90f32.to_radians()) * Vec3::new(-0.5, 0.0, 0.0);
    assert!((p - 0.5 * (joint0 + joint1)).length() < 2e-3, "{p}");
}

#[test]
fn every_scene_in_assets_loads() {
    let scenes = files_under(&assets_dir().join("scenes"), "json");
    assert!(scenes.len() >= 6, "{scenes:?}");
    for path in scenes {
        let scene = Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(scene.proxy_labels().len(), scene.pose_at(scene.time).proxies.len(), "{}", path.display());
        let pose = scene.pose_at(scene.time);
        assert!(scene.meshes.iter().all(|m| m.palette < pose.palettes.len()), "{}", path.display());
    }
}

#[test]
fn fitted_and_rigged_proxies_cover_their_characters() {
    // Fit reports at the scene time (voxel estimates, 64 voxels along the longest side).
    // Each case's thresholds sit about 3 points from its measured values (in the comments),
    // so a regression of the fit or of the rigs shows up.
    let models = assets_dir().join("models");
    let rigs = assets_dir().join("rigs");
    let cesium = format!("{}/CesiumMan.glb", models.display());
    let cases = [
        // Measured 0.881 covered, 0.254 overshoot.
        (format!(r#"{{"meshes": [{{"path": "{cesium}"}}]}}"#), "CesiumMan auto", 0.85, 0.29),
        // Measured 0.876, 0.282.
        (
            format!(
                r#"{{"meshes": [{{"path": "{cesium}", "proxies": "{}/cesiumman.json"}}]}}"#,
                rigs.display()
            ),
            "CesiumMan rig",
            0.85,
            0.31,
        ),
        // Measured 0.883, 0.222.
        (format!(r#"{{"meshes": [{{"path": "{}/Fox.glb"}}]}}"#, models.display()), "Fox auto", 0.85, 0.25),
        // Measured 0.747, 0.271: 16 spheres on flat and slender ellipsoids.
        (r#"{"meshes": [{"builtin": "mannequin"}]}"#.to_string(), "mannequin rig", 0.72, 0.30),
        // Measured 0.899, 0.341 (31 spheres).
        (
            r#"{"meshes": [{"builtin": "mannequin", "proxies": "auto"}]}"#.to_string(),
            "mannequin auto",
            0.85,
            0.37,
        ),
    ];
    for (json, kind, min_covered, max_overshoot) in cases {
        let scene = Scene::from_json_str(&json, Path::new("/"), "fit.json").unwrap();
        let report = &scene.fit_report()[0];
        println!("{kind}: {report:?}");
        assert!(report.volume_covered_fraction > min_covered, "{kind}: {report:?}");
        assert!(report.volume_overshoot_fraction < max_overshoot, "{kind}: {report:?}");
    }
}
