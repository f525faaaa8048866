//! `proxygi bench`: GPU time per pass and per frame (timestamp queries; warm-up frames, then
//! repetitions; min and median) of the image-space technique against
//!
//! * the receiver ratio `k` = 1 (shading every display pixel), 2, 4, 8 at one display size
//!   (PG07 section 6: 31, 84, 160, 176 fps at 512^2 for full, 256^2, 128^2, 64^2 receivers),
//! * the number of proxies (crowds of mannequins, 10 to 2,000 proxies),
//! * the expansion factor `eta`,
//! * the display resolution,
//!
//! and the vertex-based baseline (PG07 Fig. 6) on the same device: its time per frame, the
//! image-space method's with a 256^2 receiver buffer, and the speed ratio at equal quality
//! (the coarsest receiver buffer whose sampling error against full-resolution shading is at
//! most the vertex method's). Performance is measured, never asserted. Progress goes to
//! stderr; `--json` prints one JSON document on stdout.

use std::path::Path;

use anyhow::Context;
use glam::UVec2;
use proxygi_core::shader::Lighting;
use proxygi_core::ShadeParams;
use proxygi_passes::accumulate::Upsample;
use proxygi_passes::renderer::RenderSettings;
use proxygi_passes::vertex_baseline::VertexBaseline;
use proxygi_passes::view::FrameView;
use proxygi_passes::Gpu;
use proxygi_scene::layers::FrameLayers;
use proxygi_scene::receiver_mesh::{
    build_receiver_mesh, ReceiverMesh, ReceiverMeshSpec, DEFAULT_TARGET_VERTICES,
};
use proxygi_scene::Scene;
use serde::Serialize;

use crate::cli::BenchArgs;
use crate::figures::frames::{
    time_interleaved, FrameTiming, ImageSpaceSubject, Repetitions, TimedSubject, VertexSubject,
};
use crate::figures::metrics::{covered, ErrorSums};
use crate::figures::scenes;

/// One timed configuration.
#[derive(Clone, Debug, Serialize)]
pub struct Run {
    /// Which sweep it belongs to: `receiver_scale`, `receiver_scale_512`, `proxies`, `eta`,
    /// `resolution`.
    pub sweep: &'static str,
    pub scene: String,
    pub width: u32,
    pub height: u32,
    pub receiver_scale: u32,
    /// `full` (shading every display pixel) or `bilateral`.
    pub upsample: &'static str,
    pub proxies: usize,
    pub eta_shadow: f32,
    pub eta_indirect: f32,
    /// Median milliseconds per pass.
    pub passes_ms: serde_json::Map<String, serde_json::Value>,
    pub frame_ms_min: f64,
    pub frame_ms_median: f64,
    /// `1000 / frame_ms_median`.
    pub fps_median: f64,
    /// Wall time per frame: encode, submit, wait for the GPU (see `figures::frames`).
    pub wall_ms_min: f64,
    pub wall_ms_median: f64,
}

/// Receiver scale against its speed-up over `k = 1`.
#[derive(Clone, Debug, Serialize)]
pub struct Speedup {
    pub width: u32,
    pub receiver_scale: u32,
    pub speedup_vs_full: f64,
    /// The same by wall time.
    pub speedup_vs_full_wall: f64,
    /// GPU ms of the passes that run at display resolution whatever `k` is
    /// (receivers.display, accumulate.upsample, accumulate.reshade, composite; 0 at `k = 1`,
    /// which has no upsampling).
    pub display_passes_ms: f64,
    /// `k = 1`'s frame over `display_passes_ms`: the speed-up that no receiver scale can
    /// exceed while the display-resolution passes cost this much (none at `k = 1`).
    pub speedup_bound: Option<f64>,
}

/// The passes whose cost does not shrink with the receiver scale: receiver setup at display
/// resolution, the upsampling and its reshade fallback, and the composite.
const DISPLAY_PASSES: [&str; 4] =
    ["receivers.display", "accumulate.upsample", "accumulate.reshade", "composite"];

/// The sampling error of one receiver scale against full-resolution shading.
#[derive(Clone, Debug, Serialize)]
pub struct SamplingError {
    pub receiver_scale: u32,
    /// Relative RMSE of the irradiance over the pixels both cover.
    pub rel_rmse_vs_full: f64,
}

/// The vertex baseline against the image-space method.
#[derive(Clone, Debug, Serialize)]
pub struct VertexComparison {
    pub vertices: usize,
    pub width: u32,
    pub height: u32,
    pub passes_ms: serde_json::Map<String, serde_json::Value>,
    pub frame_ms_min: f64,
    pub frame_ms_median: f64,
    pub wall_ms_median: f64,
    /// The image-space run it is compared with (256^2 receiver buffer).
    pub image_space_receiver_scale: u32,
    pub image_space_frame_ms_median: f64,
    pub image_space_wall_ms_median: f64,
    /// `frame_ms_median / image_space_frame_ms_median` (GPU timestamps).
    pub speedup: f64,
    /// The same by wall time (the fair measure on lavapipe, whose compute timestamps miss
    /// the compute work).
    pub speedup_wall: f64,
    /// The vertex method's relative RMSE against full-resolution shading.
    pub rel_rmse_vs_full: f64,
    pub image_space_errors: Vec<SamplingError>,
    /// The coarsest receiver scale at most as wrong as the vertex method.
    pub equal_quality_receiver_scale: u32,
    /// Vertex time over the image-space time at that scale (GPU timestamps).
    pub equal_quality_speedup: f64,
    /// The same by wall time.
    pub equal_quality_speedup_wall: f64,
}

/// The whole benchmark.
#[derive(Clone, Debug, Serialize)]
pub struct BenchReport {
    pub adapter: String,
    pub scene: String,
    pub warmup: u32,
    pub repetitions: u32,
    pub runs: Vec<Run>,
    pub receiver_scale_speedups: Vec<Speedup>,
    pub vertex_baseline: VertexComparison,
}

fn passes_map(t: &FrameTiming) -> serde_json::Map<String, serde_json::Value> {
    t.passes_ms.iter().map(|(n, ms)| (n.clone(), serde_json::json!(ms))).collect()
}

/// The receiver scale giving a 256^2 receiver buffer (PG07's default) at `width`.
fn paper_scale(width: u32) -> u32 {
    (width / 256).max(1)
}

struct Bench<'a> {
    gpu: &'a Gpu,
    reps: Repetitions,
    runs: Vec<Run>,
}

/// The image-space subjects of one sweep, after timing.
type Subjects<'s> = Vec<ImageSpaceSubject<'s>>;

impl Bench<'_> {
    /// Times every `(scene, settings)` of one sweep, and `extra` when given, frame by frame in
    /// turn (`time_interleaved`), and records a run per configuration. Returns the renderers
    /// (their latest frame can be read back) and `extra`'s timing.
    fn sweep<'s>(
        &mut self,
        sweep: &'static str,
        configs: &[(&'s Scene, RenderSettings)],
        extra: Option<&mut (dyn TimedSubject + '_)>,
    ) -> anyhow::Result<(Subjects<'s>, Option<FrameTiming>)> {
        let mut subjects: Subjects<'s> = configs
            .iter()
            .map(|(scene, settings)| ImageSpaceSubject::new(self.gpu, scene, settings))
            .collect::<anyhow::Result<_>>()?;
        let with_extra = extra.is_some();
        let mut timings = {
            let mut list: Vec<&mut dyn TimedSubject> =
                subjects.iter_mut().map(|s| s as &mut dyn TimedSubject).collect();
            if let Some(e) = extra {
                list.push(e);
            }
            time_interleaved(self.gpu, &mut list, self.reps)?
        };
        let extra_timing = if with_extra { timings.pop() } else { None };
        for ((subject, (scene, settings)), t) in subjects.iter().zip(configs).zip(&timings) {
            let run = Run {
                sweep,
                scene: scene.name.clone(),
                width: settings.width,
                height: settings.height,
                receiver_scale: settings.receiver_scale,
                upsample: if settings.upsample == Upsample::Full { "full" } else { "bilateral" },
                proxies: subject.pose.proxies.len(),
                eta_shadow: settings.params.eta_shadow,
                eta_indirect: settings.params.eta_indirect,
                passes_ms: passes_map(t),
                frame_ms_min: t.frame_ms_min,
                frame_ms_median: t.frame_ms_median,
                fps_median: 1000.0 / t.frame_ms_median,
                wall_ms_min: t.wall_ms_min,
                wall_ms_median: t.wall_ms_median,
            };
            eprintln!(
                "  {sweep:<18} {:>4}x{:<4} k={} {:>5} proxies eta={:>4}: GPU {:8.2} ms median, {:8.2} min ({:.1} fps), wall {:8.2} ms",
                run.width,
                run.height,
                run.receiver_scale,
                run.proxies,
                run.eta_shadow,
                run.frame_ms_median,
                run.frame_ms_min,
                run.fps_median,
                run.wall_ms_median
            );
            self.runs.push(run);
        }
        Ok((subjects, extra_timing))
    }
}

/// Settings of one benchmark frame: `k = 1` shades every pixel, larger `k` upsample
/// bilaterally.
fn settings(width: u32, height: u32, k: u32, params: ShadeParams) -> RenderSettings {
    RenderSettings {
        width,
        height,
        receiver_scale: k,
        upsample: if k == 1 { Upsample::Full } else { Upsample::Bilateral },
        params,
        ..RenderSettings::default()
    }
}

/// The display size of the main sweeps.
fn display_size(args: &BenchArgs) -> (u32, u32) {
    let default = if args.quick { 256 } else { 1024 };
    (args.width.unwrap_or(default), args.height.unwrap_or(default))
}

fn validate(args: &BenchArgs) -> anyhow::Result<()> {
    let (w, h) = display_size(args);
    anyhow::ensure!(
        (8..=8192).contains(&w) && (8..=8192).contains(&h),
        "--width and --height must be between 8 and 8192 (got {w}x{h})"
    );
    anyhow::ensure!(args.reps.is_none_or(|r| r >= 1), "--reps must be at least 1");
    Ok(())
}

/// Runs every sweep.
///
/// # Errors
/// Device creation, scene loading or any frame fails.
pub fn measure(scene: &Scene, args: &BenchArgs) -> anyhow::Result<BenchReport> {
    let gpu = Gpu::new_headless().context("creating the GPU device")?;
    let adapter = proxygi_passes::gpu::describe(&gpu.info);
    eprintln!("proxygi bench on {adapter}");
    let reps = if args.quick {
        Repetitions { warmup: args.warmup.unwrap_or(1), timed: args.reps.unwrap_or(2) }
    } else {
        Repetitions { warmup: args.warmup.unwrap_or(3), timed: args.reps.unwrap_or(10) }
    };
    let (w, h) = display_size(args);
    let defaults = ShadeParams::default();
    let mut bench = Bench { gpu: &gpu, reps, runs: Vec::new() };
    let (device, queue) = (&gpu.device, &gpu.queue);

    // Receiver ratio, with the vertex baseline timed in the same rounds; each renderer's
    // last frame is kept for the equal-quality comparison.
    let pose = scene.pose_at(scene.time);
    let target = if args.quick { 16_000 } else { DEFAULT_TARGET_VERTICES };
    let spec = ReceiverMeshSpec { target_vertices: target, ..ReceiverMeshSpec::default() };
    let mesh = build_receiver_mesh(scene, &pose, &spec).context("building the receiver mesh")?;
    let tables = proxygi_tables::generate(&proxygi_tables::TableSpec::default());
    let lighting = Lighting::new(scene.environment.sh);
    let size = UVec2::new(w, h);
    let view = FrameView::new(&scene.camera, size).context("the scene camera")?;
    let baseline = VertexBaseline::new(device, queue, &mesh, &tables, &defaults, &lighting, size)
        .context("creating the vertex baseline")?;
    let mut vertex = VertexSubject { baseline, pose, view };
    let scales = [1, 2, 4, 8];
    let configs: Vec<(&Scene, RenderSettings)> =
        scales.iter().map(|&k| (scene, settings(w, h, k, defaults))).collect();
    let (mut subjects, vertex_time) = bench.sweep("receiver_scale", &configs, Some(&mut vertex))?;
    let frames: Vec<(u32, FrameLayers)> = scales
        .iter()
        .zip(subjects.iter_mut())
        .map(|(&k, s)| s.read_layers(&gpu).map(|l| (k, l)).context("reading a benchmark frame"))
        .collect::<anyhow::Result<_>>()?;
    drop(subjects);
    let vertex_layers = vertex.baseline.read_layers(device, queue).context("reading the vertex baseline")?;
    let vertex_time = vertex_time.context("the vertex baseline's timing")?;
    eprintln!(
        "  vertex baseline    {w:>4}x{h:<4} {} vertices: GPU {:8.2} ms median, wall {:8.2} ms",
        mesh.vertex_count(),
        vertex_time.frame_ms_median,
        vertex_time.wall_ms_median
    );
    drop(vertex);

    if !args.quick && (w, h) != (512, 512) {
        let configs: Vec<_> = scales.iter().map(|&k| (scene, settings(512, 512, k, defaults))).collect();
        bench.sweep("receiver_scale_512", &configs, None)?;
    }
    let k = paper_scale(w);
    let etas: &[f32] = if args.quick { &[5.0, 15.0] } else { &[5.0, 10.0, 15.0, 20.0] };
    let configs: Vec<_> = etas
        .iter()
        .map(|&eta| {
            (
                scene,
                settings(w, h, k, ShadeParams { eta_shadow: eta, eta_indirect: eta * 2.0 / 3.0, ..defaults }),
            )
        })
        .collect();
    bench.sweep("eta", &configs, None)?;
    let sizes: &[u32] = if args.quick { &[64, 128] } else { &[256, 512, 1024, 2048] };
    let configs: Vec<_> = sizes.iter().map(|&s| (scene, settings(s, s, 4, defaults))).collect();
    bench.sweep("resolution", &configs, None)?;
    let counts: &[usize] = if args.quick { &[10, 50] } else { &[10, 50, 200, 500, 1000, 2000] };
    let crowds: Vec<Scene> = counts.iter().map(|&n| scenes::crowd(n)).collect::<anyhow::Result<_>>()?;
    let configs: Vec<_> = crowds.iter().map(|c| (c, settings(w, h, k, defaults))).collect();
    bench.sweep("proxies", &configs, None)?;

    let vertex_baseline =
        vertex_comparison(&mesh, (w, h), &vertex_time, &vertex_layers, &frames, &bench.runs)?;
    let full = |width: u32, sweep: &str| {
        bench.runs.iter().find(|r| r.sweep == sweep && r.width == width && r.receiver_scale == 1)
    };
    let receiver_scale_speedups = bench
        .runs
        .iter()
        .filter(|r| r.sweep.starts_with("receiver_scale"))
        .filter_map(|r| {
            full(r.width, r.sweep).map(|f| {
                let display_passes_ms: f64 = if r.receiver_scale == 1 {
                    0.0
                } else {
                    DISPLAY_PASSES.iter().filter_map(|p| r.passes_ms.get(*p)?.as_f64()).sum()
                };
                Speedup {
                    width: r.width,
                    receiver_scale: r.receiver_scale,
                    speedup_vs_full: f.frame_ms_median / r.frame_ms_median,
                    speedup_vs_full_wall: f.wall_ms_median / r.wall_ms_median,
                    display_passes_ms,
                    speedup_bound: (r.receiver_scale > 1).then(|| f.frame_ms_median / display_passes_ms),
                }
            })
        })
        .collect();
    Ok(BenchReport {
        adapter,
        scene: scene.name.clone(),
        warmup: reps.warmup,
        repetitions: reps.timed,
        runs: bench.runs,
        receiver_scale_speedups,
        vertex_baseline,
    })
}

/// Relative RMSE of the irradiance of `a` against `b` over the pixels both cover.
fn sampling_error(a: &FrameLayers, b: &FrameLayers) -> f64 {
    ErrorSums::of(&a.irradiance, &b.irradiance, &covered(&[a, b])).relative_rmse()
}

fn vertex_comparison(
    mesh: &ReceiverMesh,
    (w, h): (u32, u32),
    t: &FrameTiming,
    layers: &FrameLayers,
    frames: &[(u32, FrameLayers)],
    runs: &[Run],
) -> anyhow::Result<VertexComparison> {
    let full = frames.iter().find(|(k, _)| *k == 1).map(|(_, l)| l).context("the full-resolution frame")?;
    let vertex_error = sampling_error(layers, full);
    let image_space_errors: Vec<SamplingError> = frames
        .iter()
        .map(|(k, l)| SamplingError {
            receiver_scale: *k,
            rel_rmse_vs_full: if *k == 1 { 0.0 } else { sampling_error(l, full) },
        })
        .collect();
    let run_at = |k: u32| runs.iter().find(|r| r.sweep == "receiver_scale" && r.receiver_scale == k);
    let equal = image_space_errors
        .iter()
        .filter(|e| e.rel_rmse_vs_full <= vertex_error)
        .map(|e| e.receiver_scale)
        .max()
        .unwrap_or(1);
    let k = paper_scale(w);
    let image = run_at(k).context("the image-space run at the paper's receiver buffer")?;
    let equal_run = run_at(equal).context("the image-space run at equal quality")?;
    Ok(VertexComparison {
        vertices: mesh.vertex_count(),
        width: w,
        height: h,
        passes_ms: passes_map(t),
        frame_ms_min: t.frame_ms_min,
        frame_ms_median: t.frame_ms_median,
        wall_ms_median: t.wall_ms_median,
        image_space_receiver_scale: k,
        image_space_frame_ms_median: image.frame_ms_median,
        image_space_wall_ms_median: image.wall_ms_median,
        speedup: t.frame_ms_median / image.frame_ms_median,
        speedup_wall: t.wall_ms_median / image.wall_ms_median,
        rel_rmse_vs_full: vertex_error,
        image_space_errors,
        equal_quality_receiver_scale: equal,
        equal_quality_speedup: t.frame_ms_median / equal_run.frame_ms_median,
        equal_quality_speedup_wall: t.wall_ms_median / equal_run.wall_ms_median,
    })
}

/// The table for people.
fn print_table(report: &BenchReport) {
    println!(
        "proxygi bench: {} ({}), {} warm-up + {} timed frames per run",
        report.scene, report.adapter, report.warmup, report.repetitions
    );
    println!(
        "{:<18} {:>9} {:>3} {:>7} {:>5} {:>10} {:>10} {:>8} {:>10}  passes (median GPU ms)",
        "sweep", "size", "k", "proxies", "eta", "GPU med ms", "GPU min ms", "GPU fps", "wall ms"
    );
    for r in &report.runs {
        let passes: Vec<String> =
            r.passes_ms.iter().map(|(n, v)| format!("{n} {:.2}", v.as_f64().unwrap_or(f64::NAN))).collect();
        println!(
            "{:<18} {:>9} {:>3} {:>7} {:>5} {:>10.2} {:>10.2} {:>8.1} {:>10.2}  {}",
            r.sweep,
            format!("{}x{}", r.width, r.height),
            r.receiver_scale,
            r.proxies,
            r.eta_shadow,
            r.frame_ms_median,
            r.frame_ms_min,
            r.fps_median,
            r.wall_ms_median,
            passes.join(", ")
        );
    }
    println!("\nspeed-up over shading every pixel (PG07 at 512^2: 2.7x, 5.2x, 5.7x for k = 2, 4, 8):");
    for s in report.receiver_scale_speedups.iter().filter(|s| s.receiver_scale > 1) {
        println!(
            "  {}^2, k = {}: {:.2}x (GPU), {:.2}x (wall); display-resolution passes {:.1} ms, so at most {:.2}x at any k",
            s.width,
            s.receiver_scale,
            s.speedup_vs_full,
            s.speedup_vs_full_wall,
            s.display_passes_ms,
            s.speedup_bound.unwrap_or(f64::NAN)
        );
    }
    let v = &report.vertex_baseline;
    println!(
        "\nvertex baseline: {} vertices, GPU {:.2} ms / wall {:.2} ms median; image space (k = {}) GPU {:.2} ms / wall {:.2} ms: \
         {:.2}x (GPU) / {:.2}x (wall) faster (PG07: about 2x)",
        v.vertices,
        v.frame_ms_median,
        v.wall_ms_median,
        v.image_space_receiver_scale,
        v.image_space_frame_ms_median,
        v.image_space_wall_ms_median,
        v.speedup,
        v.speedup_wall
    );
    println!(
        "equal quality (sampling error vs full resolution, vertex {:.4}): k = {}, {:.2}x (GPU) / {:.2}x (wall) faster",
        v.rel_rmse_vs_full, v.equal_quality_receiver_scale, v.equal_quality_speedup, v.equal_quality_speedup_wall
    );
}

pub fn run(scene: Option<&Path>, args: &BenchArgs) -> anyhow::Result<()> {
    validate(args)?;
    let scene = super::load_scene(scene)?;
    let report = measure(&scene, args)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report).context("serializing the benchmark")?);
    } else {
        print_table(&report);
    }
    Ok(())
}
