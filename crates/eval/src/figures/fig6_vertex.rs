//! PG07 Fig. 6: vertex-based (SHEXP) against pixel-based shading, on the same GPU.
//!
//! * Vertex method: the default scene's receivers as one mesh of about 60,000 vertices
//!   (`proxygi_scene::receiver_mesh`: the ground Delaunay-triangulated and refined near the
//!   proxies, plus the characters), every vertex shaded from all proxies on the GPU and the
//!   mesh rasterized with Gouraud-interpolated irradiance (`proxygi_passes::vertex_baseline`).
//! * Image-space method: a 256 x 256 receiver buffer (PG07's default), bilateral upsampling.
//!
//! GPU time per frame: warm-up frames, then repetitions, median of the summed pass times, at
//! the timing display size (1024^2 by default). Error against the Monte Carlo reference with
//! geometry = proxies (so both methods' errors are their sampling and SH errors, not the
//! proxies' fit): GPU frames at 3x the reference's size, compared at the reference's pixel
//! centres (`metrics::centre_samples`), and against the image-space method shaded at every
//! display pixel (`Upsample::Full`), which isolates the sampling error.

use std::path::Path;

use anyhow::Context as _;
use glam::UVec2;
use proxygi_core::ShadeParams;
use proxygi_passes::renderer::RenderSettings;
use proxygi_passes::vertex_baseline::VertexBaseline;
use proxygi_passes::view::FrameView;
use proxygi_scene::receiver_mesh::{build_receiver_mesh, ReceiverMeshSpec};
use proxygi_scene::reference::GeometryMode;

use super::frames::{time_interleaved, FrameTiming, ImageSpaceSubject, VertexSubject};
use super::images::{
    auto_exposure, crop_zoom, difference, outline, tone_map, write_sheet, Panel, PAPER_GREY,
};
use super::metrics::{and, centre_samples, covered, on_plane, ErrorSums};
use super::report::Report;
use super::{Context, Options, MATCH_FACTOR};

/// The paper's receiver buffer, texels per side.
pub const PAPER_RECEIVER: u32 = 256;

/// Writes `fig6_vertex_vs_pixel.png` and the section of the report.
///
/// # Errors
/// Mesh building, rendering, the reference or writing fails.
pub fn run(ctx: &Context, out: &Path, options: &Options, report: &mut Report) -> anyhow::Result<()> {
    let scene = &ctx.default_scene;
    let pose = scene.pose_at(scene.time);
    let (device, queue) = (&ctx.gpu.device, &ctx.gpu.queue);
    let spec = ReceiverMeshSpec { target_vertices: options.mesh_vertices, ..ReceiverMeshSpec::default() };
    let mesh = build_receiver_mesh(scene, &pose, &spec).context("building the receiver mesh")?;
    let params = ShadeParams::paper();
    let lighting = scene.lighting(&params);

    // Timing at the timing display size with a 256^2 receiver buffer.
    let size = options.timing_size;
    let scale = (size / PAPER_RECEIVER).max(1);
    let view = FrameView::new(&scene.camera, UVec2::splat(size)).context("the scene camera")?;
    let baseline =
        VertexBaseline::new(device, queue, &mesh, &ctx.tables, &params, &lighting, UVec2::splat(size))
            .context("creating the vertex baseline")?;
    let mut vertex_subject = VertexSubject { baseline, pose: pose.clone(), view };
    let settings = RenderSettings {
        width: size,
        height: size,
        receiver_scale: scale,
        params,
        ..RenderSettings::uniform()
    };
    let mut image_subject = ImageSpaceSubject::new(&ctx.gpu, scene, &settings)?;
    let times = time_interleaved(&ctx.gpu, &mut [&mut vertex_subject, &mut image_subject], options.reps)?;
    let (vertex_time, image_time) = (&times[0], &times[1]);
    drop(image_subject);
    let mut baseline = vertex_subject.baseline;

    // Quality at 3x the reference's size.
    let reference = ctx.reference(GeometryMode::Proxies)?;
    let display = ctx.matched_size();
    let view = FrameView::new(&scene.camera, UVec2::splat(display)).context("the scene camera")?;
    baseline.render(device, queue, &pose.proxies, &view).context("rendering the vertex baseline")?;
    let vertex = baseline.read_layers(device, queue).context("reading the vertex baseline")?;
    let image = &ctx.default_frame()?.layers;
    let full = &ctx.default_full_frame()?.layers;
    let mask_display = covered(&[&vertex, image, full]);
    let vertex_vs_full = ErrorSums::of(&vertex.irradiance, &full.irradiance, &mask_display);
    let image_vs_full = ErrorSums::of(&image.irradiance, &full.irradiance, &mask_display);
    let (vertex_small, image_small, full_small) = (
        centre_samples(&vertex, MATCH_FACTOR),
        centre_samples(image, MATCH_FACTOR),
        centre_samples(full, MATCH_FACTOR),
    );
    let mask = covered(&[&vertex_small, &image_small, &full_small, reference]);
    let against_reference = |l: &proxygi_scene::layers::FrameLayers| {
        (
            ErrorSums::of(&l.irradiance, &reference.irradiance, &mask),
            ErrorSums::of(&l.direct, &reference.direct, &mask),
        )
    };
    let (vertex_ref, vertex_ref_direct) = against_reference(&vertex_small);
    let (image_ref, image_ref_direct) = against_reference(&image_small);
    let (full_ref, full_ref_direct) = against_reference(&full_small);

    // Images: irradiance of a white receiver, one exposure for all; a crop where the vertex
    // method differs most from full-resolution shading.
    let white = |l: &proxygi_scene::layers::FrameLayers| -> Vec<glam::Vec3> {
        l.irradiance.iter().map(|e| *e * std::f32::consts::FRAC_1_PI).collect()
    };
    let exposure = auto_exposure(&white(full), &mask_display, 0.95);
    let show = |l: &proxygi_scene::layers::FrameLayers| {
        tone_map(&white(l), l.width, l.height, exposure, Some(&covered(&[l])), PAPER_GREY)
    };
    let reference_big = {
        let small = show(reference);
        image::imageops::resize(&small, display, display, image::imageops::FilterType::Nearest)
    };
    // The crop: where the vertex method's ground differs most from full-resolution shading
    // (contact shadows, undersampled by the mesh).
    let crop = display / 6;
    let diff = difference(&vertex.irradiance, &full.irradiance);
    let ground = and(&mask_display, &on_plane(full, glam::Vec3::ZERO, glam::Vec3::Y));
    let (cx, cy) = worst_window(&diff, &ground, display, crop);
    let mut panels = [show(&vertex), show(image), reference_big];
    let crops: Vec<image::RgbImage> = [show(&vertex), show(image), show(full)]
        .iter()
        .map(|i| crop_zoom(i, cx, cy, crop, crop, 3))
        .collect();
    for p in &mut panels {
        outline(p, cx, cy, crop, crop, image::Rgb([255, 40, 40]));
    }
    let [v, i, r] = panels;
    let receiver = display.div_ceil(MATCH_FACTOR);
    write_sheet(
        &out.join("fig6_vertex_vs_pixel.png"),
        &[
            vec![
                Panel::new(v, format!("vertex: {} vertices", mesh.vertex_count())),
                Panel::new(i, format!("image space: {receiver}^2 receivers")),
                Panel::new(r, "Monte Carlo (proxies)"),
            ],
            vec![
                Panel::new(crops[0].clone(), "vertex (ground crop x3)"),
                Panel::new(crops[1].clone(), "image space (ground crop x3)"),
                Panel::new(crops[2].clone(), "full resolution (ground crop x3)"),
            ],
        ],
    )?;

    report.section("Fig. 6: vertex-based vs pixel-based shading (same GPU)");
    report.paragraph(&format!(
        "Default scene at t = {} s. Vertex method: {} vertices ({} on the re-meshed ground), {} triangles, every vertex \
         shaded from all {} proxies by a compute pass, Gouraud-rasterized. Image space: receiver buffer {}^2 (1/{scale} \
         of the {size}^2 display), bilateral upsampling. GPU time = sum of the passes' timestamps; {} warm-up + {} \
         timed frames of each, the two methods in turn; adapter: {}.",
        scene.time,
        mesh.vertex_count(),
        mesh.ground_vertices,
        mesh.triangle_count(),
        pose.proxies.len(),
        size / scale,
        options.reps.warmup,
        options.reps.timed,
        ctx.adapter
    ));
    let speedup = vertex_time.frame_ms_median / image_time.frame_ms_median;
    let speedup_wall = vertex_time.wall_ms_median / image_time.wall_ms_median;
    let time_row = |report: &mut Report, name: &str, key: &str, t: &FrameTiming| {
        vec![
            name.to_owned(),
            report.value(&format!("fig6.{key}_ms_median"), t.frame_ms_median),
            report.value(&format!("fig6.{key}_ms_min"), t.frame_ms_min),
            report.value(&format!("fig6.{key}_wall_ms_median"), t.wall_ms_median),
            t.passes_ms
                .iter()
                .map(|(n, ms)| format!("{n} {}", super::report::num(*ms)))
                .collect::<Vec<_>>()
                .join(", "),
        ]
    };
    let rows = vec![
        time_row(report, "vertex (SHEXP-style)", "vertex", vertex_time),
        time_row(report, &format!("image space, {}^2 receivers", size / scale), "image", image_time),
    ];
    report.table(
        &[
            "method",
            "GPU ms/frame (median)",
            "GPU ms (min)",
            "wall ms/frame (median)",
            "passes (median GPU ms)",
        ],
        &rows,
    );
    let speedup_text = report.value("fig6.speedup", speedup);
    let speedup_wall_text = report.value("fig6.speedup_wall", speedup_wall);
    report.paragraph(&format!(
        "Speed-up of the image-space method over the vertex method: **{speedup_text}x** by GPU timestamps, \
         **{speedup_wall_text}x** by wall time (PG07: about 2x on a GeForce 8800 GTX, 60,767 vertices vs a 256^2 receiver \
         buffer). On lavapipe the compute pass's timestamps miss the compute work (see `figures::frames`), so there the \
         wall time is the fair measure of the vertex method."
    ));
    report.paragraph(&format!(
        "Quality: GPU frames at {display}^2 (image space with a {receiver}^2 receiver buffer), compared at the {r}^2 \
         Monte Carlo reference's pixel centres ({spp} spp, geometry = proxies, SH lighting), over {} pixels; and \
         against the image-space method shaded at every display pixel (no sampling error), over {} pixels. Relative \
         RMSE of the irradiance (direct + indirect) and of the direct term.",
        mask.iter().filter(|m| **m).count(),
        mask_display.iter().filter(|m| **m).count(),
        r = ctx.reference_size,
        spp = options.reference_spp,
    ));
    let rows = vec![
        vec![
            "vertex".to_owned(),
            report.value("fig6.vertex_rel_rmse_vs_reference", vertex_ref.relative_rmse()),
            report.value("fig6.vertex_direct_rel_rmse_vs_reference", vertex_ref_direct.relative_rmse()),
            report.value("fig6.vertex_rel_rmse_vs_full", vertex_vs_full.relative_rmse()),
        ],
        vec![
            "image space".to_owned(),
            report.value("fig6.image_rel_rmse_vs_reference", image_ref.relative_rmse()),
            report.value("fig6.image_direct_rel_rmse_vs_reference", image_ref_direct.relative_rmse()),
            report.value("fig6.image_rel_rmse_vs_full", image_vs_full.relative_rmse()),
        ],
        vec![
            "full resolution".to_owned(),
            report.value("fig6.full_rel_rmse_vs_reference", full_ref.relative_rmse()),
            report.value("fig6.full_direct_rel_rmse_vs_reference", full_ref_direct.relative_rmse()),
            "0".to_owned(),
        ],
    ];
    report.table(&["method", "irradiance vs MC", "direct vs MC", "irradiance vs full resolution"], &rows);
    report.image("Fig. 6", "fig6_vertex_vs_pixel.png");
    Ok(())
}

/// The top-left corner of the `size x size` window (on a grid of half-window steps) with
/// the largest summed `values` over `mask`.
#[must_use]
pub fn worst_window(values: &[f32], mask: &[bool], width: u32, size: u32) -> (u32, u32) {
    let height = values.len() as u32 / width.max(1);
    let step = (size / 2).max(1);
    let mut best = (0.0f64, (0, 0));
    let mut y = 0;
    while y + size <= height {
        let mut x = 0;
        while x + size <= width {
            let mut sum = 0.0f64;
            for j in y..y + size {
                for i in x..x + size {
                    let k = (j * width + i) as usize;
                    if mask[k] {
                        sum += f64::from(values[k]);
                    }
                }
            }
            if sum > best.0 {
                best = (sum, (x, y));
            }
            x += step;
        }
        y += step;
    }
    best.1
}
