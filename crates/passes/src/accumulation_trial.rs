//! The faster accumulation on this device, by a short timed trial (issue 23).
//!
//! Which of PG07's raster splats and the tiled compute pass is faster depends on the device,
//! and on lavapipe even on the host: one `bench` measured tiled 1.12x faster on one AMD EPYC,
//! another raster 1.09x faster on another. So the choice is measured where it runs: the
//! default scene at [`TRIAL_SIZE`]^2 and receiver scale [`TRIAL_RECEIVER_SCALE`], one warm-up
//! frame each (which builds the pipelines), then [`TRIAL_REPS`] frames of each, interleaved,
//! each timed from submission until the device is idle. The faster median wins; within
//! [`TIE_MARGIN`] the library default ([`Accumulation::Tiled`]) stays. About a second on
//! lavapipe, milliseconds on a GPU; the result is cached per adapter (name, driver, backend)
//! in a JSON file, so each device pays once.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use proxygi_scene::Scene;
use serde::{Deserialize, Serialize};

use crate::error::RenderError;
use crate::renderer::{RenderSettings, Renderer};
use crate::settings::Accumulation;

/// Display side of the trial's frames, pixels.
pub const TRIAL_SIZE: u32 = 512;
/// Receiver scale of the trial's frames (the default scene's usual one).
pub const TRIAL_RECEIVER_SCALE: u32 = 4;
/// Timed frames of each accumulation.
pub const TRIAL_REPS: usize = 5;
/// Relative difference of the medians below which the default stays.
pub const TIE_MARGIN: f64 = 0.03;

/// What the trial measured and chose.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AccumulationTrial {
    /// The adapter it ran on (`gpu::describe`, with the driver).
    pub adapter: String,
    /// Median wall time of a raster frame, milliseconds.
    pub raster_ms: f64,
    /// Median wall time of a tiled frame, milliseconds.
    pub tiled_ms: f64,
    /// The faster one (the default within [`TIE_MARGIN`]).
    pub chosen: Accumulation,
    /// Whether this result came from the cache file rather than a new trial.
    #[serde(skip)]
    pub cached: bool,
}

impl AccumulationTrial {
    /// One line: the choice and why ("tiled: 66.1 ms against raster's 79.4 ms on ...").
    #[must_use]
    pub fn reason(&self) -> String {
        let (chosen, other, chosen_ms, other_ms) = match self.chosen {
            Accumulation::Raster => ("raster", "tiled", self.raster_ms, self.tiled_ms),
            Accumulation::Tiled => ("tiled", "raster", self.tiled_ms, self.raster_ms),
        };
        let tie = if (chosen_ms - other_ms).abs() <= TIE_MARGIN * other_ms.min(chosen_ms) {
            " (within 3%: the default)"
        } else {
            ""
        };
        format!(
            "{chosen}: {chosen_ms:.1} ms a frame against {other}'s {other_ms:.1} ms{tie} ({TRIAL_SIZE}^2, k = {TRIAL_RECEIVER_SCALE}, default scene, median of {TRIAL_REPS}{}) on {}",
            if self.cached { ", cached" } else { "" },
            self.adapter
        )
    }
}

/// The cache's key of an adapter: its name, driver, driver version and backend.
#[must_use]
pub fn adapter_key(info: &wgpu::AdapterInfo) -> String {
    format!("{} ({} {}, {:?})", info.name, info.driver, info.driver_info, info.backend)
}

/// The accumulation whose median is lower; the default within [`TIE_MARGIN`].
#[must_use]
pub fn choose(raster_ms: f64, tiled_ms: f64) -> Accumulation {
    if raster_ms < tiled_ms * (1.0 - TIE_MARGIN) {
        Accumulation::Raster
    } else {
        Accumulation::Tiled
    }
}

fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    values[values.len() / 2]
}

/// Runs the trial on `device` (module doc); `adapter` names it in the result.
///
/// # Errors
/// The renderer's, when a trial frame cannot be rendered.
pub fn run_trial(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    adapter: &str,
) -> Result<AccumulationTrial, RenderError> {
    let scene = Scene::default_scene();
    let pose = scene.pose_at(scene.time);
    let base = RenderSettings {
        width: TRIAL_SIZE,
        height: TRIAL_SIZE,
        receiver_scale: TRIAL_RECEIVER_SCALE,
        ..RenderSettings::default()
    };
    let paths = [Accumulation::Raster, Accumulation::Tiled];
    let mut renderers = Vec::with_capacity(paths.len());
    for accumulation in paths {
        renderers.push(Renderer::new(device, queue, &scene, &RenderSettings { accumulation, ..base })?);
    }
    let frame = |renderer: &mut Renderer| -> Result<f64, RenderError> {
        let start = Instant::now();
        renderer.render(device, queue, &pose, &scene.camera)?;
        let _ = device.poll(wgpu::PollType::wait_indefinitely());
        Ok(start.elapsed().as_secs_f64() * 1e3)
    };
    for renderer in &mut renderers {
        frame(renderer)?;
    }
    let mut times = vec![Vec::with_capacity(TRIAL_REPS); paths.len()];
    for _ in 0..TRIAL_REPS {
        for (renderer, t) in renderers.iter_mut().zip(&mut times) {
            t.push(frame(renderer)?);
        }
    }
    let [raster_ms, tiled_ms] = [0, 1].map(|i| median(times[i].clone()));
    Ok(AccumulationTrial {
        adapter: adapter.to_owned(),
        raster_ms,
        tiled_ms,
        chosen: choose(raster_ms, tiled_ms),
        cached: false,
    })
}

/// The cache file: `$XDG_CACHE_HOME/proxygi/accumulation-trials.json`, else
/// `~/.cache/proxygi/...`; `None` without either variable.
#[must_use]
pub fn default_cache_path() -> Option<PathBuf> {
    let non_empty = |v: &str| std::env::var_os(v).filter(|s| !s.is_empty()).map(PathBuf::from);
    let base = non_empty("XDG_CACHE_HOME").or_else(|| non_empty("HOME").map(|h| h.join(".cache")))?;
    Some(base.join("proxygi").join("accumulation-trials.json"))
}

/// The trials cached in `path`, by adapter; empty when the file is missing or unreadable
/// (a cache never stops a run: the trial runs again).
fn read_cache(path: &Path) -> BTreeMap<String, AccumulationTrial> {
    std::fs::read_to_string(path).ok().and_then(|json| serde_json::from_str(&json).ok()).unwrap_or_default()
}

/// Writes `trials` to `path` whole or not at all (a temporary file renamed).
fn write_cache(path: &Path, trials: &BTreeMap<String, AccumulationTrial>) -> std::io::Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let temp = path.with_extension("json.part");
    let json = serde_json::to_string_pretty(trials).map_err(std::io::Error::other)?;
    std::fs::write(&temp, json + "\n")?;
    std::fs::rename(&temp, path)
}

/// The trial cached for `adapter` in `cache`, if any.
#[must_use]
pub fn cached(cache: &Path, adapter: &str) -> Option<AccumulationTrial> {
    read_cache(cache).remove(adapter).map(|trial| AccumulationTrial { cached: true, ..trial })
}

/// The trial for `adapter`: from the cache at `cache` when it holds one, else run now and
/// added to it. A cache that cannot be written is left alone (the result stands).
///
/// # Errors
/// [`run_trial`]'s.
pub fn faster_accumulation(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    adapter: &str,
    cache: Option<&Path>,
) -> Result<AccumulationTrial, RenderError> {
    let mut trials = cache.map(read_cache).unwrap_or_default();
    if let Some(trial) = trials.get(adapter) {
        return Ok(AccumulationTrial { cached: true, ..trial.clone() });
    }
    let trial = run_trial(device, queue, adapter)?;
    if let Some(path) = cache {
        trials.insert(adapter.to_owned(), trial.clone());
        if let Err(e) = write_cache(path, &trials) {
            log::warn!("cannot cache the accumulation trial in {}: {e}", path.display());
        }
    }
    Ok(trial)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_faster_median_wins_and_ties_keep_the_default() {
        assert_eq!(choose(80.0, 100.0), Accumulation::Raster);
        assert_eq!(choose(98.0, 100.0), Accumulation::Tiled, "within the margin");
        assert_eq!(choose(120.0, 100.0), Accumulation::Tiled);
        assert_eq!(median(vec![3.0, 1.0, 2.0, 10.0, 0.5]), 2.0);
    }

    #[test]
    fn the_cache_round_trips_by_adapter_and_ignores_garbage() {
        let dir = std::env::temp_dir().join(format!("proxygi-trial-test-{}", std::process::id()));
        let path = dir.join("sub").join("trials.json");
        let trial = AccumulationTrial {
            adapter: "A (driver 1)".into(),
            raster_ms: 80.0,
            tiled_ms: 70.0,
            chosen: Accumulation::Tiled,
            cached: false,
        };
        let trials = BTreeMap::from([(trial.adapter.clone(), trial.clone())]);
        write_cache(&path, &trials).unwrap();
        assert_eq!(read_cache(&path), trials);
        std::fs::write(&path, "not json").unwrap();
        assert!(read_cache(&path).is_empty());
        assert!(read_cache(&dir.join("missing.json")).is_empty());
        std::fs::remove_dir_all(&dir).unwrap();
        assert!(
            trial.reason().starts_with("tiled: 70.0 ms a frame against raster's 80.0 ms"),
            "{}",
            trial.reason()
        );
    }
}
