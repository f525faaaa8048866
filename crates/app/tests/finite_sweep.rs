//! The parameter sweep: `proxygi render` of the default scene (skinned mannequins, a
//! sphere, the sky; shadows and indirect light) at the extremes of every parameter, each
//! frame checked for a NaN or infinity in every EXR layer. Frames are tiny, so the sweep
//! measures robustness, not looks.

use std::path::{Path, PathBuf};
use std::process::Command;

use proxygi_scene::layers::FrameLayers;

/// One case: a label and the arguments after `render`, before `--out`.
struct Case {
    label: &'static str,
    args: Vec<String>,
}

fn case(label: &'static str, args: &[&str]) -> Case {
    Case { label, args: args.iter().map(|a| (*a).to_string()).collect() }
}

/// A small frame (16x12, receiver scale 4 unless the case sets them) with `extra` appended.
fn small(label: &'static str, extra: &[&str]) -> Case {
    let mut args = vec!["--width", "16", "--height", "12"];
    args.extend_from_slice(extra);
    case(label, &args)
}

fn cases() -> Vec<Case> {
    let mut cases = vec![
        small("eta near 1", &["--eta-shadow", "1.0001", "--eta-indirect", "1.0001"]),
        small("eta 1000", &["--eta-shadow", "1000", "--eta-indirect", "1000"]),
        small("0 squarings", &["--exp-squarings", "0"]),
        small("8 squarings", &["--exp-squarings", "8"]),
        case("receiver scale 8 on 7x5", &["--width", "7", "--height", "5", "--receiver-scale", "8"]),
        case("1x1 display", &["--width", "1", "--height", "1"]),
        case("1x1 display at full resolution", &["--width", "1", "--height", "1", "--receiver-scale", "1"]),
        case("16384x8 display", &["--width", "16384", "--height", "8"]),
        small("far future time", &["--time", "1000000"]),
        small("far past time", &["--time=-1000000"]),
        small("large exposure", &["--exposure", "100"]),
        small("small exposure", &["--exposure=-100"]),
    ];
    for operator in ["averaged", "point", "exact", "off"] {
        cases.push(small("indirect operator", &["--indirect", operator]));
        cases.push(small(
            "indirect operator, shadowed bounce",
            &["--indirect", operator, "--bounce", "shadowed"],
        ));
    }
    for rules in ["paper", "receiver-aware", "off"] {
        cases.push(small("rule set", &["--rules", rules]));
    }
    cases.push(small("solid-angle normalization", &["--normalization", "solid-angle"]));
    cases.push(small("shadowed bounce at eta near 1", &["--bounce", "shadowed", "--eta-shadow", "1.0001"]));
    for (sun, transfer) in [("sh", "product"), ("sh", "exact"), ("directional", "product")] {
        cases.push(small("sun and transfer", &["--sun", sun, "--transfer", transfer]));
    }
    cases.push(small("exact transfer at eta near 1", &["--eta-shadow", "1.0001", "--exp-squarings", "0"]));
    for upsample in ["bilateral", "bilinear", "full"] {
        for fallback in ["reshade", "interpolate"] {
            cases.push(small("upsample and fallback", &["--upsample", upsample, "--fallback", fallback]));
        }
    }
    cases
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("proxygi-finite-sweep-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Renders `args` to `out` and reads the layers back; panics with the command's stderr.
fn render(args: &[String], out: &Path) -> FrameLayers {
    let output = Command::new(env!("CARGO_BIN_EXE_proxygi"))
        .arg("render")
        .args(args)
        .arg("--out")
        .arg(out)
        .env("WGPU_BACKEND", std::env::var("WGPU_BACKEND").unwrap_or_else(|_| "vulkan".into()))
        .output()
        .expect("the proxygi binary runs");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "render {args:?} failed:\n{stderr}");
    FrameLayers::read_exr(out).unwrap_or_else(|e| panic!("{}: {e}", out.display()))
}

/// The distinct RGB colours of a PNG.
fn png_colours(path: &Path) -> std::collections::BTreeSet<[u8; 3]> {
    let image = image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).to_rgb8();
    image.pixels().map(|p| p.0).collect()
}

/// The first non-finite sample of each layer, by name.
fn non_finite_layers(frame: &FrameLayers) -> Vec<String> {
    let vectors = [
        ("beauty (R, G, B)", &frame.beauty),
        ("irradiance", &frame.irradiance),
        ("direct", &frame.direct),
        ("indirect", &frame.indirect),
        ("position", &frame.position),
        ("normal", &frame.normal),
    ];
    let mut bad = Vec::new();
    for (name, layer) in vectors {
        if let Some(i) = layer.iter().position(|v| !v.is_finite()) {
            bad.push(format!("{name} at pixel {i}: {}", layer[i]));
        }
    }
    if let Some(i) = frame.alpha.iter().position(|a| !a.is_finite()) {
        bad.push(format!("A at pixel {i}: {}", frame.alpha[i]));
    }
    bad
}

#[test]
fn every_layer_is_finite_at_the_extremes_of_every_parameter() {
    let dir = scratch("layers");
    let mut failures = Vec::new();
    for (index, case) in cases().iter().enumerate() {
        let out = dir.join(format!("case-{index}.exr"));
        let frame = render(&case.args, &out);
        let (width, height) = (frame.width, frame.height);
        let covered = frame.alpha.iter().filter(|&&a| a > 0.5).count();
        println!("{} {:?}: {width}x{height}, {covered} covered pixels", case.label, case.args);
        // Every case frames part of the scene (at 1x1, the mannequin under the centre), so
        // "finite" is about shaded surfaces, not an empty background.
        assert!(covered > 0, "{} {:?}: no surface in the frame", case.label, case.args);
        let bad = non_finite_layers(&frame);
        if !bad.is_empty() {
            failures.push(format!("{} {:?}: {}", case.label, case.args, bad.join("; ")));
        }
    }
    assert!(failures.is_empty(), "non-finite layers:\n{}", failures.join("\n"));
}

#[test]
fn a_huge_exposure_saturates_to_white_instead_of_nan_black() {
    // Every pixel of the default scene has some radiance, so 2^100 times it is far past
    // the tone map's white point. An unbounded ACES fit computes inf / inf = NaN there,
    // which the clamp turns into black.
    let dir = scratch("exposure");
    for stops in ["20", "100", "127"] {
        let png = dir.join(format!("exposure-{stops}.png"));
        let output = Command::new(env!("CARGO_BIN_EXE_proxygi"))
            .args(["render", "--width", "16", "--height", "12", "--exposure", stops, "--out"])
            .arg(&png)
            .env("WGPU_BACKEND", std::env::var("WGPU_BACKEND").unwrap_or_else(|_| "vulkan".into()))
            .output()
            .expect("the proxygi binary runs");
        assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
        let colours = png_colours(&png);
        assert_eq!(colours.into_iter().collect::<Vec<_>>(), [[255, 255, 255]], "exposure {stops}");
    }
}
