//! The renderer as the app and `proxygi render` use it: per-pass timings, the EXR layers'
//! consistency, input errors that leave the renderer usable, and headless output files.

mod common;

use proxygi_passes::error::{FrameError, OutputError, SceneError, SettingsError};
use proxygi_passes::headless::{render_to_file_with, OutputFormat};
use proxygi_passes::renderer::{RenderSettings, Renderer};
use proxygi_passes::{buffers, pass_labels, BufferKind, Capture, RenderError};
use proxygi_scene::layers::FrameLayers;
use proxygi_scene::Scene;

fn small() -> RenderSettings {
    RenderSettings { width: 40, height: 32, receiver_scale: 2, ..RenderSettings::default() }
}

#[test]
fn frame_timings_layers_and_input_errors() {
    let gpu = common::gpu();
    let (device, queue) = (&gpu.device, &gpu.queue);
    let scene = Scene::default_scene();
    let mut renderer = Renderer::new(device, queue, &scene, &small()).expect("renderer");
    let stats = renderer.render(device, queue, &scene.pose_at(1.0), &scene.camera).expect("frame");
    assert_eq!(stats.frame, 1);
    assert_eq!(stats.receiver_size, glam::UVec2::new(20, 16));
    // The non-blocking path: once the GPU is idle, the next frame picks the times up.
    let _ = device.poll(wgpu::PollType::wait_indefinitely());
    renderer.render(device, queue, &scene.pose_at(1.0), &scene.camera).expect("frame");
    assert!(
        renderer.timings().iter().any(|(name, _)| name == pass_labels::RESOLVE),
        "{:?}",
        renderer.timings()
    );
    let timings = renderer.wait_timings(device);
    for pass in [
        pass_labels::SKINNING,
        pass_labels::RECEIVERS_DISPLAY,
        pass_labels::RECEIVERS_REDUCE,
        pass_labels::RESOLVE,
    ] {
        let ms = timings.iter().find(|(name, _)| name == pass).map(|(_, ms)| *ms);
        assert!(ms.is_some_and(|ms| ms >= 0.0 && ms.is_finite()), "{pass}: {timings:?}");
    }
    assert!(timings.iter().any(|(name, _)| name.starts_with("accumulate.")), "{timings:?}");
    assert_eq!(renderer.timings(), timings);

    let buffers = renderer.buffers();
    for id in [
        buffers::DISPLAY_POSITION,
        buffers::DISPLAY_NORMAL_DEPTH,
        buffers::DISPLAY_ALBEDO,
        buffers::COARSE_POSITION,
        buffers::COARSE_NORMAL_DEPTH,
        buffers::BEAUTY,
        buffers::FINAL,
    ] {
        assert!(buffers.iter().any(|b| b.id == id), "{} missing from the buffers", id.name());
    }
    let sh: Vec<_> = buffers.iter().filter(|b| matches!(b.kind, BufferKind::Sh16 { .. })).collect();
    assert!(sh.len() >= 4, "the 16 log-SH coefficients take four textures");

    // A normal frame writes only the final image; one capturing the layers every EXR layer
    // but no intermediate at the accumulation resolution (O_p stays as created, zero); one
    // capturing everything those too.
    assert_eq!(renderer.captured(), Capture::Off);
    assert!(matches!(renderer.read_layers(device, queue), Err(OutputError::NotCaptured)));
    let occlusion_dc = |renderer: &Renderer| {
        let texture = renderer.buffers().into_iter().find(|b| b.id == buffers::OCCLUSION.member(0)).unwrap();
        common::read_float_texture(&gpu, &texture.texture).iter().map(|t| t[0].abs()).fold(0.0, f32::max)
    };
    renderer.set_capture(Capture::Layers);
    renderer.render(device, queue, &scene.pose_at(1.0), &scene.camera).expect("captured frame");
    assert_eq!(renderer.captured(), Capture::Layers);
    let layers = renderer.read_layers(device, queue).expect("layers");
    assert_eq!(occlusion_dc(&renderer), 0.0, "a layers capture wrote O_p");
    renderer.set_capture(Capture::All);
    renderer.render(device, queue, &scene.pose_at(1.0), &scene.camera).expect("captured frame");
    assert!(occlusion_dc(&renderer) > 1.0, "a full capture wrote no O_p");
    assert_eq!(renderer.read_layers(device, queue).expect("layers"), layers);
    let covered = layers.alpha.iter().filter(|a| **a == 1.0).count();
    assert!(covered > 100 && covered < layers.pixel_count(), "{covered} covered pixels");
    for i in 0..layers.pixel_count() {
        assert_eq!(layers.irradiance[i], layers.direct[i] + layers.indirect[i]);
        if layers.alpha[i] == 1.0 {
            assert!((layers.normal[i].length() - 1.0).abs() < 1e-4, "pixel {i}: {}", layers.normal[i]);
            // beauty = albedo / pi * irradiance with albedo in [0, 1].
            let bound = layers.irradiance[i] / std::f32::consts::PI + 1e-6;
            assert!(layers.beauty[i].cmple(bound).all(), "pixel {i}: {} > {bound}", layers.beauty[i]);
        } else {
            assert_eq!(layers.irradiance[i], glam::Vec3::ZERO);
            assert!(layers.beauty[i].min_element() > 0.0, "the sky is visible behind");
        }
    }
    assert_eq!(layers.non_finite_count(), 0);

    // Bad inputs are errors that leave the renderer usable (same renderer: pipeline
    // compilation dominates a test's time).
    let zero = RenderSettings { width: 0, ..small() };
    assert!(matches!(
        renderer.set_settings(device, queue, &zero),
        Err(RenderError::Settings(SettingsError::InvalidSize { .. }))
    ));
    let no_scale = RenderSettings { receiver_scale: 0, ..small() };
    assert!(matches!(
        renderer.set_settings(device, queue, &no_scale),
        Err(RenderError::Settings(SettingsError::InvalidReceiverScale { .. }))
    ));
    assert_eq!(*renderer.settings(), small());
    let mut pose = scene.pose_at(0.0);
    pose.palettes.truncate(1);
    assert!(matches!(
        renderer.render(device, queue, &pose, &scene.camera),
        Err(RenderError::Scene(SceneError::MissingPalette { .. }))
    ));
    let mut camera = scene.camera;
    camera.target = camera.eye;
    assert!(matches!(
        renderer.render(device, queue, &scene.pose_at(0.0), &camera),
        Err(RenderError::Frame(FrameError::InvalidCamera { .. }))
    ));
    let stats = renderer
        .render(device, queue, &scene.pose_at(0.0), &scene.camera)
        .expect("a good frame after the bad ones");
    assert_eq!(stats.frame, 5, "refused frames are not counted");
}

#[test]
fn headless_writes_exr_and_png_atomically() {
    let gpu = common::gpu();
    let scene = Scene::builtin("spheres").expect("built-in spheres scene");
    let dir = common::output_dir().join("headless");
    std::fs::create_dir_all(&dir).expect("output folder");
    let settings = small();

    let exr = dir.join("spheres.exr");
    let summary = render_to_file_with(&gpu, &scene, 0.0, &settings, &exr, 1).expect("exr");
    assert_eq!(summary.format, OutputFormat::Exr);
    assert_eq!(summary.non_finite, 0);
    assert!(summary.gpu_bytes > 0);
    let layers = FrameLayers::read_exr(&exr).expect("read back");
    assert_eq!((layers.width, layers.height), (40, 32));
    // The ground far from the sphere sees nearly the whole sky: E close to pi, beauty 0.8.
    let corner = layers.index(2, 30);
    assert_eq!(layers.alpha[corner], 1.0);
    assert!((layers.beauty[corner].x - 0.8).abs() < 0.08, "{}", layers.beauty[corner]);

    let png = dir.join("spheres.png");
    let timed = render_to_file_with(&gpu, &scene, 0.0, &settings, &png, 3).expect("png");
    let image = image::open(&png).expect("png reads").to_rgba8();
    assert_eq!(image.dimensions(), (40, 32));
    // Three timed frames after a warm-up: each pass's median, the same passes as one frame
    // of the same output (an EXR's frame adds the captures' passes).
    let once = render_to_file_with(&gpu, &scene, 0.0, &settings, &png, 1).expect("png");
    assert_eq!((summary.frames, once.frames, timed.frames), (1, 1, 3));
    let passes = |s: &proxygi_passes::headless::RenderSummary| {
        s.timings.iter().map(|(p, _)| p.clone()).collect::<Vec<_>>()
    };
    assert_eq!(passes(&timed), passes(&once));
    assert!(timed.wall_ms > 0.0 && timed.timings.iter().all(|(_, ms)| ms.is_finite() && *ms >= 0.0));

    let bad = dir.join("spheres.tiff");
    assert!(matches!(
        proxygi_passes::render_to_file(&scene, 0.0, &settings, &bad, 1),
        Err(RenderError::Output(OutputError::UnknownOutputFormat { .. }))
    ));
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .expect("listing")
        .filter_map(Result::ok)
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp-"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
}

/// Changing a setting the lighting depends on between frames gives the frame a fresh
/// renderer with that setting draws: for each of the sun, the transfer, the ground and the
/// indirect light (which the ground's light belongs to). The ground model must also change
/// the frame at all (the default scene's characters see the ground).
#[test]
fn lighting_settings_apply_between_frames() {
    use proxygi_core::ground::GroundModel;
    use proxygi_core::lit_cosine::TransferModel;
    use proxygi_core::sun::SunModel;
    use proxygi_core::IndirectOperator;
    let gpu = common::gpu();
    let (device, queue) = (&gpu.device, &gpu.queue);
    let scene = Scene::default_scene();
    let frame = |renderer: &mut Renderer| {
        renderer.render(device, queue, &scene.pose_at(1.0), &scene.camera).expect("frame");
        renderer.read_rgba8(device, queue).expect("readback")
    };
    let base = small();
    let mut renderer = Renderer::new(device, queue, &scene, &base).expect("renderer");
    let first = frame(&mut renderer);
    let mut changes = Vec::new();
    for edit in [
        (|p: &mut proxygi_core::ShadeParams| p.ground = GroundModel::Sky) as fn(&mut _),
        |p| p.sun = SunModel::Sh,
        |p| p.transfer = TransferModel::Product,
        |p| p.indirect = IndirectOperator::Off,
    ] {
        let mut settings = base;
        edit(&mut settings.params);
        renderer.set_settings(device, queue, &settings).expect("settings");
        let switched = frame(&mut renderer);
        let fresh = frame(&mut Renderer::new(device, queue, &scene, &settings).expect("renderer"));
        assert_eq!(switched, fresh, "{:?}", settings.params);
        changes.push(switched != first);
        renderer.set_settings(device, queue, &base).expect("settings");
    }
    assert!(changes[0], "the ground model changes the default scene's frame");
}
