//! `proxygi bench`: GPU time per pass and wall time per frame (timestamp queries; warm-up
//! frames, then repetitions; min and median) of the image-space technique, with both
//! accumulations (PG07's raster splatting and tiled compute) where they are compared:
//!
//! * the receiver ratio `k` = 1 (shading every display pixel), 2, 4, 8 at one display size
//!   (PG07 section 6: 31, 84, 160, 176 fps at 512^2 for full, 256^2, 128^2, 64^2 receivers),
//!   both accumulations, with the vertex baseline in the same rounds,
//! * the accumulation passes alone at `k = 1` (`ProxyAccumulation::encode_coarse` on
//!   receivers rasterized once), raster against tiled,
//! * the number of proxies (crowds of mannequins, 10 to 2,000 proxies), both accumulations,
//! * PG07's crowd: 20 walking mannequins, both accumulations,
//! * the expansion factor `eta` and the display resolution (the default accumulation),
//!
//! and the vertex-based baseline (PG07 Fig. 6) on the same device: its time per frame, the
//! image-space method's with a 256^2 receiver buffer, and the speed ratio at equal quality
//! (the coarsest receiver buffer whose sampling error against full-resolution shading is at
//! most the vertex method's). The ratios of the project's speed targets close the report ([`report::Ratios`]).
//! Performance is measured, never asserted. Progress goes to stderr; `--json` prints one
//! JSON document on stdout.

pub mod args;
pub mod report;

pub use args::BenchArgs;

use anyhow::Context;
use glam::UVec2;
use proxygi_core::Choice as _;
use proxygi_core::{IndirectOperator, ShadeParams, ShadingTables};
use proxygi_passes::accumulate::{Accumulation, Sampling, Upsample};
use proxygi_passes::renderer::RenderSettings;
use proxygi_passes::vertex_baseline::VertexBaseline;
use proxygi_passes::view::FrameView;
use proxygi_passes::Gpu;
use proxygi_scene::layers::FrameLayers;
use proxygi_scene::receiver_mesh::{
    build_receiver_mesh, ReceiverMesh, ReceiverMeshSpec, DEFAULT_TARGET_VERTICES,
};
use proxygi_scene::Scene;

use crate::figures::frames::{
    time_interleaved, AccumulationSubject, FrameTiming, ImageSpaceSubject, ReceiverSnapshot, Repetitions,
    TimedSubject, VertexSubject,
};
use crate::figures::metrics::{covered, ErrorSums};
use crate::figures::scenes::{self, MANNEQUIN_PROXIES};
use report::{
    passes_map, print_table, AccumulationComparison, BenchReport, ChosenAccumulation, CrowdRun, Ratios, Run,
    SamplingError, Speedup, VertexComparison, DISPLAY_PASSES, RATIO_PROXIES, RATIO_SCALE,
};

/// Both accumulations, in the order the sweeps run them.
const METHODS: [Accumulation; 2] = [Accumulation::Raster, Accumulation::Tiled];

/// Walking mannequins of the crowd run (PG07: 20 characters at 85 fps).
const CROWD_MANNEQUINS: usize = 20;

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
        let labeled: Vec<_> = configs.iter().map(|&(scene, settings)| (sweep, scene, settings)).collect();
        self.labeled_sweep(&labeled, extra)
    }

    /// [`Self::sweep`] with each configuration's run recorded under its own sweep name, so
    /// that runs compared with each other (the `unshaded` floors and what they bound) share
    /// the same rounds.
    fn labeled_sweep<'s>(
        &mut self,
        configs: &[(&'static str, &'s Scene, RenderSettings)],
        extra: Option<&mut (dyn TimedSubject + '_)>,
    ) -> anyhow::Result<(Subjects<'s>, Option<FrameTiming>)> {
        let mut names: Vec<&str> = configs.iter().map(|c| c.0).collect();
        names.dedup();
        eprintln!(
            "timing {}: {} configurations, interleaved",
            names.join(" + "),
            configs.len() + usize::from(extra.is_some())
        );
        let mut subjects: Subjects<'s> = configs
            .iter()
            .map(|(_, scene, settings)| ImageSpaceSubject::new(self.gpu, scene, settings))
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
        for ((subject, &(sweep, scene, settings)), t) in subjects.iter().zip(configs).zip(&timings) {
            let samples_shaded = subject
                .renderer
                .samples_shaded(&self.gpu.device, &self.gpu.queue)
                .context("reading the samples shaded")?
                .total();
            let run = Run {
                sweep,
                scene: scene.name.clone(),
                width: settings.width,
                height: settings.height,
                receiver_scale: settings.receiver_scale,
                accumulation: settings.accumulation.name(),
                upsample: if settings.upsample == Upsample::Full { "full" } else { "bilateral" },
                sampling: settings.sampling.name(),
                interpolation: "bilateral",
                samples_shaded,
                error_vs_full: None,
                proxies: subject.pose.proxies.len(),
                eta_shadow: settings.params.eta_shadow,
                eta_indirect: settings.params.eta_indirect,
                rules: settings.params.rules.name(),
                normalization: settings.params.normalization.name(),
                passes_ms: passes_map(t),
                frame_ms_min: t.frame_ms_min,
                frame_ms_median: t.frame_ms_median,
                fps_median: 1000.0 / t.frame_ms_median,
                wall_ms_min: t.wall_ms_min,
                wall_ms_median: t.wall_ms_median,
            };
            eprintln!(
                "  {sweep:<18} {:>4}x{:<4} k={} {:<6} {:<8} {:>5} proxies eta={:>4}: GPU {:8.2} ms median, {:8.2} min ({:.1} fps), wall {:8.2} ms",
                run.width,
                run.height,
                run.receiver_scale,
                run.accumulation,
                run.sampling,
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

    /// The `sampling` sweep on `scene`: uniform sampling at each of `scales` (1 is full
    /// resolution), then the adaptive pyramid from each of them but 1, interleaved; each run's
    /// `error_vs_full` against the uniform frame at 1.
    fn sampling_sweep(
        &mut self,
        scene: &Scene,
        base: &RenderSettings,
        (w, h): (u32, u32),
        scales: &[u32],
    ) -> anyhow::Result<()> {
        let uniform =
            scales.iter().map(|&k| (scene, settings(base, w, h, k, base.params, base.accumulation)));
        let adaptive = scales.iter().filter(|&&k| k > 1).map(|&k| {
            let s = settings(base, w, h, k, base.params, base.accumulation);
            (scene, RenderSettings { sampling: Sampling::Adaptive, ..s })
        });
        let configs: Vec<_> = uniform.chain(adaptive).collect();
        let first = self.runs.len();
        let (mut subjects, _) = self.sweep("sampling", &configs, None)?;
        let layers: Vec<FrameLayers> = subjects
            .iter_mut()
            .map(|subject| subject.read_layers(self.gpu).context("reading a sampling frame"))
            .collect::<anyhow::Result<_>>()?;
        let full = &layers[0];
        eprintln!("  sampling on {}: samples shaded, wall, error against k = 1", scene.name);
        for (run, frame) in self.runs[first..].iter_mut().zip(&layers) {
            let error = sampling_error(frame, full);
            run.error_vs_full = Some(error);
            eprintln!(
                "    {:<8} k={:<2} {:>9} samples {:9.2} ms wall  {:7.4}%",
                run.sampling,
                run.receiver_scale,
                run.samples_shaded,
                run.wall_ms_median,
                100.0 * error
            );
        }
        Ok(())
    }

    /// The run of `sweep` at `k` with `method`.
    fn find(&self, sweep: &str, k: u32, method: Accumulation) -> anyhow::Result<&Run> {
        let name = method.name();
        self.runs
            .iter()
            .find(|r| r.sweep == sweep && r.receiver_scale == k && r.accumulation == name)
            .with_context(|| format!("no {sweep} run at k = {k} with {name} accumulation"))
    }
}

/// Settings of one benchmark frame: `k = 1` shades every pixel, larger `k` upsample a uniform
/// receiver buffer bilaterally (PG07's sampling; the `sampling` sweep sets the pyramid).
fn settings(
    base: &RenderSettings,
    width: u32,
    height: u32,
    k: u32,
    params: ShadeParams,
    accumulation: Accumulation,
) -> RenderSettings {
    RenderSettings {
        width,
        height,
        receiver_scale: k,
        upsample: if k == 1 { Upsample::Full } else { Upsample::Bilateral },
        params,
        accumulation,
        sampling: Sampling::Uniform,
        ..*base
    }
}

/// `settings` of every `(k, accumulation)` pair, `k` major.
fn both_methods<'s>(
    base: &RenderSettings,
    scene: &'s Scene,
    (w, h): (u32, u32),
    scales: &[u32],
) -> Vec<(&'s Scene, RenderSettings)> {
    scales.iter().flat_map(|&k| METHODS.map(|m| (scene, settings(base, w, h, k, base.params, m)))).collect()
}

/// `settings` with PG07's shading (`ShadeParams::paper`), then with the bench's own, per
/// accumulation, at `k` (`Ratios::of` reads them in this order).
fn paper_versus_defaults<'s>(
    base: &RenderSettings,
    scene: &'s Scene,
    (w, h): (u32, u32),
    k: u32,
) -> Vec<(&'s Scene, RenderSettings)> {
    METHODS
        .iter()
        .flat_map(|&m| [ShadeParams::paper(), base.params].map(|p| (scene, settings(base, w, h, k, p, m))))
        .collect()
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

/// Times the accumulation passes alone, raster and tiled in turn, on `scene`'s receivers at
/// `k = 1` rasterized once.
fn compare_accumulations(
    gpu: &Gpu,
    base: &RenderSettings,
    scene: &Scene,
    (w, h): (u32, u32),
    tables: &ShadingTables,
    reps: Repetitions,
) -> anyhow::Result<AccumulationComparison> {
    eprintln!("timing the accumulation passes alone: {w}x{h}, k = 1, raster and tiled interleaved");
    let snapshot =
        ReceiverSnapshot::new(gpu, scene, &settings(base, w, h, 1, base.params, base.accumulation))
            .context("rasterizing the receivers of the accumulation comparison")?;
    let mut raster = AccumulationSubject::new(gpu, &snapshot, tables, Accumulation::Raster);
    let mut tiled = AccumulationSubject::new(gpu, &snapshot, tables, Accumulation::Tiled);
    let timings = time_interleaved(gpu, &mut [&mut raster, &mut tiled], reps)?;
    let [raster, tiled] = timings.as_slice() else {
        anyhow::bail!("expected two accumulation timings, got {}", timings.len());
    };
    let comparison = AccumulationComparison::new((w, h), snapshot.proxies(), raster, tiled);
    eprintln!(
        "  accumulation       {w:>4}x{h:<4} k=1 {:>5} proxies: raster wall {:8.2} ms, tiled wall {:8.2} ms ({:.2}x)",
        comparison.proxies, comparison.raster_ms_median, comparison.tiled_ms_median, comparison.speedup
    );
    Ok(comparison)
}

/// Runs every sweep.
///
/// # Errors
/// Device creation, scene loading or any frame fails.
pub fn measure(scene: &Scene, args: &BenchArgs) -> anyhow::Result<BenchReport> {
    let base = args.shading.single(&RenderSettings::default())?;
    let base = &base;
    let gpu = Gpu::new_headless().context("creating the GPU device")?;
    let adapter = proxygi_passes::gpu::describe(&gpu.info);
    let adapter_type = format!("{:?}", gpu.info.device_type);
    eprintln!("proxygi bench on {adapter} ({adapter_type}), host {}", proxygi_passes::host::Host::current());
    // The accumulation the renderer's front ends choose on this device (a fresh trial:
    // the bench checks it against its own longer runs, `chosen_accumulation`).
    let key = proxygi_passes::accumulation_trial::adapter_key(&gpu.info);
    let accumulation_trial = proxygi_passes::accumulation_trial::run_trial(&gpu.device, &gpu.queue, &key)
        .context("the accumulation trial")?;
    eprintln!("accumulation trial: {}", accumulation_trial.reason());
    let reps = if args.quick {
        Repetitions { warmup: args.warmup.unwrap_or(1), timed: args.reps.unwrap_or(2) }
    } else {
        Repetitions { warmup: args.warmup.unwrap_or(3), timed: args.reps.unwrap_or(10) }
    };
    let (w, h) = display_size(args);
    let defaults = base.params;
    let default_method = base.accumulation;
    let mut bench = Bench { gpu: &gpu, reps, runs: Vec::new() };
    let (device, queue) = (&gpu.device, &gpu.queue);

    // Receiver ratio with both accumulations, the vertex baseline timed in the same rounds;
    // the default accumulation's last frames are kept for the equal-quality comparison.
    let pose = scene.pose_at(scene.time);
    let target = if args.quick { 16_000 } else { DEFAULT_TARGET_VERTICES };
    let spec = ReceiverMeshSpec { target_vertices: target, ..ReceiverMeshSpec::default() };
    eprintln!("building the vertex baseline's receiver mesh ({target} vertices)");
    let mesh = build_receiver_mesh(scene, &pose, &spec).context("building the receiver mesh")?;
    let tables = proxygi_tables::generate(&proxygi_tables::TableSpec::default());
    let lighting = scene.lighting(&defaults);
    let size = UVec2::new(w, h);
    let view = FrameView::new(&scene.camera, size).context("the scene camera")?;
    let baseline = VertexBaseline::new(device, queue, &mesh, &tables, &defaults, &lighting, size)
        .context("creating the vertex baseline")?;
    let mut vertex = VertexSubject { baseline, pose, view };
    let scales = [1, 2, 4, 8];
    // With them, the same frame without the technique (shadows and indirect light off, every
    // pass still run): what the display-resolution passes cost alone, which bounds the
    // speed-up over the vertex baseline.
    let unshaded = ShadeParams { shadows: false, indirect: IndirectOperator::Off, ..defaults };
    let mut configs: Vec<_> = both_methods(base, scene, (w, h), &scales)
        .into_iter()
        .map(|(sc, s)| ("receiver_scale", sc, s))
        .collect();
    configs.push(("unshaded", scene, settings(base, w, h, RATIO_SCALE, unshaded, default_method)));
    let (mut subjects, vertex_time) = bench.labeled_sweep(&configs, Some(&mut vertex))?;
    let frames: Vec<(u32, FrameLayers)> = subjects
        .iter_mut()
        .zip(&configs)
        .filter(|(_, (sweep, _, s))| *sweep == "receiver_scale" && s.accumulation == default_method)
        .map(|(subject, (_, _, s))| {
            subject.read_layers(&gpu).map(|l| (s.receiver_scale, l)).context("reading a benchmark frame")
        })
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
        bench.sweep("receiver_scale_512", &both_methods(base, scene, (512, 512), &scales), None)?;
    }
    let accumulation_comparison = compare_accumulations(&gpu, base, scene, (w, h), &tables, reps)?;

    let k = paper_scale(w);
    let etas: &[f32] = if args.quick { &[5.0, 15.0] } else { &[5.0, 10.0, 15.0, 20.0] };
    let configs: Vec<_> = etas
        .iter()
        .map(|&eta| {
            let params = ShadeParams { eta_shadow: eta, eta_indirect: eta * 2.0 / 3.0, ..defaults };
            (scene, settings(base, w, h, k, params, default_method))
        })
        .collect();
    bench.sweep("eta", &configs, None)?;
    let sizes: &[u32] = if args.quick { &[64, 128] } else { &[256, 512, 1024, 2048] };
    let configs: Vec<_> =
        sizes.iter().map(|&s| (scene, settings(base, s, s, RATIO_SCALE, defaults, default_method))).collect();
    bench.sweep("resolution", &configs, None)?;

    let (few, many) = RATIO_PROXIES;
    let counts: &[usize] = if args.quick { &[few, many] } else { &[few, 50, 200, 500, 1000, many] };
    let crowds: Vec<Scene> = counts.iter().map(|&n| scenes::crowd(n)).collect::<anyhow::Result<_>>()?;
    let mut configs: Vec<_> = crowds
        .iter()
        .flat_map(|c| both_methods(base, c, (w, h), &[RATIO_SCALE]))
        .map(|(sc, s)| ("proxies", sc, s))
        .collect();
    // The fewest and most proxies unshaded, in the same rounds: what the crowds' geometry costs
    // alone, which bounds their time ratio.
    for crowd in [&crowds[0], &crowds[crowds.len() - 1]] {
        configs.push(("unshaded", crowd, settings(base, w, h, RATIO_SCALE, unshaded, default_method)));
    }
    bench.labeled_sweep(&configs, None)?;

    let crowd_scene = scenes::crowd(CROWD_MANNEQUINS * MANNEQUIN_PROXIES)?;
    bench.sweep("crowd", &both_methods(base, &crowd_scene, (w, h), &[k]), None)?;
    let (raster, tiled) =
        (bench.find("crowd", k, Accumulation::Raster)?, bench.find("crowd", k, Accumulation::Tiled)?);
    let crowd = CrowdRun {
        mannequins: CROWD_MANNEQUINS,
        proxies: raster.proxies,
        width: w,
        height: h,
        receiver_scale: k,
        raster_ms_median: raster.wall_ms_median,
        tiled_ms_median: tiled.wall_ms_median,
        raster_fps: 1000.0 / raster.wall_ms_median,
        tiled_fps: 1000.0 / tiled.wall_ms_median,
    };

    // PG07's shading against the project's defaults (receiver-aware rules, projected
    // normalization, wider spheres of influence), interleaved, on the scene and the crowd.
    bench.sweep("settings", &paper_versus_defaults(base, scene, (w, h), k), None)?;
    bench.sweep("settings_crowd", &paper_versus_defaults(base, &crowd_scene, (w, h), k), None)?;

    // Uniform sampling against the adaptive pyramid (docs/method.md 8.1) on the scene and the
    // crowd: samples shaded, wall time and the error against the frame at k = 1.
    for sampled in [scene, &crowd_scene] {
        bench.sampling_sweep(
            sampled,
            base,
            (w, h),
            if args.quick { &[1, 4, 8] } else { &[1, 2, 4, 8, 16] },
        )?;
    }

    let vertex_baseline =
        vertex_comparison(&mesh, (w, h), &vertex_time, &vertex_layers, &frames, &bench.runs)?;
    let receiver_scale_speedups = speedups(&bench.runs);
    let ratios = Ratios::of(&bench.runs, &scene.name, &vertex_baseline, &accumulation_comparison)?;
    let chosen_accumulation = ChosenAccumulation::of(accumulation_trial, &ratios_runs(&bench.runs));
    Ok(BenchReport {
        adapter,
        host: proxygi_passes::host::Host::current(),
        adapter_type,
        scene: scene.name.clone(),
        warmup: reps.warmup,
        repetitions: reps.timed,
        runs: bench.runs,
        receiver_scale_speedups,
        vertex_baseline,
        accumulation_comparison,
        crowd,
        chosen_accumulation,
        ratios,
    })
}

/// The `receiver_scale` runs at the ratios' scale, raster's and tiled's wall medians.
fn ratios_runs(runs: &[Run]) -> [Option<f64>; 2] {
    ["raster", "tiled"].map(|method| {
        runs.iter()
            .find(|r| {
                r.sweep == "receiver_scale" && r.receiver_scale == RATIO_SCALE && r.accumulation == method
            })
            .map(|r| r.wall_ms_median)
    })
}

/// Each receiver-scale run's speed-up over `k = 1` at its display size with its accumulation.
fn speedups(runs: &[Run]) -> Vec<Speedup> {
    let full = |r: &Run| {
        runs.iter().find(|f| {
            f.sweep == r.sweep
                && f.width == r.width
                && f.accumulation == r.accumulation
                && f.receiver_scale == 1
        })
    };
    runs.iter()
        .filter(|r| r.sweep.starts_with("receiver_scale"))
        .filter_map(|r| {
            full(r).map(|f| {
                let display_passes_ms: f64 = if r.receiver_scale == 1 {
                    0.0
                } else {
                    DISPLAY_PASSES.iter().filter_map(|p| r.passes_ms.get(*p)?.as_f64()).sum()
                };
                Speedup {
                    width: r.width,
                    receiver_scale: r.receiver_scale,
                    accumulation: r.accumulation,
                    speedup_vs_full: f.frame_ms_median / r.frame_ms_median,
                    speedup_vs_full_wall: f.wall_ms_median / r.wall_ms_median,
                    display_passes_ms,
                    speedup_bound: (r.receiver_scale > 1).then(|| f.frame_ms_median / display_passes_ms),
                }
            })
        })
        .collect()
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
    let method = Accumulation::default().name();
    let run_at = |k: u32| {
        runs.iter().find(|r| r.sweep == "receiver_scale" && r.receiver_scale == k && r.accumulation == method)
    };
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
        image_space_accumulation: method,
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

/// Measures `scene` and prints the table (or the JSON document) on stdout.
///
/// # Errors
/// Bad arguments, and the errors of [`measure`].
pub fn run(scene: &Scene, args: &BenchArgs) -> anyhow::Result<()> {
    validate(args)?;
    let report = measure(scene, args)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report).context("serializing the benchmark")?);
    } else {
        print_table(&report);
    }
    Ok(())
}
