//! The display-resolution resolve of the accumulation against eq. 11 evaluated on the CPU:
//! bilateral weights, the fallback decision at silhouettes (reshade with culled proxies,
//! interpolated shading) and the shaded result, on analytic receiver scenes
//! (`common/accumulation.rs`). Tolerances as in `accumulate_vs_cpu.rs`.

#[path = "common/accumulation.rs"]
mod accumulation;
mod common;

use accumulation::*;
use proxygi_core::NO_OBJECT;

/// At scale 1 every display pixel sits on one coarse sample with bilinear weight 1: the
/// bilateral result must equal full-resolution shading up to the rounding of `w / w`.
#[test]
fn bilateral_at_scale_one_equals_full_resolution() {
    let scene = sphere_scene();
    let params = ShadeParams::paper();
    let bilateral = run(&default_run(&scene, params));
    let full = run(&Run {
        mode: AccumulationMode::new(Upsample::Full, Fallback::Reshade),
        ..default_run(&scene, params)
    });
    let mut worst = 0.0f32;
    let mut compared = 0;
    for t in 0..bilateral.direct.len() {
        if full.direct[t][3] == 0.0 {
            assert_eq!(bilateral.direct[t][3], 0.0);
            continue;
        }
        for c in 0..3 {
            let scale = full.direct[t][c].abs().max(1e-3);
            worst = worst.max((bilateral.direct[t][c] - full.direct[t][c]).abs() / scale);
            worst = worst.max((bilateral.indirect[t][c] - full.indirect[t][c]).abs() / scale);
        }
        compared += 1;
    }
    eprintln!("bilateral vs full at scale 1: {worst} over {compared} pixels");
    assert!(compared > 1000);
    // Identical arithmetic on identical inputs; 1e-5 allows for different instruction
    // selection (fused multiply-adds) in the two pipelines.
    assert!(worst < 1e-5, "bilateral at scale 1 differs from full by {worst}");
    let mask = bilateral.buffer(buffers::UPSAMPLE_FALLBACK);
    assert!(mask.iter().all(|m| m[0] == 0.0), "no fallback at scale 1");
}

#[test]
fn fallback_only_at_silhouettes_and_reshade_matches_cpu() {
    let scene = step_edge_scene();
    let params = ShadeParams::paper();
    let display = UVec2::splat(64);
    let lighting = lighting();
    for fallback in [Fallback::Reshade, Fallback::InterpolateShaded] {
        let r = run(&Run {
            mode: AccumulationMode::new(Upsample::Bilateral, fallback),
            display,
            scale: 4,
            ..default_run(&scene, params)
        });
        let mask = r.buffer(buffers::UPSAMPLE_FALLBACK);
        let w = display.x as usize;
        let surface = |i: i64, j: i64| -> Option<usize> {
            (i >= 0 && j >= 0 && i < w as i64 && j < w as i64)
                .then(|| r.display[j as usize * w + i as usize].map(|x| x.surface))
                .flatten()
        };
        let mut masked = 0;
        let mut strip = 0;
        for j in 0..w as i64 {
            for i in 0..w as i64 {
                let t = j as usize * w + i as usize;
                let here = surface(i, j);
                if here == Some(2) {
                    strip += 1;
                    // No coarse sample on the strip: every strip pixel must fall back.
                    assert_eq!(mask[t][0], 1.0, "strip pixel ({i}, {j}) did not fall back");
                }
                if mask[t][0] == 0.0 {
                    continue;
                }
                masked += 1;
                // A silhouette: some pixel within the coarse spacing shows another surface.
                let near_edge = (-4..=4).any(|dj| (-4..=4).any(|di| surface(i + di, j + dj) != here));
                assert!(near_edge, "fallback at ({i}, {j}) away from any silhouette");
                let receiver = r.display[t].expect("fallback pixels have receivers");
                let got = r.direct[t];
                let want = match fallback {
                    Fallback::Reshade => {
                        let cpu = shade_point(
                            receiver.p,
                            receiver.n,
                            NO_OBJECT,
                            &scene.proxies,
                            &lighting,
                            &params,
                            &r.tables,
                        );
                        let err = max_rel3(got, cpu.direct, cpu.unshadowed).max(max_rel3(
                            r.indirect[t],
                            cpu.indirect,
                            cpu.unshadowed,
                        ));
                        assert!(err < SHADE_TOL, "reshaded pixel ({i}, {j}) differs from the CPU by {err}");
                        continue;
                    }
                    Fallback::InterpolateShaded => bilinear_coarse(&r, display, 4, i as usize, j as usize),
                };
                for c in 0..3 {
                    assert!(
                        (got[c] - want[c]).abs() <= 1e-4 * want[c].abs().max(1.0),
                        "interpolated pixel ({i}, {j}): {got:?} vs {want:?}"
                    );
                }
            }
        }
        eprintln!("{fallback:?}: {masked} fallback pixels, strip of {strip}");
        assert!(strip > 0 && masked >= strip);
        // Far fewer than the silhouette band: the straight edge itself is always matched.
        assert!(masked < 3 * strip, "{masked} fallback pixels for a strip of {strip}");
    }
}

/// The reshade fallback culls proxies per workgroup against the box of its receiver points
/// (`reshade.wgsl`). With 400 small proxies over the scene, most out of every fallback
/// pixel's reach and some within it, the reshaded pixels still match `shade_point` over the
/// whole list.
#[test]
fn reshade_culling_keeps_every_proxy_that_reaches() {
    let mut scene = step_edge_scene();
    for k in 0..400 {
        let (gx, gy) = ((k % 20) as f32, (k / 20) as f32);
        let center = Vec3::new(-1.5 + 0.15 * gx, -1.5 + 0.15 * gy, 0.05 + 0.01 * (k % 5) as f32);
        scene.proxies.push(proxy(center, 0.012, Vec3::splat(0.6)));
    }
    let params = ShadeParams::paper();
    let display = UVec2::splat(64);
    let lighting = lighting();
    let r = run(&Run {
        mode: AccumulationMode::new(Upsample::Bilateral, Fallback::Reshade),
        display,
        scale: 4,
        ..default_run(&scene, params)
    });
    let mask = r.buffer(buffers::UPSAMPLE_FALLBACK);
    let mut points = Vec::new();
    for (t, m) in mask.iter().enumerate() {
        if m[0] != 1.0 {
            continue;
        }
        let receiver = r.display[t].expect("fallback pixels have receivers");
        let cpu =
            shade_point(receiver.p, receiver.n, NO_OBJECT, &scene.proxies, &lighting, &params, &r.tables);
        let err = max_rel3(r.direct[t], cpu.direct, cpu.unshadowed).max(max_rel3(
            r.indirect[t],
            cpu.indirect,
            cpu.unshadowed,
        ));
        assert!(err < SHADE_TOL, "reshaded pixel {t} differs from the CPU by {err}");
        points.push(receiver.p);
    }
    // Both kinds exist: proxies reaching some fallback pixel, which the culling must keep,
    // and proxies reaching none, which it may drop.
    let eta = params.eta_shadow.max(params.eta_indirect);
    let reaching = scene
        .proxies
        .iter()
        .filter(|q| points.iter().any(|p| (q.center - *p).length() < eta * q.radius))
        .count();
    eprintln!("{} reshaded pixels; {reaching} of {} proxies reach one", points.len(), scene.proxies.len());
    assert!(points.len() > 50, "only {} fallback pixels", points.len());
    assert!(
        reaching > 2 && reaching < scene.proxies.len() / 2,
        "{reaching} proxies reach: the culling is not exercised"
    );
}

/// Eq. 11 evaluated on the CPU from the read-back coarse buffers: the weights, the fallback
/// decision and the interpolated, display-shaded result, against the GPU's upsampling.
#[test]
fn upsampling_matches_eq_11_evaluated_on_the_cpu() {
    let scene = sphere_scene();
    let params = ShadeParams::paper();
    let lighting = lighting();
    let (display, scale) = (UVec2::splat(64), 2);
    let coarse = receiver_size(display, scale);
    for upsample in [Upsample::Bilateral, Upsample::Bilinear] {
        let mode = AccumulationMode::new(upsample, Fallback::Reshade);
        let r = run(&Run { mode, display, scale, ..default_run(&scene, params) });
        let weights = r.buffer(buffers::UPSAMPLE_WEIGHTS);
        let mask = r.buffer(buffers::UPSAMPLE_FALLBACK);
        let indirect = r.buffer(buffers::SHADE_INDIRECT);
        let (mut worst_weight, mut worst_shade, mut interpolated) = (0.0f32, 0.0f32, 0);
        for j in 0..display.y as usize {
            for i in 0..display.x as usize {
                let t = j * display.x as usize + i;
                let Some(target) = r.display[t] else { continue };
                let u = Vec2::new(i as f32 + 0.5, j as f32 + 0.5) / scale as f32 - 0.5;
                let base = u.floor();
                let f = u - base;
                let mut w = [0.0f32; 4];
                let mut texels = [0usize; 4];
                for (k, (dx, dy)) in [(0, 0), (1, 0), (0, 1), (1, 1)].into_iter().enumerate() {
                    let x = (base.x as i64 + dx).clamp(0, coarse.x as i64 - 1) as usize;
                    let y = (base.y as i64 + dy).clamp(0, coarse.y as i64 - 1) as usize;
                    texels[k] = y * coarse.x as usize + x;
                    let Some(sample) = r.coarse[texels[k]] else { continue };
                    let wb = if dx == 1 { f.x } else { 1.0 - f.x } * if dy == 1 { f.y } else { 1.0 - f.y };
                    w[k] = match upsample {
                        Upsample::Bilinear => wb,
                        _ => {
                            let eps = (mode.depth_epsilon * target.depth.abs()).max(1e-6);
                            let wn = target.n.dot(sample.n).max(0.0).powi(32);
                            wb * wn * eps / (eps + (target.depth - sample.depth).abs())
                        }
                    };
                }
                for k in 0..4 {
                    worst_weight = worst_weight.max((weights[t][k] - w[k]).abs());
                }
                let total: f32 = w.iter().sum();
                let fallback = match upsample {
                    Upsample::Bilinear => total <= 0.0,
                    _ => total < mode.fallback_threshold,
                };
                // Skip totals within rounding of the threshold, where either decision is right.
                if (total - mode.fallback_threshold).abs() > 1e-4 || upsample == Upsample::Bilinear {
                    assert_eq!(mask[t][0] == 1.0, fallback, "fallback decision at ({i}, {j}), total {total}");
                }
                if fallback {
                    continue;
                }
                let mut occlusion = [0.0f32; 16];
                let mut ind = Vec3::ZERO;
                for k in 0..4 {
                    let o = r.sh16(buffers::OCCLUSION, texels[k]);
                    for (acc, v) in occlusion.iter_mut().zip(o) {
                        *acc += w[k] / total * v;
                    }
                    ind += w[k] / total * Vec3::from_slice(&indirect[texels[k]][..3]);
                }
                let direct = direct_from_occlusion(&occlusion, target.n, &lighting);
                let unshadowed = direct_from_occlusion(
                    &std::array::from_fn(|k| if k == 0 { SQRT_4PI } else { 0.0 }),
                    target.n,
                    &lighting,
                );
                worst_shade = worst_shade.max(max_rel3(r.direct[t], direct, unshadowed));
                worst_shade = worst_shade.max(max_rel3(r.indirect[t], ind, unshadowed));
                interpolated += 1;
            }
        }
        eprintln!(
            "{upsample:?}: {interpolated} interpolated pixels, weights {worst_weight}, shade {worst_shade}"
        );
        assert!(interpolated > 2000);
        // Weights in [0, 1] from a handful of f32 operations (x^32 by squarings on the GPU,
        // powi here): 1e-5 absolute.
        assert!(worst_weight < 1e-5, "{upsample:?}: weights differ by {worst_weight}");
        assert!(worst_shade < SHADE_TOL, "{upsample:?}: upsampled shading differs by {worst_shade}");
    }
}
