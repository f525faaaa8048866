//! The public `Scene` API on the built-in scenes and small handcrafted files.

mod common;

use std::path::Path;

use common::*;
use glam::Vec3;
use proxygi_scene::{load_gltf_from_slice, posed_triangles, Scene};

#[test]
fn the_default_scene_is_embedded_and_animated() {
    let scene = Scene::default_scene();
    assert_eq!(scene.name, "default");
    assert_eq!(scene.camera.fov_y_deg, 40.0);
    assert!(scene.environment.image.is_some(), "the sky is drawn as the background");
    // A plane, a red sphere and two mannequins (one skinned primitive each).
    assert_eq!(scene.meshes.len(), 4);
    assert!((scene.animation_duration() - 8.0).abs() < 1e-6);
    let pose = scene.pose_at(scene.time);
    // Palette 0 (planes, spheres) and one 13-joint skin palette per mannequin.
    assert_eq!(pose.palettes.len(), 3);
    assert_eq!(pose.palettes[1].len(), 13);
    assert!(scene.meshes.iter().all(|m| m.palette < pose.palettes.len()));
    // The red sphere first, then 16 rig spheres per mannequin.
    assert_eq!(pose.proxies.len(), 1 + 2 * 16);
    assert_eq!(scene.proxy_labels().len(), pose.proxies.len());
    assert_eq!(scene.proxy_labels()[0], "sphere 0");
    assert_eq!(scene.proxy_labels()[1], "walker A/chest 0");
    assert!(pose.proxies[0].albedo.x > 0.8 && pose.proxies[0].albedo.y < 0.2, "the sphere bleeds red");
}

#[test]
fn every_builtin_scene_loads() {
    for name in Scene::builtin_names() {
        let scene = Scene::builtin(name).unwrap_or_else(|| panic!("builtin {name}"));
        assert_eq!(&scene.name, name);
        assert!(!scene.meshes.is_empty());
        assert!(scene.description().is_some());
    }
    assert!(Scene::builtin("no such scene").is_none());
}

#[test]
fn time_offsets_shift_an_instance_along_its_clip() {
    // Walker B (time offset 4 s) at t is walker A at t + 4.
    let scene = Scene::default_scene();
    for t in [0.0, 1.7, 5.5] {
        assert_eq!(scene.pose_at(t).palettes[2], scene.pose_at(t + 4.0).palettes[1], "t = {t}");
    }
}

#[test]
fn mannequin_parts_move_rigidly() {
    // Every part is skinned to one joint, so distances within a part never change; the head
    // (vertices of the two head ellipsoids, joint 2) is checked across the walk cycle.
    let scene = Scene::builtin("default").unwrap();
    let body = scene.meshes.iter().position(|m| m.name == "mannequin: body").unwrap();
    let head: Vec<usize> = scene.meshes[body]
        .vertices
        .iter()
        .enumerate()
        .filter(|(_, v)| v.joints[0] == 2)
        .map(|(i, _)| i)
        .collect();
    assert!(head.len() > 100);
    let at = |t: f32| posed_triangles(&scene, &scene.pose_at(t))[body].positions.clone();
    let (a, b) = (at(0.0), at(3.3));
    for w in head.windows(2).step_by(7) {
        let (da, db) = ((a[w[0]] - a[w[1]]).length(), (b[w[0]] - b[w[1]]).length());
        assert!((da - db).abs() < 1e-5, "{da} vs {db}");
    }
    // ...while the body as a whole walks: the head has moved along the circle.
    assert!((a[head[0]] - b[head[0]]).length() > 1.0);
}

#[test]
fn instance_scale_scales_proxies_and_geometry() {
    let one =
        Scene::from_json_str(r#"{"meshes": [{"builtin": "mannequin"}]}"#, Path::new("."), "a.json").unwrap();
    let two = Scene::from_json_str(
        r#"{"meshes": [{"builtin": "mannequin", "transform": {"scale": 2.0}}]}"#,
        Path::new("."),
        "b.json",
    )
    .unwrap();
    let (p1, p2) = (one.pose_at(2.5), two.pose_at(2.5));
    for (a, b) in p1.proxies.iter().zip(&p2.proxies) {
        assert!((2.0 * a.radius - b.radius).abs() < 1e-5);
        assert!((2.0 * a.center - b.center).length() < 1e-4);
    }
    let (lo1, hi1) = one.bounds();
    let (lo2, hi2) = two.bounds();
    assert!(((hi2 - lo2) - 2.0 * (hi1 - lo1)).length() < 1e-3);
}

#[test]
fn scene_spheres_are_drawn_and_are_their_own_proxies() {
    let mut scene = Scene::builtin("spheres").unwrap();
    assert_eq!(scene.animation_duration(), 0.0);
    let pose = scene.pose_at(0.0);
    assert_eq!(pose.proxies.len(), 1);
    let s = pose.proxies[0];
    assert_eq!((s.center, s.radius), (Vec3::new(0.0, 1.0, 0.0), 0.5));
    let sphere_mesh = |scene: &Scene| scene.meshes.iter().find(|m| m.name == "sphere 0").unwrap().clone();
    assert!(sphere_mesh(&scene)
        .vertices
        .iter()
        .all(|v| ((v.position - s.center).length() - 0.5).abs() < 1e-6));
    // Editing the proxy edits the drawn sphere too.
    scene.set_proxy_radius(0, 0.8).unwrap();
    assert_eq!(scene.pose_at(0.0).proxies[0].radius, 0.8);
    assert!(sphere_mesh(&scene)
        .vertices
        .iter()
        .all(|v| ((v.position - s.center).length() - 0.8).abs() < 1e-6));
    // The constant environment: c_00 = sqrt(4 pi), radiance 1.
    assert!((scene.environment.sh[0] - Vec3::splat(3.5449077)).length() < 1e-6);
}

#[test]
fn editing_a_rig_sphere_sets_its_world_radius() {
    let mut scene = Scene::default_scene();
    scene.set_proxy_radius(1, 0.2).unwrap();
    // Uniform scale 1: the radius is the same at every time.
    for t in [0.0, 3.0] {
        assert!((scene.pose_at(t).proxies[1].radius - 0.2).abs() < 1e-6);
    }
}

#[test]
fn relative_paths_resolve_against_the_scene_folder() {
    let dir = temp_dir("relative-paths");
    std::fs::create_dir_all(dir.join("models")).unwrap();
    std::fs::write(
        dir.join("models/tri.obj"),
        "v 0 1 0\nv 1 1 0\nv 0 2 0\nv 0 1 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
    )
    .unwrap();
    std::fs::write(dir.join("models/rig.json"), r#"{"tri": [{"offset": [0.2, 1.2, 0.2], "radius": 0.3}]}"#)
        .unwrap();
    let json = r#"{"meshes": [{"path": "models/tri.obj", "proxies": "models/rig.json"}]}"#;
    std::fs::write(dir.join("scene.json"), json).unwrap();
    let scene = Scene::load(&dir.join("scene.json")).unwrap();
    assert_eq!(scene.name, "scene");
    assert_eq!(scene.meshes.len(), 1);
    assert_eq!(scene.pose_at(0.0).proxies[0].center, Vec3::new(0.2, 1.2, 0.2));
    assert_eq!(scene.proxy_labels(), vec!["tri/tri 0".to_string()]);
}

#[test]
fn a_model_file_is_placed_on_a_ground_plane() {
    let dir = temp_dir("model-scene");
    // A tetrahedron standing 1 m above the origin.
    std::fs::write(
        dir.join("tet.obj"),
        "v 0 1 0\nv 1 1 0\nv 0 2 0\nv 0 1 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
    )
    .unwrap();
    let scene = Scene::load(&dir.join("tet.obj")).unwrap();
    let ground = scene.meshes.iter().find(|m| m.name == "ground").unwrap();
    assert!(ground.vertices.iter().all(|v| (v.position.y - 1.0).abs() < 1e-6 && v.normal == Vec3::Y));
    assert!(!scene.pose_at(0.0).proxies.is_empty(), "fitted proxies");
    // The framed camera looks at the model from outside its bounding box.
    let (lo, hi) = scene.bounds();
    assert!(!(scene.camera.eye.cmpge(lo).all() && scene.camera.eye.cmple(hi).all()));
}

#[test]
fn gltf_with_an_external_buffer_loads_from_its_folder() {
    let dir = temp_dir("external-buffer");
    std::fs::write(dir.join("tri data.bin"), triangle_bin()).unwrap();
    std::fs::write(
        dir.join("tri.gltf"),
        triangle_json(r#"{"byteLength": 44, "uri": "tri%20data.bin"}"#, 3, ""),
    )
    .unwrap();
    let scene = Scene::load(&dir.join("tri.gltf")).unwrap();
    assert_eq!(scene.meshes[0].indices, vec![0, 1, 2]);
    // Without a folder, the external reference is an error naming the file.
    let bytes = std::fs::read(dir.join("tri.gltf")).unwrap();
    let err = load_gltf_from_slice(&bytes, None, Path::new("mem.gltf")).unwrap_err();
    assert_mentions(&err.to_string(), "mem.gltf", &["external file"]);
}

#[test]
fn glb_triangle_gets_computed_normals() {
    let model = load_gltf_from_slice(
        &glb(&triangle_json(r#"{"byteLength": 44}"#, 3, ""), &triangle_bin()),
        None,
        Path::new("t.glb"),
    )
    .unwrap();
    let prim = &model.primitives[0];
    assert_eq!(prim.name, "t.glb: mesh 0 primitive 0");
    assert!(prim.vertices.iter().all(|v| (v.normal - Vec3::Z).length() < 1e-6));
    assert_eq!(prim.albedo, Vec3::ONE, "glTF's default base colour is white");
}

/// Every plane, sphere and mesh instance is one object: its meshes and its proxies share an
/// id no other object has, and no receiver mesh is without one (the receivers store it in
/// position.w, where w > 0 marks a receiver).
#[test]
fn meshes_and_proxies_carry_their_objects_id() {
    let scene = Scene::default_scene();
    let pose = scene.pose_at(scene.time);
    let objects: Vec<u32> = scene.meshes.iter().map(|m| m.object).collect();
    // The plane, the sphere, the two mannequins: four distinct ids, none of them 0.
    assert!(objects.iter().all(|&o| o != proxygi_core::NO_OBJECT), "{objects:?}");
    let mut distinct = objects.clone();
    distinct.sort_unstable();
    distinct.dedup();
    assert_eq!(distinct.len(), 4, "{objects:?}");
    // The sphere's proxy comes first and is the sphere mesh's object; every mannequin proxy
    // belongs to one of the two mannequins, both of which have proxies; the plane has none.
    assert_eq!(pose.proxies[0].object, objects[1]);
    for proxy in &pose.proxies[1..] {
        assert!(proxy.object == objects[2] || proxy.object == objects[3], "{proxy:?}");
    }
    for walker in [objects[2], objects[3]] {
        assert!(pose.proxies.iter().filter(|p| p.object == walker).count() > 5);
    }
    assert!(pose.proxies.iter().all(|p| p.object != objects[0]), "the plane has no proxy");
}
