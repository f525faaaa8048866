//! PG07 Fig. 8 and Fig. 9: indirect light.
//!
//! * Fig. 8: the image-space method's indirect layer against Monte Carlo references of the
//!   default scene, one bouncing light off the real meshes (the ray-traced truth; its errors
//!   include the proxies' fit) and one off the proxy spheres (geometry = proxies; what remains
//!   is the method's: the SH exponential under overlap in `xi_p`, the operator, sampling).
//!   Both references light each occluder by the unshadowed environment, as the method does
//!   (PG07's first named error source is thus common to both and not measured here).
//! * Fig. 9: colour bleeding from the default scene's most saturated proxy (the red sphere) onto the ground, indirect
//!   light only, seen close up; measured as the red fraction `r / (r + g + b)` of the indirect
//!   irradiance on the ground next to the sphere against the ground far from it, on the GPU
//!   and in a Monte Carlo reference (real geometry) of the same view.

use std::path::Path;

use glam::Vec3;
use proxygi_core::Proxy;
use proxygi_scene::layers::FrameLayers;
use proxygi_scene::reference::GeometryMode;
use proxygi_scene::{Camera, Scene};

use super::frames::render_frame;
use super::images::{auto_exposure, difference, heat_map, tone_map, write_sheet, Panel, PAPER_GREY};
use super::metrics::{centre_samples, covered, on_plane, ErrorSums};
use super::report::Report;
use super::{reference_of, Context, Options, MATCH_FACTOR};

/// Writes `fig8_indirect.png`, `fig9_colour_bleeding.png` and the sections of the report.
///
/// # Errors
/// Rendering, the references or writing fails.
pub fn run(ctx: &Context, out: &Path, options: &Options, report: &mut Report) -> anyhow::Result<()> {
    fig8(ctx, out, report)?;
    fig9(ctx, out, options, report)
}

fn fig8(ctx: &Context, out: &Path, report: &mut Report) -> anyhow::Result<()> {
    let real = ctx.reference(GeometryMode::Real)?;
    let proxies = ctx.reference(GeometryMode::Proxies)?;
    let ours = centre_samples(&ctx.default_frame()?.layers, MATCH_FACTOR);
    let mask = covered(&[&ours, real, proxies]);
    let n = ctx.reference_size;
    let exposure = auto_exposure(&real.indirect, &mask, 0.99);
    let big = |img: image::RgbImage| image::imageops::resize(&img, 2 * n, 2 * n, image::imageops::FilterType::Nearest);
    let show = |l: &FrameLayers| big(tone_map(&l.indirect, n, n, exposure, Some(&mask), PAPER_GREY));
    let full_scale = 0.8 / exposure * 0.25;
    let error = |l: &FrameLayers, r: &FrameLayers| big(heat_map(&difference(&l.indirect, &r.indirect), n, n, full_scale, Some(&mask)));
    write_sheet(
        &out.join("fig8_indirect.png"),
        &[
            vec![
                Panel::new(show(real), "ray traced, real geometry"),
                Panel::new(show(proxies), "ray traced, proxies"),
                Panel::new(show(&ours), "ours (image space)"),
            ],
            vec![
                Panel::new(error(&ours, real), "|ours - real|"),
                Panel::new(error(&ours, proxies), "|ours - proxies|"),
                Panel::new(error(proxies, real), "|proxies - real|"),
            ],
        ],
    )?;
    let against = |l: &FrameLayers, r: &FrameLayers| ErrorSums::of(&l.indirect, &r.indirect, &mask);
    let rows = vec![
        vec![
            "ours vs ray traced (real geometry)".to_owned(),
            report.value("fig8.ours_vs_real_rel_rmse", against(&ours, real).relative_rmse()),
            report.value("fig8.ours_vs_real_rmse", against(&ours, real).rmse()),
        ],
        vec![
            "ours vs ray traced (proxies)".to_owned(),
            report.value("fig8.ours_vs_proxies_rel_rmse", against(&ours, proxies).relative_rmse()),
            report.value("fig8.ours_vs_proxies_rmse", against(&ours, proxies).rmse()),
        ],
        vec![
            "proxies vs real (ray traced, the proxy model's error)".to_owned(),
            report.value("fig8.proxies_vs_real_rel_rmse", against(proxies, real).relative_rmse()),
            report.value("fig8.proxies_vs_real_rmse", against(proxies, real).rmse()),
        ],
    ];
    report.section("Fig. 8: indirect light vs the Monte Carlo reference");
    report.paragraph(&format!(
        "Default scene, indirect layer only. Ours: {d}^2 display with a {n}^2 receiver buffer, averaged operator, compared \
         at the {n}^2 references' pixel centres ({} pixels). Error maps: full scale = 1/4 of the real-geometry reference's \
         99th-percentile luminance.",
        mask.iter().filter(|m| **m).count(),
        d = ctx.matched_size(),
    ));
    report.table(&["comparison", "relative RMSE", "RMSE (irradiance units)"], &rows);
    report.image("Fig. 8", "fig8_indirect.png");
    Ok(())
}

/// The scene seen close up on its most saturated proxy (the default scene's red sphere).
fn close_up(scene: &Scene) -> Option<(Scene, Proxy)> {
    let pose = scene.pose_at(scene.time);
    let chroma = |a: Vec3| a.max_element() - a.min_element();
    let sphere = *pose.proxies.iter().max_by(|a, b| chroma(a.albedo).total_cmp(&chroma(b.albedo)))?;
    let mut close = scene.clone();
    let r = sphere.radius;
    let foot = Vec3::new(sphere.center.x, 0.0, sphere.center.z);
    close.camera = Camera { eye: foot + Vec3::new(-3.0 * r, 4.0 * r, 6.0 * r), target: foot + Vec3::new(-0.6 * r, 0.2 * r, 0.0), up: Vec3::Y, fov_y_deg: 50.0 };
    Some((close, sphere))
}

/// Mean red fraction of the indirect irradiance on ground pixels within `(r, 2r)` of the
/// sphere's foot (next to it) and beyond `8 r` (far), and the pixel counts.
fn red_fractions(l: &FrameLayers, center: Vec3, r: f32) -> ((f64, usize), (f64, usize)) {
    let ground = on_plane(l, Vec3::ZERO, Vec3::Y);
    let foot = Vec3::new(center.x, 0.0, center.z);
    let (mut near, mut far) = ((0.0, 0), (0.0, 0));
    for i in 0..l.pixel_count() {
        let e = l.indirect[i];
        let sum = e.x + e.y + e.z;
        if !ground[i] || sum <= 0.0 {
            continue;
        }
        let d = (l.position[i] - foot).length();
        let f = f64::from(e.x / sum);
        if d > r && d < 2.0 * r {
            near = (near.0 + f, near.1 + 1);
        } else if d > 8.0 * r {
            far = (far.0 + f, far.1 + 1);
        }
    }
    let mean = |(s, n): (f64, usize)| (if n > 0 { s / n as f64 } else { 0.0 }, n);
    (mean(near), mean(far))
}

fn fig9(ctx: &Context, out: &Path, options: &Options, report: &mut Report) -> anyhow::Result<()> {
    report.section("Fig. 9: colour bleeding");
    let Some((scene, sphere)) = close_up(&ctx.default_scene) else {
        report.paragraph("The default scene has no proxies; nothing to show.");
        return Ok(());
    };
    let size = options.image_size;
    let settings = proxygi_passes::renderer::RenderSettings { width: size, height: size, ..Default::default() };
    let frame = render_frame(&ctx.gpu, &scene, scene.time, &settings)?;
    let n = ctx.reference_size / 2;
    let reference = reference_of(&scene, n, options.reference_spp, GeometryMode::Real)?;
    let mask = covered(&[&frame.layers]);
    let exposure = auto_exposure(&frame.layers.indirect, &mask, 0.98);
    let beauty = image::RgbImage::from_raw(size, size, frame.rgb8.clone()).ok_or_else(|| anyhow::anyhow!("a frame's image has the wrong size"))?;
    let reference_image = image::imageops::resize(
        &tone_map(&reference.indirect, n, n, exposure, Some(&covered(&[&reference])), PAPER_GREY),
        size,
        size,
        image::imageops::FilterType::Nearest,
    );
    write_sheet(
        &out.join("fig9_colour_bleeding.png"),
        &[vec![
            Panel::new(beauty, "ours: final image"),
            Panel::new(tone_map(&frame.layers.indirect, size, size, exposure, Some(&mask), PAPER_GREY), "ours: indirect only"),
            Panel::new(reference_image, "ray traced: indirect only"),
        ]],
    )?;
    let (ours_near, ours_far) = red_fractions(&frame.layers, sphere.center, sphere.radius);
    let (reference_near, reference_far) = red_fractions(&reference, sphere.center, sphere.radius);
    let (n_near, n_far) = (ours_near.1, ours_far.1);
    report.paragraph(&format!(
        "The default scene's most saturated proxy, the red sphere (albedo ({}, {}, {})) close up; indirect light only, same exposure. Red fraction \
         r/(r+g+b) of the indirect irradiance on the ground within one radius of the sphere ({n_near} pixels) and beyond \
         8 radii ({n_far} pixels); the ray-traced reference ({n}^2, real geometry) of the same view for comparison.",
        sphere.albedo.x,
        sphere.albedo.y,
        sphere.albedo.z,
    ));
    let cell = |report: &mut Report, key: &str, (value, count): (f64, usize)| {
        if count > 0 {
            report.value(key, value)
        } else {
            "n/a (no such pixels)".to_owned()
        }
    };
    let rows = vec![
        vec!["ours".to_owned(), cell(report, "fig9.ours_red_near", ours_near), cell(report, "fig9.ours_red_far", ours_far)],
        vec![
            "ray traced".to_owned(),
            cell(report, "fig9.reference_red_near", reference_near),
            cell(report, "fig9.reference_red_far", reference_far),
        ],
    ];
    report.table(&["", "red fraction next to the sphere", "red fraction far away"], &rows);
    report.image("Fig. 9", "fig9_colour_bleeding.png");
    Ok(())
}
