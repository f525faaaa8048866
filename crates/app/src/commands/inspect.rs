//! No subcommand: the inspector window, or a headless render where there is no display.

use std::path::PathBuf;

use crate::cli::InspectArgs;
use proxygi_inspector::{self as inspector, InspectorOptions};

/// True when a window can be opened (an X11 or Wayland display is named).
fn has_display() -> bool {
    ["DISPLAY", "WAYLAND_DISPLAY"].iter().any(|v| std::env::var_os(v).is_some_and(|s| !s.is_empty()))
}

pub fn run(scene: Option<PathBuf>, args: &InspectArgs) -> anyhow::Result<()> {
    if has_display() {
        return inspector::run(InspectorOptions {
            scene,
            screenshot: args.screenshot.clone(),
            quit_after_frames: args.quit_after_frames,
            frame_report: args.frame_report.clone(),
            choose_accumulation: true,
        });
    }
    if args.screenshot.is_some() || args.frame_report.is_some() {
        anyhow::bail!(
            "--screenshot and --frame-report need a display: run under xvfb-run (see scripts/test.sh)"
        );
    }
    eprintln!(
        "proxygi: no display (DISPLAY and WAYLAND_DISPLAY are unset); rendering the scene headless to {}",
        args.headless_out.display()
    );
    let render_args = crate::cli::RenderArgs::headless_default(args.headless_out.clone());
    super::render::run(scene.as_deref(), &render_args)
}
