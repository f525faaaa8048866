//! The benchmark's document (`proxygi bench --json`), the ratios it derives from its runs,
//! and the table for people.

use anyhow::Context;
use proxygi_core::Choice as _;
use proxygi_passes::accumulate::Accumulation;
use proxygi_passes::accumulation_trial::AccumulationTrial;
use proxygi_passes::pass_labels;
use serde::Serialize;

use crate::figures::frames::FrameTiming;

/// The receiver scale of the speed ratios (PG07's 5.2x at `k = 4`).
pub const RATIO_SCALE: u32 = 4;
/// The proxy counts of the proxy-count ratio.
pub const RATIO_PROXIES: (usize, usize) = (10, 2000);

/// Median GPU milliseconds per pass as a JSON object, in pass order.
#[must_use]
pub fn passes_map(t: &FrameTiming) -> serde_json::Map<String, serde_json::Value> {
    t.passes_ms.iter().map(|(n, ms)| (n.clone(), serde_json::json!(ms))).collect()
}

/// One timed configuration.
#[derive(Clone, Debug, Serialize)]
pub struct Run {
    /// Which sweep it belongs to: `receiver_scale`, `receiver_scale_512`, `proxies`, `crowd`,
    /// `eta`, `resolution`, `settings` and `settings_crowd` (PG07's shading against the
    /// defaults), `sampling` (uniform against the adaptive pyramid, docs/method.md 8.1).
    pub sweep: &'static str,
    pub scene: String,
    pub width: u32,
    pub height: u32,
    pub receiver_scale: u32,
    /// `raster` (PG07's bounding-mesh splatting) or `tiled` (tiled compute).
    pub accumulation: &'static str,
    /// `full` (shading every display pixel) or `bilateral`.
    pub upsample: &'static str,
    /// `uniform` (the receiver buffer at 1/k) or `adaptive` (the pyramid from 1/k down).
    pub sampling: &'static str,
    /// How samples are interpolated to the display: `bilateral` (PG07 eq. 11).
    pub interpolation: &'static str,
    /// The receiver samples one frame shaded, over every level: a count no device makes noisy.
    pub samples_shaded: u64,
    /// Relative RMSE of the frame's irradiance against the same frame at `k = 1` (the
    /// `sampling` sweep only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error_vs_full: Option<f64>,
    pub proxies: usize,
    pub eta_shadow: f32,
    pub eta_indirect: f32,
    /// The replacement rules and the indirect light's overlap normalization (serde names):
    /// `paper` / `solid_angle` are PG07's.
    pub rules: &'static str,
    pub normalization: &'static str,
    /// Median milliseconds per pass (GPU timestamps; lavapipe's miss compute passes that
    /// write storage buffers, so compare wall times there).
    pub passes_ms: serde_json::Map<String, serde_json::Value>,
    pub frame_ms_min: f64,
    pub frame_ms_median: f64,
    /// `1000 / frame_ms_median`.
    pub fps_median: f64,
    /// Wall time per frame: encode, submit, wait for the GPU (see `figures::frames`).
    pub wall_ms_min: f64,
    pub wall_ms_median: f64,
}

/// Receiver scale against its speed-up over `k = 1` with the same accumulation.
#[derive(Clone, Debug, Serialize)]
pub struct Speedup {
    pub width: u32,
    pub receiver_scale: u32,
    pub accumulation: &'static str,
    pub speedup_vs_full: f64,
    /// The same by wall time.
    pub speedup_vs_full_wall: f64,
    /// GPU ms of the passes that run at display resolution whatever `k` is
    /// ([`DISPLAY_PASSES`]; 0 at `k = 1`, which has no upsampling).
    pub display_passes_ms: f64,
    /// `k = 1`'s frame over `display_passes_ms`: the speed-up that no receiver scale can
    /// exceed while the display-resolution passes cost this much (none at `k = 1`).
    pub speedup_bound: Option<f64>,
}

/// The passes whose cost does not shrink with the receiver scale: receiver setup at display
/// resolution, the resolve (upsampling and composite in one pass, its weights on captured
/// frames) and its reshade fallback.
pub const DISPLAY_PASSES: [&str; 4] = [
    pass_labels::RECEIVERS_DISPLAY,
    pass_labels::RESOLVE,
    pass_labels::RESOLVE_WEIGHTS,
    pass_labels::RESHADE,
];

/// The sampling error of one receiver scale against full-resolution shading.
#[derive(Clone, Debug, Serialize)]
pub struct SamplingError {
    pub receiver_scale: u32,
    /// Relative RMSE of the irradiance over the pixels both cover.
    pub rel_rmse_vs_full: f64,
}

/// The vertex baseline against the image-space method (the default accumulation).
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
    pub image_space_accumulation: &'static str,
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

/// The accumulation passes alone (`ProxyAccumulation::encode_coarse` on the default scene's
/// receivers, rasterized once), raster and tiled interleaved in one run.
#[derive(Clone, Debug, Serialize)]
pub struct AccumulationComparison {
    pub width: u32,
    pub height: u32,
    pub receiver_scale: u32,
    pub proxies: usize,
    /// Median wall milliseconds per accumulation (encode, submit, wait).
    pub raster_ms_median: f64,
    pub tiled_ms_median: f64,
    /// `raster_ms_median / tiled_ms_median`.
    pub speedup: f64,
    /// Median GPU milliseconds per pass, where the device's timestamps see them.
    pub raster_passes_ms: serde_json::Map<String, serde_json::Value>,
    pub tiled_passes_ms: serde_json::Map<String, serde_json::Value>,
}

impl AccumulationComparison {
    /// From the two timings of `(width, height)` at `k = 1` with `proxies` proxies.
    #[must_use]
    pub fn new(
        (width, height): (u32, u32),
        proxies: usize,
        raster: &FrameTiming,
        tiled: &FrameTiming,
    ) -> Self {
        Self {
            width,
            height,
            receiver_scale: 1,
            proxies,
            raster_ms_median: raster.wall_ms_median,
            tiled_ms_median: tiled.wall_ms_median,
            speedup: raster.wall_ms_median / tiled.wall_ms_median,
            raster_passes_ms: passes_map(raster),
            tiled_passes_ms: passes_map(tiled),
        }
    }
}

/// PG07's crowd (20 characters at 85 fps): walking mannequins, whole frames.
#[derive(Clone, Debug, Serialize)]
pub struct CrowdRun {
    pub mannequins: usize,
    pub proxies: usize,
    pub width: u32,
    pub height: u32,
    pub receiver_scale: u32,
    /// Median wall milliseconds per frame.
    pub raster_ms_median: f64,
    pub tiled_ms_median: f64,
    /// `1000 / *_ms_median`.
    pub raster_fps: f64,
    pub tiled_fps: f64,
}

/// The project's speed ratios from this one run, all by wall time. "Speed-up" is the slower
/// configuration's time over the faster's (higher is better); `proxies_*_time_ratio` is a
/// time over a time (lower is better).
#[derive(Clone, Debug, Serialize)]
pub struct Ratios {
    /// The renderer's default accumulation (`RenderSettings::default`).
    pub default_accumulation: &'static str,
    /// `k = 1` over `k = 4` with raster splatting (PG07: 5.2x).
    pub k4_speedup_over_k1_raster: f64,
    /// The same with tiled accumulation.
    pub k4_speedup_over_k1_tiled: f64,
    /// The same with the default accumulation.
    pub k4_speedup_over_k1_default: f64,
    /// The vertex baseline over image space at `k = 4`, default accumulation (PG07: about 2x).
    pub image_space_k4_speedup_over_vertex: f64,
    /// Raster over tiled, the accumulation passes alone (`accumulation_comparison.speedup`).
    pub tiled_speedup_over_raster_accumulation: f64,
    /// 2,000 proxies over 10 at `k = 4` (the `proxies` sweep), per accumulation.
    pub proxies_2000_over_10_time_ratio_k4_raster: f64,
    pub proxies_2000_over_10_time_ratio_k4_tiled: f64,
    pub proxies_2000_over_10_time_ratio_k4_default: f64,
    /// The same frames with shadows and indirect light off (the `unshaded` sweep, default
    /// accumulation): the part of the time ratio the crowds' geometry sets.
    pub proxies_2000_over_10_time_ratio_k4_unshaded: f64,
    /// The technique's own milliseconds per frame (shaded minus unshaded wall time, default
    /// accumulation) with 10 and 2,000 proxies.
    pub proxies_10_shading_ms_k4_default: f64,
    pub proxies_2000_shading_ms_k4_default: f64,
    /// The vertex baseline over image space at `k = 4` with shading off: the largest speed-up
    /// over the vertex baseline that any accumulation cost could give on this device.
    pub image_space_k4_unshaded_speedup_over_vertex: f64,
    /// The bench's shading (`ShadeParams::default` unless its flags set another) over PG07's
    /// (`ShadeParams::paper`), wall time at `k = 4` (the `settings` sweep), per accumulation,
    /// on the scene and on the 20-mannequin crowd.
    pub defaults_over_paper_time_ratio_raster: f64,
    pub defaults_over_paper_time_ratio_tiled: f64,
    pub defaults_over_paper_time_ratio_crowd_raster: f64,
    pub defaults_over_paper_time_ratio_crowd_tiled: f64,
}

impl Ratios {
    /// From the runs of one benchmark.
    ///
    /// # Errors
    /// A run the ratios need is missing (a bug of the sweeps).
    pub fn of(
        runs: &[Run],
        scene: &str,
        vertex: &VertexComparison,
        accumulation: &AccumulationComparison,
    ) -> anyhow::Result<Self> {
        let find = |sweep: &str, k: u32, method: &str, proxies: Option<usize>| {
            runs.iter()
                .find(|r| {
                    r.sweep == sweep
                        && r.receiver_scale == k
                        && r.accumulation == method
                        && proxies.is_none_or(|p| r.proxies == p)
                })
                .map(|r| r.wall_ms_median)
                .with_context(|| format!("no {sweep} run at k = {k} with {method} accumulation"))
        };
        let default = Accumulation::default().name();
        let k4_speedup = |method: &str| -> anyhow::Result<f64> {
            Ok(find("receiver_scale", 1, method, None)? / find("receiver_scale", RATIO_SCALE, method, None)?)
        };
        let (few, many) = RATIO_PROXIES;
        let proxies_ratio = |method: &str| -> anyhow::Result<f64> {
            Ok(find("proxies", RATIO_SCALE, method, Some(many))?
                / find("proxies", RATIO_SCALE, method, Some(few))?)
        };
        let shading_ms = |proxies: usize| -> anyhow::Result<f64> {
            Ok(find("proxies", RATIO_SCALE, default, Some(proxies))?
                - find("unshaded", RATIO_SCALE, default, Some(proxies))?)
        };
        // The settings sweeps run PG07's settings, then the bench's own (`paper_versus_defaults`).
        let settings_ratio = |sweep: &str, method: &str| -> anyhow::Result<f64> {
            let times: Vec<f64> = runs
                .iter()
                .filter(|r| r.sweep == sweep && r.accumulation == method)
                .map(|r| r.wall_ms_median)
                .collect();
            let [paper, defaults] = times[..] else {
                anyhow::bail!("{sweep} has {} runs with {method} accumulation, not two", times.len());
            };
            Ok(defaults / paper)
        };
        Ok(Self {
            default_accumulation: default,
            k4_speedup_over_k1_raster: k4_speedup("raster")?,
            k4_speedup_over_k1_tiled: k4_speedup("tiled")?,
            k4_speedup_over_k1_default: k4_speedup(default)?,
            image_space_k4_speedup_over_vertex: vertex.wall_ms_median
                / find("receiver_scale", RATIO_SCALE, default, None)?,
            tiled_speedup_over_raster_accumulation: accumulation.speedup,
            proxies_2000_over_10_time_ratio_k4_raster: proxies_ratio("raster")?,
            proxies_2000_over_10_time_ratio_k4_tiled: proxies_ratio("tiled")?,
            proxies_2000_over_10_time_ratio_k4_default: proxies_ratio(default)?,
            proxies_2000_over_10_time_ratio_k4_unshaded: find("unshaded", RATIO_SCALE, default, Some(many))?
                / find("unshaded", RATIO_SCALE, default, Some(few))?,
            proxies_10_shading_ms_k4_default: shading_ms(few)?,
            proxies_2000_shading_ms_k4_default: shading_ms(many)?,
            image_space_k4_unshaded_speedup_over_vertex: vertex.wall_ms_median
                / runs
                    .iter()
                    .find(|r| r.sweep == "unshaded" && r.scene == scene)
                    .map(|r| r.wall_ms_median)
                    .context("no unshaded run of the benchmark's scene")?,
            defaults_over_paper_time_ratio_raster: settings_ratio("settings", "raster")?,
            defaults_over_paper_time_ratio_tiled: settings_ratio("settings", "tiled")?,
            defaults_over_paper_time_ratio_crowd_raster: settings_ratio("settings_crowd", "raster")?,
            defaults_over_paper_time_ratio_crowd_tiled: settings_ratio("settings_crowd", "tiled")?,
        })
    }
}

/// The accumulation the trial chose for this device (`proxygi_passes::accumulation_trial`),
/// and the same choice judged by this bench's own, longer runs.
#[derive(Clone, Debug, Serialize)]
pub struct ChosenAccumulation {
    /// What the trial measured and chose, and why.
    pub trial: AccumulationTrial,
    /// [`AccumulationTrial::reason`].
    pub reason: String,
    /// The bench's `receiver_scale` run at `k = 4` (the bench's size): the chosen
    /// accumulation's wall median over the other's (at most 1.05 is the target).
    pub chosen_over_other_k4: Option<f64>,
}

impl ChosenAccumulation {
    /// From the trial and the bench's `[raster, tiled]` wall medians at `k = 4`.
    #[must_use]
    pub fn of(trial: AccumulationTrial, [raster, tiled]: &[Option<f64>; 2]) -> Self {
        let chosen_over_other_k4 = raster.zip(*tiled).map(|(raster, tiled)| match trial.chosen {
            Accumulation::Raster => raster / tiled,
            Accumulation::Tiled => tiled / raster,
        });
        Self { reason: trial.reason(), trial, chosen_over_other_k4 }
    }
}

/// The whole benchmark.
#[derive(Clone, Debug, Serialize)]
pub struct BenchReport {
    pub adapter: String,
    /// The machine: on a CPU adapter its CPU sets the timings (`proxygi_passes::host`).
    pub host: proxygi_passes::host::Host,
    /// wgpu's device type: `DiscreteGpu`, `IntegratedGpu`, `VirtualGpu`, `Cpu` or `Other`.
    pub adapter_type: String,
    pub scene: String,
    pub warmup: u32,
    pub repetitions: u32,
    pub runs: Vec<Run>,
    pub receiver_scale_speedups: Vec<Speedup>,
    pub vertex_baseline: VertexComparison,
    pub accumulation_comparison: AccumulationComparison,
    pub crowd: CrowdRun,
    pub chosen_accumulation: ChosenAccumulation,
    pub ratios: Ratios,
}

/// The table for people.
pub fn print_table(report: &BenchReport) {
    println!(
        "proxygi bench: {} ({}, {}; host {}), {} warm-up + {} timed frames per run",
        report.scene, report.adapter, report.adapter_type, report.host, report.warmup, report.repetitions
    );
    println!(
        "{:<18} {:>9} {:>3} {:>6} {:>7} {:>5} {:>10} {:>10} {:>8} {:>10}  passes (median GPU ms)",
        "sweep", "size", "k", "accum", "proxies", "eta", "GPU med ms", "GPU min ms", "GPU fps", "wall ms"
    );
    for r in &report.runs {
        let passes: Vec<String> =
            r.passes_ms.iter().map(|(n, v)| format!("{n} {:.2}", v.as_f64().unwrap_or(f64::NAN))).collect();
        println!(
            "{:<18} {:>9} {:>3} {:>6} {:>7} {:>5} {:>10.2} {:>10.2} {:>8.1} {:>10.2}  {}",
            r.sweep,
            format!("{}x{}", r.width, r.height),
            r.receiver_scale,
            r.accumulation,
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
            "  {}^2, {}, k = {}: {:.2}x (GPU), {:.2}x (wall); display-resolution passes {:.1} ms, so at most {:.2}x at any k",
            s.width,
            s.accumulation,
            s.receiver_scale,
            s.speedup_vs_full,
            s.speedup_vs_full_wall,
            s.display_passes_ms,
            s.speedup_bound.unwrap_or(f64::NAN)
        );
    }
    let v = &report.vertex_baseline;
    println!(
        "\nvertex baseline: {} vertices, GPU {:.2} ms / wall {:.2} ms median; image space (k = {}, {}) GPU {:.2} ms / wall {:.2} ms: \
         {:.2}x (GPU) / {:.2}x (wall) faster (PG07: about 2x)",
        v.vertices,
        v.frame_ms_median,
        v.wall_ms_median,
        v.image_space_receiver_scale,
        v.image_space_accumulation,
        v.image_space_frame_ms_median,
        v.image_space_wall_ms_median,
        v.speedup,
        v.speedup_wall
    );
    println!(
        "equal quality (sampling error vs full resolution, vertex {:.4}): k = {}, {:.2}x (GPU) / {:.2}x (wall) faster",
        v.rel_rmse_vs_full, v.equal_quality_receiver_scale, v.equal_quality_speedup, v.equal_quality_speedup_wall
    );
    let a = &report.accumulation_comparison;
    println!(
        "\naccumulation passes alone ({}x{}, k = {}, {} proxies, wall): raster {:.2} ms, tiled {:.2} ms: tiled {:.2}x faster",
        a.width, a.height, a.receiver_scale, a.proxies, a.raster_ms_median, a.tiled_ms_median, a.speedup
    );
    let c = &report.crowd;
    println!(
        "crowd of {} mannequins ({} proxies, {}x{}, k = {}, wall): raster {:.2} ms ({:.1} fps), tiled {:.2} ms ({:.1} fps) (PG07: 20 characters at 85 fps)",
        c.mannequins,
        c.proxies,
        c.width,
        c.height,
        c.receiver_scale,
        c.raster_ms_median,
        c.raster_fps,
        c.tiled_ms_median,
        c.tiled_fps
    );
    let chosen = &report.chosen_accumulation;
    println!("\naccumulation chosen for this device by the trial: {}", chosen.reason);
    if let Some(ratio) = chosen.chosen_over_other_k4 {
        println!("  the same against this bench's k = {RATIO_SCALE} runs: {ratio:.2}x the other's time (target <= 1.05x)");
    }
    let q = &report.ratios;
    let (few, many) = RATIO_PROXIES;
    println!(
        "\nratios of issues 10 and 11, wall time, this run (default accumulation: {}):",
        q.default_accumulation
    );
    let rows = [
        (
            format!("k = {RATIO_SCALE} over k = 1, raster"),
            q.k4_speedup_over_k1_raster,
            "speed-up, target >= 5.2x (PG07)",
        ),
        (format!("k = {RATIO_SCALE} over k = 1, tiled"), q.k4_speedup_over_k1_tiled, "speed-up"),
        (format!("k = {RATIO_SCALE} over k = 1, default"), q.k4_speedup_over_k1_default, "speed-up"),
        (
            format!("image space (k = {RATIO_SCALE}) over vertex"),
            q.image_space_k4_speedup_over_vertex,
            "speed-up, target >= 2x",
        ),
        (
            "tiled over raster, accumulation".to_owned(),
            q.tiled_speedup_over_raster_accumulation,
            "speed-up, target >= 2x",
        ),
        (
            format!("image space (k = {RATIO_SCALE}, shading off) over vertex"),
            q.image_space_k4_unshaded_speedup_over_vertex,
            "speed-up bound: the display passes alone",
        ),
        (
            format!("{many} over {few} proxies, raster"),
            q.proxies_2000_over_10_time_ratio_k4_raster,
            "time ratio",
        ),
        (
            format!("{many} over {few} proxies, tiled"),
            q.proxies_2000_over_10_time_ratio_k4_tiled,
            "time ratio",
        ),
        (
            format!("{many} over {few} proxies, default"),
            q.proxies_2000_over_10_time_ratio_k4_default,
            "time ratio, target <= 2x",
        ),
        (
            format!("{many} over {few} proxies, shading off"),
            q.proxies_2000_over_10_time_ratio_k4_unshaded,
            "time ratio of the scenes' geometry alone",
        ),
        (
            "defaults over PG07's shading, raster".to_owned(),
            q.defaults_over_paper_time_ratio_raster,
            "time ratio, target <= 1.2x (issue 20)",
        ),
        (
            "defaults over PG07's shading, tiled".to_owned(),
            q.defaults_over_paper_time_ratio_tiled,
            "time ratio, target <= 1.2x (issue 20)",
        ),
        (
            "the same on the crowd, raster".to_owned(),
            q.defaults_over_paper_time_ratio_crowd_raster,
            "time ratio, target <= 1.2x (issue 20)",
        ),
        (
            "the same on the crowd, tiled".to_owned(),
            q.defaults_over_paper_time_ratio_crowd_tiled,
            "time ratio, target <= 1.2x (issue 20)",
        ),
    ];
    for (name, value, note) in rows {
        println!("  {name:<38} {value:7.2}x  ({note})");
    }
    println!(
        "  the technique's own time (shaded minus unshaded wall, k = {RATIO_SCALE}, default): {:.1} ms with {few} proxies, {:.1} ms with {many}",
        q.proxies_10_shading_ms_k4_default, q.proxies_2000_shading_ms_k4_default
    );
}
