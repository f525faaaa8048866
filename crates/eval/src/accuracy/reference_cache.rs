//! The Monte Carlo references of `proxygi accuracy` (`GeometryMode::Proxies`,
//! `LightingMode::Image`), cached as EXR per (scene file, size, spp, seed) so that comparing
//! settings reruns only the GPU part. A file's name carries a hash (64-bit FNV-1a) of the
//! scene-file JSON, the size, the spp, the seed and [`CACHE_VERSION`]; a file that does not
//! read back is computed again.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};
use proxygi_core::bounce::Bounce;
use proxygi_core::Choice as _;
use proxygi_scene::layers::FrameLayers;
use proxygi_scene::reference::{render_reference, Bounces, GeometryMode, LightingMode, ReferenceSettings};
use proxygi_scene::Scene;

/// Bumped whenever the reference renderer's output changes meaning.
const CACHE_VERSION: &str = "accuracy-reference-v1 proxies image";

/// 64-bit FNV-1a: stable across builds and platforms, unlike `std`'s hasher.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| (h ^ u64::from(*b)).wrapping_mul(0x0100_0000_01b3))
}

/// What one cached reference is: its image side, samples, seed, one-bounce model and most
/// reflections.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ReferenceKey {
    pub size: u32,
    pub spp: u32,
    pub seed: u64,
    pub bounce: Bounce,
    pub bounces: Bounces,
}

impl ReferenceKey {
    /// What the reference computes, as reports name it: `unshadowed`, `shadowed` (one
    /// bounce) or `all bounces` / `N bounces`.
    #[must_use]
    pub fn transport(&self) -> String {
        match self.bounces {
            Bounces::ONE => self.bounce.name().to_owned(),
            Bounces::ALL => "all-bounce".to_owned(),
            n => format!("{n}-bounce"),
        }
    }
}

/// Where the reference of `name` (scene-file text `json`) is cached. The one-bounce
/// references' names are those from before the bounces were a choice.
#[must_use]
pub fn cache_path(dir: &Path, name: &str, json: &str, key: ReferenceKey) -> PathBuf {
    let ReferenceKey { size, spp, seed, bounce, bounces } = key;
    let (text, suffix) = match (bounces, bounce) {
        (Bounces::ONE, Bounce::Unshadowed) => {
            (format!("{CACHE_VERSION}\n{size}\n{spp}\n{seed}\n{json}"), String::new())
        }
        (Bounces::ONE, Bounce::Shadowed) => {
            (format!("{CACHE_VERSION}\n{size}\n{spp}\n{seed}\nshadowed\n{json}"), "-shadowed".to_owned())
        }
        (n, _) => {
            (format!("{CACHE_VERSION}\n{size}\n{spp}\n{seed}\nbounces {n}\n{json}"), format!("-bounces-{n}"))
        }
    };
    dir.join(format!("{name}-{size}px-{spp}spp-seed{seed}{suffix}-{:016x}.exr", fnv1a(text.as_bytes())))
}

/// The reference of `scene` for `key`: read from `cache` when there, else rendered with a
/// progress bar on stderr and written there.
///
/// # Errors
/// The reference cannot be set up, or the cache cannot be written.
pub fn reference(scene: &Scene, json: &str, key: ReferenceKey, cache: &Path) -> anyhow::Result<FrameLayers> {
    let ReferenceKey { size, spp, seed, bounce, bounces } = key;
    let path = cache_path(cache, &scene.name, json, key);
    if let Ok(layers) = FrameLayers::read_exr(&path) {
        if layers.width == size && layers.height == size {
            return Ok(layers);
        }
    }
    let settings = ReferenceSettings {
        width: size,
        height: size,
        spp,
        time: scene.time,
        mode: GeometryMode::Proxies,
        lighting: LightingMode::Image,
        bounce,
        bounces,
        seed,
    };
    let bar = ProgressBar::new(u64::from(size));
    bar.set_style(
        ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} rows, {elapsed} (eta {eta})")?
            .progress_chars("=> "),
    );
    bar.set_message(format!(
        "{}: {} reference {size}^2 @ {spp} spp, seed {seed}",
        scene.name,
        key.transport()
    ));
    let start = Instant::now();
    let layers = render_reference(scene, &settings, &|done, _| bar.set_position(u64::from(done)))
        .with_context(|| format!("cannot set up the reference of {}", scene.name))?;
    bar.finish_and_clear();
    eprintln!(
        "{}: {} reference {size}^2 @ {spp} spp, seed {seed}: {:.1} s",
        scene.name,
        key.transport(),
        start.elapsed().as_secs_f64()
    );
    std::fs::create_dir_all(cache).with_context(|| format!("cannot create the cache {}", cache.display()))?;
    let temp = path.with_extension("exr.tmp");
    layers.write_exr(&temp).with_context(|| format!("cannot write {}", temp.display()))?;
    std::fs::rename(&temp, &path).with_context(|| format!("cannot write {}", path.display()))?;
    Ok(layers)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cache_names_change_with_every_input() {
        let dir = Path::new("c");
        let key =
            ReferenceKey { size: 64, spp: 16, seed: 1, bounce: Bounce::Unshadowed, bounces: Bounces::ONE };
        let base = cache_path(dir, "s", "{}", key);
        assert!(base.to_string_lossy().starts_with("c/s-64px-16spp-seed1-"));
        for other in [
            cache_path(dir, "s", "{ }", key),
            cache_path(dir, "s", "{}", ReferenceKey { size: 65, ..key }),
            cache_path(dir, "s", "{}", ReferenceKey { spp: 17, ..key }),
            cache_path(dir, "s", "{}", ReferenceKey { seed: 2, ..key }),
            cache_path(dir, "s", "{}", ReferenceKey { bounce: Bounce::Shadowed, ..key }),
            cache_path(dir, "s", "{}", ReferenceKey { bounces: Bounces::ALL, ..key }),
            cache_path(dir, "s", "{}", ReferenceKey { bounces: Bounces::at_most(2).unwrap(), ..key }),
        ] {
            assert_ne!(other, base);
        }
        assert_eq!(cache_path(dir, "s", "{}", key), base);
        // FNV-1a's published test vector.
        assert_eq!(fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
    }
}
