//! The Monte Carlo references of `proxygi accuracy` (`GeometryMode::Proxies`,
//! `LightingMode::Image`), cached as EXR per (scene file, size, spp, seed) so that comparing
//! settings reruns only the GPU part. A file's name carries a hash (64-bit FNV-1a) of the
//! scene-file JSON, the size, the spp, the seed and [`CACHE_VERSION`]; a file that does not
//! read back is computed again.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};
use proxygi_scene::layers::FrameLayers;
use proxygi_scene::reference::{render_reference, GeometryMode, LightingMode, ReferenceSettings};
use proxygi_scene::Scene;

/// Bumped whenever the reference renderer's output changes meaning.
const CACHE_VERSION: &str = "accuracy-reference-v1 proxies image";

/// 64-bit FNV-1a: stable across builds and platforms, unlike `std`'s hasher.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| (h ^ u64::from(*b)).wrapping_mul(0x0100_0000_01b3))
}

/// Where the reference of `name` (scene-file text `json`) is cached.
#[must_use]
pub fn cache_path(dir: &Path, name: &str, json: &str, size: u32, spp: u32, seed: u64) -> PathBuf {
    let key = format!("{CACHE_VERSION}\n{size}\n{spp}\n{seed}\n{json}");
    dir.join(format!("{name}-{size}px-{spp}spp-seed{seed}-{:016x}.exr", fnv1a(key.as_bytes())))
}

/// The reference of `scene` at `size^2`, `spp`, `seed`: read from `cache` when there, else
/// rendered with a progress bar on stderr and written there.
///
/// # Errors
/// The reference cannot be set up, or the cache cannot be written.
pub fn reference(
    scene: &Scene,
    json: &str,
    size: u32,
    spp: u32,
    seed: u64,
    cache: &Path,
) -> anyhow::Result<FrameLayers> {
    let path = cache_path(cache, &scene.name, json, size, spp, seed);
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
        seed,
    };
    let bar = ProgressBar::new(u64::from(size));
    bar.set_style(
        ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} rows, {elapsed} (eta {eta})")?
            .progress_chars("=> "),
    );
    bar.set_message(format!("{}: reference {size}^2 @ {spp} spp, seed {seed}", scene.name));
    let start = Instant::now();
    let layers = render_reference(scene, &settings, &|done, _| bar.set_position(u64::from(done)))
        .with_context(|| format!("cannot set up the reference of {}", scene.name))?;
    bar.finish_and_clear();
    eprintln!(
        "{}: reference {size}^2 @ {spp} spp, seed {seed}: {:.1} s",
        scene.name,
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
        let base = cache_path(dir, "s", "{}", 64, 16, 1);
        assert!(base.to_string_lossy().starts_with("c/s-64px-16spp-seed1-"));
        for other in [
            cache_path(dir, "s", "{ }", 64, 16, 1),
            cache_path(dir, "s", "{}", 65, 16, 1),
            cache_path(dir, "s", "{}", 64, 17, 1),
            cache_path(dir, "s", "{}", 64, 16, 2),
        ] {
            assert_ne!(other, base);
        }
        assert_eq!(cache_path(dir, "s", "{}", 64, 16, 1), base);
        // FNV-1a's published test vector.
        assert_eq!(fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
    }
}
