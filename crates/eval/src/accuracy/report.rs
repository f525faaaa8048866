//! The report of `proxygi accuracy`: per scene and per compared setting, and a summary (mean
//! and max over the scenes) per rule set, indirect operator and receiver scale; printed as a
//! table (relative errors in per cent) or as one JSON document (fractions).

use proxygi_core::Choice as _;
use serde::Serialize;

use super::errors::{Error, PerRegion, RegionErrors};
use super::gpu_frames::Variant;

/// One compared setting on one scene.
#[derive(Clone, Debug, Serialize)]
pub struct Run {
    #[serde(flatten)]
    pub variant: Variant,
    /// GPU total irradiance (direct + indirect) against the all-bounce truth's.
    pub total: RegionErrors,
    /// The same on the objects' lower halves (`errors::LOWER_NORMAL_Y`).
    pub total_lower: Error,
    /// GPU indirect irradiance against the all-bounce truth's (everything reflected at
    /// least once).
    pub indirect_truth: RegionErrors,
    /// GPU direct irradiance against the reference.
    pub direct: RegionErrors,
    /// `direct` relative RMSE minus the order-4 ideal's.
    pub direct_excess: PerRegion,
    /// GPU indirect irradiance against the reference of the variant's bounce model.
    pub indirect: RegionErrors,
    /// An unshadowed variant's indirect irradiance against the shadowed reference (how far
    /// PG07's model is from the shadowed bounce), when one was computed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub indirect_against_shadowed: Option<RegionErrors>,
}

/// One scene.
#[derive(Clone, Debug, Serialize)]
pub struct SceneReport {
    pub name: String,
    /// Sphere kinds in the scene's order (empty for mannequin scenes).
    pub kinds: Vec<proxygi_scene::random_scenes::SphereKind>,
    pub proxies: usize,
    /// Pixels compared per region.
    pub pixels: PixelCounts,
    /// Relative RMSE of the all-bounce truth's total irradiance (the mean of two seeds) from
    /// its own noise.
    pub truth_noise: PerRegion,
    /// Relative RMSE of the reference (the mean of two seeds) from its own noise:
    /// `RMSE(ref1 - ref2) / 2` over the mean's RMS.
    pub reference_noise_direct: PerRegion,
    /// The indirect term's, of the first compared bounce model's reference.
    pub reference_noise_indirect: PerRegion,
    /// The shadowed bounce's reference's, when compared.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reference_noise_indirect_shadowed: Option<PerRegion>,
    /// The direct term of `shade_point_exact` (CPU) at full resolution against the reference,
    /// on the ground: order-4 products of the exact per-proxy visibility vectors in place of
    /// SHEXP's log accumulation and exponential, under PG07's product lighting
    /// (`TransferModel::Product`) and the same rules. What is
    /// left between it and the ideal is the order-4 products' truncation; between the GPU and
    /// it, the log and the exponential.
    pub exact_products_direct_ground: Error,
    /// The same visibility with the ideal's exact lighting transfer (`O . Ltilde(N)`, the
    /// image's `L(s) max(0, N.s)` projected to order 4): what is left between it and the
    /// ideal is the visibility's products; between the previous field and it, the order-4
    /// lighting's product with the clamped cosine.
    pub exact_products_image_lighting_ground: Error,
    /// The order-4 ideal's direct irradiance against the reference.
    pub ideal_direct: RegionErrors,
    pub runs: Vec<Run>,
    /// Wall time of the references (0 when cached), the ideal and the GPU frames, seconds.
    pub seconds: Seconds,
}

#[derive(Clone, Copy, Debug, Serialize)]
pub struct PixelCounts {
    pub ground: usize,
    pub objects: usize,
    /// Object pixels on their lower halves.
    pub lower: usize,
}

#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct Seconds {
    pub references: f64,
    pub ideal: f64,
    pub gpu: f64,
}

/// Mean and maximum over the scenes.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Stat {
    pub mean: f64,
    pub max: f64,
}

impl Stat {
    fn of(values: impl Iterator<Item = f64>) -> Self {
        let v: Vec<f64> = values.collect();
        let mean = if v.is_empty() { 0.0 } else { v.iter().sum::<f64>() / v.len() as f64 };
        Self { mean, max: v.iter().copied().fold(f64::NEG_INFINITY, f64::max).max(mean) }
    }
}

/// A signed quantity over the scenes: mean, smallest and largest.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Range {
    pub mean: f64,
    pub min: f64,
    pub max: f64,
}

impl Range {
    fn of(values: impl Iterator<Item = f64>) -> Self {
        let v: Vec<f64> = values.collect();
        let mean = if v.is_empty() { 0.0 } else { v.iter().sum::<f64>() / v.len() as f64 };
        let fold = |f: fn(f64, f64) -> f64, init: f64| v.iter().copied().fold(init, f);
        Self { mean, min: fold(f64::min, mean), max: fold(f64::max, mean) }
    }
}

/// One setting over every scene (relative RMSE unless named bias).
#[derive(Clone, Debug, Serialize)]
pub struct SummaryRow {
    #[serde(flatten)]
    pub variant: Variant,
    /// Against the all-bounce truth: total irradiance.
    pub total_ground: Stat,
    pub total_ground_bias: Range,
    pub total_objects: Stat,
    pub total_objects_bias: Range,
    pub total_lower_bias: Range,
    /// Against the all-bounce truth: the indirect light's bias on the ground.
    pub indirect_truth_ground_bias: Range,
    /// Against the reference of the variant's own model, as before.
    pub direct_ground: Stat,
    pub direct_ground_excess: Stat,
    pub direct_ground_bias: Stat,
    pub direct_objects: Stat,
    pub direct_objects_excess: Stat,
    pub indirect_ground: Stat,
    pub indirect_ground_bias: Stat,
    pub indirect_objects: Stat,
}

/// The whole report, as `--json` prints it.
#[derive(Clone, Debug, Serialize)]
pub struct AccuracyReport {
    pub adapter: String,
    /// Image side, pixels.
    pub size: u32,
    /// Samples per pixel of each one-bounce reference.
    pub spp: u32,
    /// Samples per pixel of each all-bounce truth.
    pub truth_spp: u32,
    /// The two reference seeds, averaged.
    pub reference_seeds: [u64; 2],
    /// Directions of the ideal's visibility projection.
    pub ideal_directions: usize,
    /// The spheres of influence of the exact products: the first swept (each run carries
    /// its own).
    pub eta_shadow: f32,
    pub eta_indirect: f32,
    pub accumulation: proxygi_passes::settings::Accumulation,
    pub sky: String,
    pub scenes: Vec<SceneReport>,
    /// The ideal over every scene.
    pub ideal_ground: Stat,
    pub ideal_objects: Stat,
    /// The exact products (`SceneReport::exact_products_direct_ground`) over every scene.
    pub exact_products_ground: Stat,
    /// `SceneReport::exact_products_image_lighting_ground` over every scene.
    pub exact_products_image_lighting_ground: Stat,
    pub summary: Vec<SummaryRow>,
    pub wall_seconds: f64,
}

/// The summary row of each variant, in the scenes' variant order.
#[must_use]
pub fn summarize(scenes: &[SceneReport]) -> Vec<SummaryRow> {
    let Some(first) = scenes.first() else { return Vec::new() };
    first
        .runs
        .iter()
        .enumerate()
        .map(|(k, run)| {
            let stat = |f: &dyn Fn(&Run) -> f64| Stat::of(scenes.iter().map(|s| f(&s.runs[k])));
            let range = |f: &dyn Fn(&Run) -> f64| Range::of(scenes.iter().map(|s| f(&s.runs[k])));
            SummaryRow {
                variant: run.variant,
                total_ground: stat(&|r| r.total.ground.relative_rmse),
                total_ground_bias: range(&|r| r.total.ground.bias),
                total_objects: stat(&|r| r.total.objects.relative_rmse),
                total_objects_bias: range(&|r| r.total.objects.bias),
                total_lower_bias: range(&|r| r.total_lower.bias),
                indirect_truth_ground_bias: range(&|r| r.indirect_truth.ground.bias),
                direct_ground: stat(&|r| r.direct.ground.relative_rmse),
                direct_ground_excess: stat(&|r| r.direct_excess.ground),
                direct_ground_bias: stat(&|r| r.direct.ground.bias),
                direct_objects: stat(&|r| r.direct.objects.relative_rmse),
                direct_objects_excess: stat(&|r| r.direct_excess.objects),
                indirect_ground: stat(&|r| r.indirect.ground.relative_rmse),
                indirect_ground_bias: stat(&|r| r.indirect.ground.bias),
                indirect_objects: stat(&|r| r.indirect.objects.relative_rmse),
            }
        })
        .collect()
}

impl AccuracyReport {
    /// Mean and max of the exact products over the scenes, ground pixels: with the SH
    /// lighting, and with the image's exact lighting transfer.
    #[must_use]
    pub fn exact_products_stats(scenes: &[SceneReport]) -> (Stat, Stat) {
        (
            Stat::of(scenes.iter().map(|s| s.exact_products_direct_ground.relative_rmse)),
            Stat::of(scenes.iter().map(|s| s.exact_products_image_lighting_ground.relative_rmse)),
        )
    }

    /// Mean and max of the ideal over the scenes.
    #[must_use]
    pub fn ideal_stats(scenes: &[SceneReport]) -> (Stat, Stat) {
        (
            Stat::of(scenes.iter().map(|s| s.ideal_direct.ground.relative_rmse)),
            Stat::of(scenes.iter().map(|s| s.ideal_direct.objects.relative_rmse)),
        )
    }

    /// The table printed without `--json`.
    #[must_use]
    pub fn table(&self) -> String {
        let pct = |x: f64| format!("{:.2}", 100.0 * x);
        let mut out = format!(
            "proxygi accuracy on {}: {}^2 pixels, references {} spp x seeds {:?} (GeometryMode::Proxies, image \
             lighting: {}), ideal from {} directions, {:?} accumulation. Relative RMSE and bias in % of \
             the reference; g = ground pixels, o = the objects' own surfaces; eta s/i = the spheres of influence' \
             expansion factors, shadows/indirect light; k = receiver scale (1: full resolution; 4a: the adaptive pyramid from 1/4, docs/method.md 8.1); excess = RMSE - ideal's.\n\n",
            self.adapter,
            self.size,
            self.spp,
            self.reference_seeds,
            self.sky,
            self.ideal_directions,
            self.accumulation
        );
        out += &self.truth_table();
        out += &format!(
            "\nAgainst each model's own one-bounce reference ({} spp x seeds {:?}): what the real-time \
             approximation adds to its model. The one-bounce references let the objects see the sky below \
             the ground and have no light from it, so for +ground variants only the ground's direct columns \
             compare one model; their objects' and indirect columns measure the ground's light itself.\n\n",
            self.spp, self.reference_seeds
        );
        let head = ["scene", "pixels g/o", "noise dir g/o", "noise ind g/o", "ideal g/o"];
        out += &scene_line(&[&head[..], &RUN_COLUMNS, &["indir. g", "bias g", "indir. o"]].concat());
        for s in &self.scenes {
            for (i, r) in s.runs.iter().enumerate() {
                let pair = |a: f64, b: f64| format!("{}/{}", pct(a), pct(b));
                let (name, pixels, noise_d, noise_i, ideal) = if i == 0 {
                    (
                        s.name.clone(),
                        format!("{}/{}", s.pixels.ground, s.pixels.objects),
                        pair(s.reference_noise_direct.ground, s.reference_noise_direct.objects),
                        pair(s.reference_noise_indirect.ground, s.reference_noise_indirect.objects),
                        pair(s.ideal_direct.ground.relative_rmse, s.ideal_direct.objects.relative_rmse),
                    )
                } else {
                    Default::default()
                };
                out += &scene_line(&[
                    &name,
                    &pixels,
                    &noise_d,
                    &noise_i,
                    &ideal,
                    &direct_name(&r.variant),
                    &indirect_name(&r.variant),
                    &eta_name(&r.variant),
                    &sampling_name(&r.variant),
                    &pct(r.direct.ground.relative_rmse),
                    &pct(r.direct_excess.ground),
                    &pct(r.direct.ground.bias),
                    &pct(r.direct.objects.relative_rmse),
                    &pct(r.direct_excess.objects),
                    &pct(r.indirect.ground.relative_rmse),
                    &pct(r.indirect.ground.bias),
                    &pct(r.indirect.objects.relative_rmse),
                ]);
            }
        }
        out += &format!(
            "\nsummary over {} scenes, mean / max in %; the order-4 ideal: ground {} / {}, objects {} / {}; \
             exact order-4 products (CPU, no log or exponential) with the product lighting, ground, k = 1: {} / {}, the same with \
             the image's exact lighting transfer: {} / {}\n",
            self.scenes.len(),
            pct(self.ideal_ground.mean),
            pct(self.ideal_ground.max),
            pct(self.ideal_objects.mean),
            pct(self.ideal_objects.max),
            pct(self.exact_products_ground.mean),
            pct(self.exact_products_ground.max),
            pct(self.exact_products_image_lighting_ground.mean),
            pct(self.exact_products_image_lighting_ground.max)
        );
        out += &summary_line(&[&RUN_COLUMNS[..], &["indirect g", "bias g", "indirect o"]].concat());
        for row in &self.summary {
            let st = |s: Stat| format!("{} / {}", pct(s.mean), pct(s.max));
            out += &summary_line(&[
                &direct_name(&row.variant),
                &indirect_name(&row.variant),
                &eta_name(&row.variant),
                &sampling_name(&row.variant),
                &st(row.direct_ground),
                &st(row.direct_ground_excess),
                &st(row.direct_ground_bias),
                &st(row.direct_objects),
                &st(row.direct_objects_excess),
                &st(row.indirect_ground),
                &st(row.indirect_ground_bias),
                &st(row.indirect_objects),
            ]);
        }
        out += &format!("\nwall time {:.1} s\n", self.wall_seconds);
        out
    }
}

impl AccuracyReport {
    /// The table against the all-bounce truth, per scene and summarized.
    fn truth_table(&self) -> String {
        let pct = |x: f64| format!("{:.2}", 100.0 * x);
        let mut out = format!(
            "Against physics: the all-bounce truth ({} spp x seeds {:?}; path-traced with the scenes' albedos, \
             the ground an occluder and a reflector). total = direct + indirect; bias lower = the objects' lower \
             halves (normal.y < {}); ind. bias g = the indirect light's bias against the truth's.\n\n",
            self.truth_spp,
            self.reference_seeds,
            super::errors::LOWER_NORMAL_Y
        );
        let line = |c: &[&str]| {
            format!(
                "{:<14} {:>15} {:>11} | {:<24} {:<34} {:>7} {:>4} | {:>8} {:>7} | {:>8} {:>7} {:>11} | {:>11}\n",
                c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7], c[8], c[9], c[10], c[11], c[12]
            )
        };
        let header: Vec<&str> =
            ["scene", "pixels g/o/low", "noise g/o"].into_iter().chain(TRUTH_COLUMNS).collect();
        out += &line(&header);
        for s in &self.scenes {
            for (i, r) in s.runs.iter().enumerate() {
                let (name, pixels, noise) = if i == 0 {
                    (
                        s.name.clone(),
                        format!("{}/{}/{}", s.pixels.ground, s.pixels.objects, s.pixels.lower),
                        format!("{}/{}", pct(s.truth_noise.ground), pct(s.truth_noise.objects)),
                    )
                } else {
                    Default::default()
                };
                out += &line(&[
                    &name,
                    &pixels,
                    &noise,
                    &direct_name(&r.variant),
                    &indirect_name(&r.variant),
                    &eta_name(&r.variant),
                    &sampling_name(&r.variant),
                    &pct(r.total.ground.relative_rmse),
                    &pct(r.total.ground.bias),
                    &pct(r.total.objects.relative_rmse),
                    &pct(r.total.objects.bias),
                    &pct(r.total_lower.bias),
                    &pct(r.indirect_truth.ground.bias),
                ]);
            }
        }
        out += &format!(
            "\nsummary against the truth over {} scenes: relative RMSE mean / max, bias mean [min, max], in %\n",
            self.scenes.len()
        );
        let line = |c: &[&str]| {
            format!(
                "{:<24} {:<34} {:>7} {:>4} | {:>13} {:>22} | {:>13} {:>22} | {:>22} | {:>22}\n",
                c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7], c[8], c[9]
            )
        };
        out += &line(&TRUTH_COLUMNS);
        for row in &self.summary {
            let st = |s: Stat| format!("{} / {}", pct(s.mean), pct(s.max));
            let range = |r: Range| format!("{} [{}, {}]", pct(r.mean), pct(r.min), pct(r.max));
            out += &line(&[
                &direct_name(&row.variant),
                &indirect_name(&row.variant),
                &eta_name(&row.variant),
                &sampling_name(&row.variant),
                &st(row.total_ground),
                &range(row.total_ground_bias),
                &st(row.total_objects),
                &range(row.total_objects_bias),
                &range(row.total_lower_bias),
                &range(row.indirect_truth_ground_bias),
            ]);
        }
        out
    }
}

/// The header cells both tables against the truth share: the variant and its errors.
const TRUTH_COLUMNS: [&str; 10] = [
    "rules(+sun+exact)",
    "indirect",
    "eta s/i",
    "k",
    "total g",
    "bias g",
    "total o",
    "bias o",
    "bias lower",
    "ind. bias g",
];

/// The header cells both tables share: the variant and its direct errors.
const RUN_COLUMNS: [&str; 9] = [
    "rules(+sun+exact)",
    "indirect",
    "eta s/i",
    "k",
    "direct g",
    "excess g",
    "bias g",
    "direct o",
    "excess o",
];

/// One line of the per-scene table: the header's 16 cells or a run's.
fn scene_line(c: &[&str]) -> String {
    assert_eq!(c.len(), 17, "a per-scene line has 17 cells");
    format!(
        "{:<14} {:>11} {:>13} {:>13} {:>13} | {:<24} {:<34} {:>7} {:>4} | {:>8} {:>8} {:>7} | {:>8} {:>8} | {:>8} {:>7} {:>8}\n",
        c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7], c[8], c[9], c[10], c[11], c[12], c[13], c[14], c[15], c[16]
    )
}

/// One line of the summary table: the header's 11 cells or a variant's.
fn summary_line(c: &[&str]) -> String {
    assert_eq!(c.len(), 12, "a summary line has 12 cells");
    format!(
        "{:<24} {:<34} {:>7} {:>4} | {:>13} {:>13} {:>13} | {:>13} {:>13} | {:>13} {:>13} {:>13}\n",
        c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7], c[8], c[9], c[10], c[11]
    )
}

/// The direct model of a variant in the table: the rule set, with `+sun` where the sun is
/// split off as a directional light and `+exact` under the exact lighting transfer.
fn direct_name(v: &Variant) -> String {
    let v = &v.settings.params;
    let mut name = v.rules.name().to_owned();
    if v.sun == proxygi_core::sun::SunModel::Directional {
        name += "+sun";
    }
    if v.transfer == proxygi_core::lit_cosine::TransferModel::Exact {
        name += "+exact";
    }
    name
}

/// The sampling of a variant in the table: its receiver scale `k`, `ka` for the adaptive
/// pyramid from 1/k.
fn sampling_name(v: &Variant) -> String {
    let s = &v.settings;
    let adaptive = s.sampling == proxygi_passes::settings::Sampling::Adaptive && s.receiver_scale > 1;
    format!("{}{}", s.receiver_scale, if adaptive { "a" } else { "" })
}

/// The spheres of influence of a variant in the table: `eta_shadow/eta_indirect`.
fn eta_name(v: &Variant) -> String {
    let v = &v.settings.params;
    format!("{}/{}", v.eta_shadow, v.eta_indirect)
}

/// The indirect model of a variant in the table: the operator, with `+proj` under the
/// projected overlap normalization, `+shadowed` under the shadowed bounce, `+ground` where
/// the ground reflects (`GroundModel::Reflecting`) and `+far` with the far field.
fn indirect_name(v: &Variant) -> String {
    let v = &v.settings.params;
    let mut name = v.indirect.name().to_owned();
    if v.normalization == proxygi_core::indirect::Normalization::Projected {
        name += "+proj";
    }
    if v.bounce == proxygi_core::bounce::Bounce::Shadowed {
        name += "+shadowed";
    }
    if v.ground == proxygi_core::ground::GroundModel::Reflecting {
        name += "+ground";
    }
    if v.far_field {
        name += "+far";
    }
    name
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stats_of_values() {
        let s = Stat::of([0.1, 0.3, 0.2].into_iter());
        assert!((s.mean - 0.2).abs() < 1e-12 && s.max == 0.3);
        let empty = Stat::of(std::iter::empty());
        assert_eq!((empty.mean, empty.max), (0.0, 0.0));
        let r = Range::of([-0.1, 0.3, 0.1].into_iter());
        assert!((r.mean - 0.1).abs() < 1e-12 && r.min == -0.1 && r.max == 0.3);
    }
}
