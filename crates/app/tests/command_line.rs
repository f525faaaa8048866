//! End-to-end tests of the `proxygi` binary's argument handling and environment: negative
//! numbers, the one settings validator, and runs outside `scripts/run.sh` (no
//! `XDG_RUNTIME_DIR`).

use std::path::PathBuf;
use std::process::{Command, Output};

fn proxygi(args: &[&str]) -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_proxygi"));
    command.args(args).env("WGPU_BACKEND", std::env::var("WGPU_BACKEND").unwrap_or_else(|_| "vulkan".into()));
    command
}

fn run(command: &mut Command) -> Output {
    command.output().expect("the proxygi binary runs")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("proxygi-command-line-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn negative_time_and_exposure_render() {
    let dir = scratch("negative");
    let png = dir.join("early.png");
    let out = run(&mut proxygi(&[
        "render",
        "--width",
        "32",
        "--height",
        "24",
        "--time",
        "-5",
        "--exposure",
        "-1.5",
        "--out",
        png.to_str().unwrap(),
    ]));
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stderr(&out).contains("t = -5 s"), "{}", stderr(&out));
    assert_eq!(image::open(&png).unwrap().to_rgba8().dimensions(), (32, 24));
}

#[test]
fn out_of_range_settings_are_refused_by_the_validator_before_rendering() {
    let dir = scratch("invalid");
    let png = dir.join("never.png");
    for (flag, value, message) in [
        ("--eta-shadow", "-2", "eta_shadow must be a finite number >= 1 (got -2)"),
        ("--eta-indirect", "0.5", "eta_indirect must be a finite number >= 1 (got 0.5)"),
        ("--exp-squarings", "9", "exp_squarings must be at most 8 (got 9)"),
        ("--width", "0", "frame size 0x1024 is outside 1..=16384 per axis"),
    ] {
        let out = run(&mut proxygi(&["render", flag, value, "--out", png.to_str().unwrap()]));
        assert!(!out.status.success(), "{flag} {value} was accepted");
        let err = stderr(&out);
        assert!(err.contains(message), "{flag} {value}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        assert!(!png.exists());
    }
}

#[test]
fn the_tiled_accumulation_is_accepted() {
    let dir = scratch("tiled");
    let exr = dir.join("tiled.exr");
    let out = run(&mut proxygi(&[
        "render",
        "--width",
        "24",
        "--height",
        "16",
        "--accumulation",
        "tiled",
        "--out",
        exr.to_str().unwrap(),
    ]));
    assert!(out.status.success(), "{}", stderr(&out));
    let layers = proxygi_scene::layers::FrameLayers::read_exr(&exr).unwrap();
    assert_eq!(layers.non_finite_count(), 0);
}

/// Run directly, without `scripts/env.sh`: the binary makes its own private runtime
/// directory, so the Vulkan loader's complaint never reaches the terminal, and removes it.
#[test]
fn runs_without_a_runtime_dir_print_no_loader_warning_and_clean_up() {
    let dir = scratch("xdg");
    let png = dir.join("frame.png");
    let child = proxygi(&["render", "--width", "16", "--height", "16", "--out", png.to_str().unwrap()])
        .env_remove("XDG_RUNTIME_DIR")
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("the proxygi binary starts");
    let runtime_dir = std::env::temp_dir().join(format!("proxygi-runtime-{}", child.id()));
    let out = child.wait_with_output().expect("the proxygi binary runs");
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(!stderr(&out).contains("XDG_RUNTIME_DIR"), "{}", stderr(&out));
    assert!(png.exists());
    assert!(!runtime_dir.exists(), "{} is left behind", runtime_dir.display());
}
