//! End-to-end tests of the `proxygi` binary: what a user types, what they get back.
//! Registered as a test of the app crate (crates/app/Cargo.toml, `[[test]] cli`).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn proxygi(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_proxygi"))
        .args(args)
        .env("WGPU_BACKEND", std::env::var("WGPU_BACKEND").unwrap_or_else(|_| "vulkan".into()))
        .output()
        .expect("the proxygi binary runs")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("proxygi-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn assets(rel: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets").join(rel).display().to_string()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn tables_json_has_the_documented_document() {
    let out = proxygi(&["tables", "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stdout is one JSON document");
    let lv = &doc["log_visibility"];
    assert_eq!(lv["order"], 4);
    let sin = lv["sin_theta"].as_array().unwrap();
    assert!(sin.len() >= 64 && sin.last().unwrap().as_f64() == Some(1.0));
    assert_eq!(lv["zh"].as_array().unwrap().len(), sin.len());
    assert_eq!(lv["zh"][10].as_array().unwrap().len(), 4);
    assert_eq!(doc["visibility"]["order"], 3);
    assert_eq!(doc["visibility"]["zh"][10].as_array().unwrap().len(), 3);
    for key in ["norm", "a", "b"] {
        assert!(!doc["ol"][key].as_array().unwrap().is_empty(), "ol.{key}");
    }
    assert_eq!(doc["d"]["exact"][5].as_array().unwrap().len(), 3);
    assert_eq!(doc["d"]["paper_fit"][5].as_array().unwrap().len(), 3);
    let eta = &doc["eta"];
    assert!(eta["shadow_order4_tol_1_256"].as_f64().unwrap() > 1.0);
    assert!(eta["indirect_order3"].as_f64().unwrap() > 1.0);
    assert!(doc["convention"].as_str().unwrap().contains("Condon"));
}

#[test]
fn sh_report_prints_every_method() {
    let out = proxygi(&["sh-report", "--json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(doc["methods"].as_array().unwrap().len() >= 7, "OL, HYB 0-4, PS");
    assert!(doc["default_squarings"].as_u64().is_some());
}

#[test]
fn a_missing_scene_is_a_clear_error_and_writes_nothing() {
    let dir = scratch("missing");
    let out_png = dir.join("out.png");
    let out = proxygi(&["render", "--scene", "no/such/scene.json", "--out", out_png.to_str().unwrap()]);
    assert_refused(&out, "no/such/scene.json", &out_png);
}

/// `out` failed with an error naming `what`, no panic, and `output` was not written.
fn assert_refused(out: &std::process::Output, what: &str, output: &std::path::Path) {
    assert!(!out.status.success());
    let err = stderr(out);
    assert!(err.contains(what), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(!output.exists());
}

#[test]
fn a_broken_scene_file_names_the_file_and_writes_nothing() {
    let dir = scratch("broken");
    let scene = dir.join("broken.json");
    std::fs::write(&scene, r#"{"camera": {"eye": [0, 1, 5], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 40.0}, "spheres": [{"center": [0, 1, 0], "radius": -1.0, "albedo": [1, 1, 1]}]"#).unwrap();
    let out_exr = dir.join("out.exr");
    let out = proxygi(&["reference", "--scene", scene.to_str().unwrap(), "--out", out_exr.to_str().unwrap()]);
    assert_refused(&out, "broken.json", &out_exr);
}

#[test]
fn an_unknown_output_format_is_refused_before_rendering() {
    let dir = scratch("format");
    let out = proxygi(&["render", "--out", dir.join("frame.tiff").to_str().unwrap()]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("frame.tiff"), "{}", stderr(&out));
}

#[test]
fn reference_and_render_write_the_shared_exr_layout() {
    let dir = scratch("layout");
    let scene = assets("scenes/spheres.json");
    let reference = dir.join("ref.exr");
    let render = dir.join("gpu.exr");
    // The same scene and frame size for both commands.
    let frame = ["--scene", scene.as_str(), "--width", "24", "--height", "16"];
    let reference_args = ["--spp", "4", "--geometry", "proxies", "--out", reference.to_str().unwrap()];
    let out = proxygi(&[&["reference"][..], &frame, &reference_args].concat());
    assert!(out.status.success(), "{}", stderr(&out));
    let render_args = ["--receiver-scale", "1", "--upsample", "full", "--out", render.to_str().unwrap()];
    let out = proxygi(&[&["render"][..], &frame, &render_args].concat());
    assert!(out.status.success(), "{}", stderr(&out));
    let a = proxygi_scene::layers::FrameLayers::read_exr(&reference).unwrap();
    let b = proxygi_scene::layers::FrameLayers::read_exr(&render).unwrap();
    assert_eq!((a.width, a.height), (24, 16));
    assert_eq!((b.width, b.height), (24, 16));
    // Same camera, same geometry: the primary visibility agrees almost everywhere
    // (rasterization and ray casting may differ on silhouette pixels).
    let differ = a.alpha.iter().zip(&b.alpha).filter(|(x, y)| x != y).count();
    assert!(differ <= a.alpha.len() / 20, "{differ} of {} pixels differ in coverage", a.alpha.len());
}

#[test]
fn render_png_of_the_default_scene() {
    let dir = scratch("png");
    let png = dir.join("default.png");
    let out = proxygi(&["render", "--width", "64", "--height", "48", "--out", png.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let img = image::open(&png).unwrap().to_rgba8();
    assert_eq!(img.dimensions(), (64, 48));
    let distinct: std::collections::HashSet<_> = img.pixels().map(|p| p.0).collect();
    assert!(distinct.len() > 50, "an image, not a flat fill ({} colours)", distinct.len());
    assert!(stderr(&out).contains("wall (frame)"), "{}", stderr(&out));
}

#[test]
fn render_times_repeated_frames() {
    let dir = scratch("frames");
    let png = dir.join("timed.png");
    let args = ["render", "--width", "48", "--height", "32", "--frames", "3", "--out", png.to_str().unwrap()];
    let out = proxygi(&args);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stderr(&out).contains("median of 3 frames after a warm-up frame"), "{}", stderr(&out));
    assert!(image::open(&png).is_ok());
    let refused = proxygi(&["render", "--frames", "0", "--out", dir.join("none.png").to_str().unwrap()]);
    assert!(!refused.status.success() && stderr(&refused).contains("--frames"), "{}", stderr(&refused));
    assert!(!dir.join("none.png").exists());
}
