//! A clone with nothing beside it works: every example scene under `assets/scenes/` renders
//! from a copy of `assets/` in a fresh folder that holds nothing else (so no scene can
//! reach `../shared` or any other file outside the repository), and a missing file's error
//! prints its cause once.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use proxygi_scene::layers::FrameLayers;

fn proxygi(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_proxygi"))
        .args(args)
        .current_dir(cwd)
        .env("WGPU_BACKEND", std::env::var("WGPU_BACKEND").unwrap_or_else(|_| "vulkan".into()))
        .output()
        .expect("the proxygi binary runs")
}

/// A fresh, empty folder `<temp>/proxygi-bare-<pid>-<name>/outside/`: the copy goes one
/// level below it, so even `../../..` from `assets/scenes/` stays inside this folder.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("proxygi-bare-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let outside = dir.join("outside");
    std::fs::create_dir_all(&outside).unwrap();
    outside
}

fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap_or_else(|e| panic!("{}: {e}", from.display())) {
        let path = entry.unwrap().path();
        let target = to.join(path.file_name().unwrap());
        if path.is_dir() {
            copy_tree(&path, &target);
        } else {
            std::fs::copy(&path, &target).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        }
    }
}

#[test]
fn every_example_scene_renders_from_a_copy_of_assets_with_nothing_beside_it() {
    let outside = scratch("scenes");
    let repo = outside.join("repo");
    copy_tree(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets"), &repo.join("assets"));
    let mut scenes: Vec<PathBuf> = std::fs::read_dir(repo.join("assets/scenes"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    scenes.sort();
    assert!(scenes.len() >= 6, "{scenes:?}");
    for scene in &scenes {
        let out = outside.join(format!("{}.exr", scene.file_stem().unwrap().to_string_lossy()));
        let output = proxygi(
            &[
                "render",
                "--scene",
                scene.to_str().unwrap(),
                "--width",
                "32",
                "--height",
                "24",
                "--out",
                out.to_str().unwrap(),
            ],
            &outside,
        );
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(output.status.success(), "{}:\n{stderr}", scene.display());
        let frame = FrameLayers::read_exr(&out).unwrap_or_else(|e| panic!("{e}"));
        let covered = frame.alpha.iter().filter(|&&a| a > 0.5).count();
        // Every example frames its objects: a good part of the image is surface.
        assert!(covered > frame.pixel_count() / 10, "{}: {covered} covered pixels", scene.display());
        assert_eq!(frame.non_finite_count(), 0, "{}", scene.display());
    }
}

#[test]
fn a_missing_model_is_reported_once_with_its_cause() {
    let outside = scratch("missing");
    let scene = outside.join("scene.json");
    std::fs::write(&scene, r#"{"meshes": [{"path": "no-such-model.glb"}]}"#).unwrap();
    let out = outside.join("out.exr");
    let output =
        proxygi(&["render", "--scene", scene.to_str().unwrap(), "--out", out.to_str().unwrap()], &outside);
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    let line = stderr.lines().find(|l| l.contains("no-such-model.glb")).unwrap_or_else(|| panic!("{stderr}"));
    assert!(line.contains("no-such-model.glb: cannot read: "), "{stderr}");
    // The OS's text ("No such file or directory (os error 2)") once, not once per level.
    assert_eq!(line.matches("(os error").count(), 1, "the cause is printed more than once: {line}");
    assert!(!out.exists());
}
