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
//!   irradiance on the ground next to the sphere against the direct light's there, on the GPU
//!   and in a Monte Carlo reference (real geometry) of the same view.

use std::path::Path;

use glam::Vec3;
use proxygi_core::{Proxy, ShadeParams};
use proxygi_passes::renderer::RenderSettings;
use proxygi_scene::layers::FrameLayers;
use proxygi_scene::reference::GeometryMode;
use proxygi_scene::{Camera, Scene};

use super::frames::render_frame;
use super::images::{auto_exposure, difference, heat_map, tone_map, write_sheet, Panel, PAPER_GREY};
use super::metrics::{and, centre_samples, covered, on_plane, ErrorSums};
use super::report::Report;
use super::{reference_of, Context, Options, MATCH_FACTOR};

/// The wider indirect expansion factor of Fig. 8's extra frame.
const WIDE_ETA: f32 = 40.0;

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
    let real2 = ctx.second_reference(GeometryMode::Real)?;
    let proxies2 = ctx.second_reference(GeometryMode::Proxies)?;
    let ours = centre_samples(&ctx.default_frame()?.layers, MATCH_FACTOR);
    // The same frame with a four times wider indirect sphere of influence: how much of the
    // error is the far-field bounce light that `eta_indirect` = 10 cuts off.
    let size = ctx.matched_size();
    let wide_settings = RenderSettings {
        width: size,
        height: size,
        receiver_scale: MATCH_FACTOR,
        params: ShadeParams { eta_indirect: WIDE_ETA, ..ShadeParams::paper() },
        ..RenderSettings::uniform()
    };
    let wide = centre_samples(
        &render_frame(&ctx.gpu, &ctx.default_scene, ctx.default_scene.time, &wide_settings)?.layers,
        MATCH_FACTOR,
    );
    // And with the project's defaults (`ShadeParams::default`), chosen with `proxygi accuracy`.
    let defaults = RenderSettings { params: ShadeParams::default(), ..wide_settings };
    let defaults = centre_samples(
        &render_frame(&ctx.gpu, &ctx.default_scene, ctx.default_scene.time, &defaults)?.layers,
        MATCH_FACTOR,
    );
    let mask = covered(&[&ours, real, proxies]);
    let ground = and(&mask, &on_plane(real, Vec3::ZERO, Vec3::Y));
    let objects: Vec<bool> = mask.iter().zip(&ground).map(|(m, g)| *m && !*g).collect();
    let n = ctx.reference_size;
    let exposure = auto_exposure(&real.indirect, &ground, 0.99);
    let big = |img: image::RgbImage| {
        image::imageops::resize(&img, 2 * n, 2 * n, image::imageops::FilterType::Nearest)
    };
    let show = |l: &FrameLayers| big(tone_map(&l.indirect, n, n, exposure, Some(&mask), PAPER_GREY));
    let full_scale = 0.8 / exposure * 0.25;
    let error = |l: &FrameLayers, r: &FrameLayers| {
        big(heat_map(&difference(&l.indirect, &r.indirect), n, n, full_scale, Some(&mask)))
    };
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
    let mut rows = Vec::new();
    let wide_label = format!("ours with eta_indirect = {WIDE_ETA} vs ray traced (proxies)");
    let comparisons: [(&str, &str, &FrameLayers, &FrameLayers); 7] = [
        ("ours (PG07's settings) vs ray traced (proxies)", "ours_vs_proxies", &ours, proxies),
        (&wide_label, "wide_eta_vs_proxies", &wide, proxies),
        (
            "ours with the project's defaults vs ray traced (proxies)",
            "defaults_vs_proxies",
            &defaults,
            proxies,
        ),
        ("ours vs ray traced (real geometry)", "ours_vs_real", &ours, real),
        ("ray traced: proxies vs real geometry (the proxy model)", "proxies_vs_real", proxies, real),
        ("reference noise: proxies, seed 1 vs 2", "noise_proxies", proxies, proxies2),
        ("reference noise: real geometry, seed 1 vs 2", "noise_real", real, real2),
    ];
    for (label, key, a, b) in comparisons {
        let mut row = vec![label.to_owned()];
        for (region, m) in [("ground", &ground), ("objects", &objects)] {
            let e = ErrorSums::of(&a.indirect, &b.indirect, m);
            // The seed-to-seed difference holds the noise of two renders: divide by sqrt 2.
            let noise = if key.starts_with("noise") { std::f64::consts::FRAC_1_SQRT_2 } else { 1.0 };
            row.push(report.value(&format!("fig8.{key}.{region}.rel_rmse"), noise * e.relative_rmse()));
            row.push(report.value(&format!("fig8.{key}.{region}.rmse"), noise * e.rmse()));
        }
        rows.push(row);
    }
    report.section("Fig. 8: indirect light vs the Monte Carlo reference");
    report.paragraph(&format!(
        "Default scene, indirect layer only. Ours: {d}^2 display with a {n}^2 receiver buffer, averaged operator, compared \
         at the {n}^2 references' pixel centres ({spp} spp), separately on the ground ({} pixels) and on the characters \
         and the sphere ({} pixels). The real-geometry reference bounces light off everything, the ground included, which \
         no proxy represents: on the objects its indirect light is mostly the ground's, hence the large error there. \
         The eta_indirect = {WIDE_ETA} row measures what PG07's eta_indirect = 10 cuts off: the bounce light of \
         proxies farther than 10 radii. The defaults row renders with this project's defaults (receiver-aware rules, \
         projected normalization, eta {eta} for both terms with the far field beyond, the shadowed bounce and the \
         ground reflecting onto the characters; README, \"Accuracy\"). Noise rows: one reference's own Monte Carlo error (seed-to-seed RMSE / sqrt 2). Error maps: full scale = 1/4 \
         of the real-geometry reference's 99th-percentile ground luminance.",
        ground.iter().filter(|m| **m).count(),
        objects.iter().filter(|m| **m).count(),
        d = ctx.matched_size(),
        spp = ctx.reference_spp(),
        eta = ShadeParams::default().eta_indirect,
    ));
    report.table(
        &["comparison", "ground rel. RMSE", "ground RMSE", "objects rel. RMSE", "objects RMSE"],
        &rows,
    );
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
    close.camera = Camera {
        eye: foot + Vec3::new(-3.0 * r, 4.0 * r, 6.0 * r),
        target: foot + Vec3::new(-0.6 * r, 0.2 * r, 0.0),
        up: Vec3::Y,
        fov_y_deg: 50.0,
    };
    Some((close, sphere))
}

/// Mean red fraction `r / (r + g + b)` of the indirect and of the direct irradiance on the
/// ground pixels within `(r, 2r)` of the sphere's foot point (next to it), and their count.
fn red_fractions(l: &FrameLayers, center: Vec3, r: f32) -> (f64, f64, usize) {
    let ground = on_plane(l, Vec3::ZERO, Vec3::Y);
    let foot = Vec3::new(center.x, 0.0, center.z);
    let fraction = |e: Vec3| f64::from(e.x / (e.x + e.y + e.z));
    let (mut indirect, mut direct, mut count) = (0.0, 0.0, 0usize);
    for (i, on_ground) in ground.iter().enumerate() {
        let d = (l.position[i] - foot).length();
        let (e, sky) = (l.indirect[i], l.direct[i]);
        if *on_ground && d > r && d < 2.0 * r && e.x + e.y + e.z > 0.0 && sky.x + sky.y + sky.z > 0.0 {
            indirect += fraction(e);
            direct += fraction(sky);
            count += 1;
        }
    }
    let n = count.max(1) as f64;
    (indirect / n, direct / n, count)
}

fn fig9(ctx: &Context, out: &Path, options: &Options, report: &mut Report) -> anyhow::Result<()> {
    report.section("Fig. 9: colour bleeding");
    let Some((scene, sphere)) = close_up(&ctx.default_scene) else {
        report.paragraph("The default scene has no proxies; nothing to show.");
        return Ok(());
    };
    let size = options.image_size;
    let settings = proxygi_passes::renderer::RenderSettings {
        width: size,
        height: size,
        ..proxygi_passes::renderer::RenderSettings::uniform()
    };
    let frame = render_frame(&ctx.gpu, &scene, scene.time, &settings)?;
    let n = ctx.reference_size / 2;
    let reference = reference_of(&scene, n, options.reference_spp, GeometryMode::Real)?;
    let mask = covered(&[&frame.layers]);
    let exposure = auto_exposure(&frame.layers.indirect, &mask, 0.98);
    let beauty = image::RgbImage::from_raw(size, size, frame.rgb8.clone())
        .ok_or_else(|| anyhow::anyhow!("a frame's image has the wrong size"))?;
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
            Panel::new(
                tone_map(&frame.layers.indirect, size, size, exposure, Some(&mask), PAPER_GREY),
                "ours: indirect only",
            ),
            Panel::new(reference_image, "ray traced: indirect only"),
        ]],
    )?;
    let (ours_indirect, ours_direct, n_near) = red_fractions(&frame.layers, sphere.center, sphere.radius);
    let (ref_indirect, ref_direct, n_ref) = red_fractions(&reference, sphere.center, sphere.radius);
    report.paragraph(&format!(
        "The default scene's most saturated proxy, the red sphere (albedo ({}, {}, {})), close up; indirect light only, \
         same exposure. Red fraction r/(r+g+b) of the irradiance on the ground within one radius of the sphere's outline \
         ({n_near} pixels ours, {n_ref} in the {n}^2 ray-traced reference of the same view, real geometry): the indirect \
         light's against the direct light's (the sky's colour) at the same pixels.",
        sphere.albedo.x, sphere.albedo.y, sphere.albedo.z,
    ));
    let mut rows = vec![vec![
        "ours".to_owned(),
        report.value("fig9.ours_red_indirect", ours_indirect),
        report.value("fig9.ours_red_direct", ours_direct),
    ]];
    if n_ref > 0 {
        rows.push(vec![
            "ray traced".to_owned(),
            report.value("fig9.reference_red_indirect", ref_indirect),
            report.value("fig9.reference_red_direct", ref_direct),
        ]);
    }
    report.table(&["", "red fraction, indirect", "red fraction, direct"], &rows);
    report.image("Fig. 9", "fig9_colour_bleeding.png");
    Ok(())
}
