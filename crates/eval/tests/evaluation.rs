//! The figures (`proxygi figures --quick`) and the benchmark (`proxygi bench --quick`) end to
//! end, through the library. They check shapes and finiteness only: performance and the
//! figures' values are measured, never asserted.
//!
//! Needs a Vulkan adapter: on a machine without a GPU install lavapipe
//! (`mesa-vulkan-drivers libvulkan1`) and set `WGPU_BACKEND=vulkan`.

use std::path::PathBuf;

use clap::Parser;
use proxygi_eval::bench::{self, BenchArgs};
use proxygi_eval::figures::{self, Options};
use proxygi_scene::Scene;

/// `proxygi bench`'s arguments as the command line parses them.
#[derive(Parser)]
struct Bench {
    #[command(flatten)]
    args: BenchArgs,
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("proxygi-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// Every number the report states must parse and be finite.
fn assert_finite_numbers(text: &str) {
    for word in text.split(|c: char| c.is_whitespace() || c == '|') {
        let w = word.trim_end_matches(['%', ',', ')', 'x', '*', '.']).trim_start_matches(['(', '*']);
        let lower = w.to_ascii_lowercase();
        assert!(
            lower != "nan" && lower != "inf" && lower != "-inf",
            "non-finite number in the report: {word}"
        );
    }
}

#[test]
fn figures_quick_writes_the_report_and_every_image() {
    let out = temp_dir("figures");
    let summary = figures::run(&out, &Options::quick()).unwrap_or_else(|e| {
        panic!("the quick figures failed (is a Vulkan adapter installed? `mesa-vulkan-drivers`): {e:#}")
    });
    assert!(summary.values.iter().all(|(_, v)| v.is_finite()), "{:?}", summary.values);
    let report = std::fs::read_to_string(out.join("report.md")).expect("report.md exists");
    for section in ["Fig. 4", "Fig. 5", "Fig. 6", "Fig. 7", "Fig. 8", "Fig. 9", "Shadow accuracy"] {
        assert!(report.contains(&format!("## {section}")), "report.md lacks the {section} section");
    }
    let images: Vec<&str> = report
        .lines()
        .filter_map(|l| l.strip_prefix("!["))
        .filter_map(|l| l.split("](").nth(1))
        .map(|l| l.trim_end_matches(')'))
        .collect();
    assert!(images.len() >= 8, "only {} images referenced", images.len());
    for file in images {
        let image = image::open(out.join(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert!(image.width() > 50 && image.height() > 50, "{file} is {}x{}", image.width(), image.height());
    }
    assert_finite_numbers(&report);
    std::fs::remove_dir_all(&out).expect("the temporary folder is removable");
}

#[test]
fn bench_quick_report_has_the_documented_shape() {
    let args = Bench::parse_from(["bench", "--quick"]).args;
    let report = bench::measure(&Scene::default_scene(), &args).unwrap_or_else(|e| {
        panic!("the quick benchmark failed (is a Vulkan adapter installed? `mesa-vulkan-drivers`): {e:#}")
    });
    let doc = serde_json::to_value(&report).expect("the report serializes");
    assert!(doc["adapter"].as_str().is_some_and(|a| !a.is_empty()));
    let runs = doc["runs"].as_array().expect("runs is an array");
    let finite = |v: &serde_json::Value| v.as_f64().is_some_and(f64::is_finite);
    for run in runs {
        for key in ["width", "height", "receiver_scale", "proxies"] {
            assert!(run[key].as_u64().is_some(), "run lacks {key}: {run}");
        }
        assert!(finite(&run["frame_ms_min"]) && finite(&run["frame_ms_median"]), "{run}");
        assert!(run["frame_ms_min"].as_f64() <= run["frame_ms_median"].as_f64());
        let passes = run["passes_ms"].as_object().expect("passes_ms is an object");
        assert!(!passes.is_empty() && passes.values().all(finite), "{run}");
    }
    for run in runs {
        assert!(["raster", "tiled"].contains(&run["accumulation"].as_str().unwrap_or("")), "{run}");
        assert!(finite(&run["wall_ms_median"]), "{run}");
    }
    // Receiver scales 1, 2, 4, 8 at one display size, each with both accumulations.
    let first = &runs[0];
    for method in ["raster", "tiled"] {
        let scales: Vec<u64> = runs
            .iter()
            .filter(|r| {
                r["width"] == first["width"]
                    && r["height"] == first["height"]
                    && r["sweep"] == "receiver_scale"
                    && r["accumulation"] == method
            })
            .filter_map(|r| r["receiver_scale"].as_u64())
            .collect();
        assert_eq!(scales, [1, 2, 4, 8], "{method}");
        let proxies: Vec<u64> = runs
            .iter()
            .filter(|r| r["sweep"] == "proxies" && r["accumulation"] == method)
            .filter_map(|r| r["proxies"].as_u64())
            .collect();
        assert!(proxies.len() >= 2 && proxies.windows(2).all(|w| w[0] < w[1]), "{method}: {proxies:?}");
        assert!(proxies.last().is_some_and(|&n| n >= 2000), "{method}: {proxies:?}");
        assert!(
            runs.iter().any(|r| r["sweep"] == "crowd" && r["accumulation"] == method),
            "no {method} crowd run"
        );
    }
    // The sampling sweep: on the scene and the crowd, uniform at 1 (full resolution, no
    // error), 4 and 8 and the pyramid from 4 and 8, each with its samples and its error.
    let crowd =
        runs.iter().find(|r| r["sweep"] == "crowd").and_then(|r| r["scene"].as_str()).expect("a crowd run");
    for scene in [doc["scene"].as_str().expect("the scene's name"), crowd] {
        let sampling: Vec<_> =
            runs.iter().filter(|r| r["sweep"] == "sampling" && r["scene"] == scene).collect();
        let kinds: Vec<(String, u64)> = sampling
            .iter()
            .map(|r| {
                (r["sampling"].as_str().unwrap_or("").to_owned(), r["receiver_scale"].as_u64().unwrap_or(0))
            })
            .collect();
        let expected = [("uniform", 1), ("uniform", 4), ("uniform", 8), ("adaptive", 4), ("adaptive", 8)]
            .map(|(s, k)| (s.to_owned(), k));
        assert_eq!(kinds, expected, "{scene}");
        assert_eq!(sampling[0]["error_vs_full"].as_f64(), Some(0.0), "{scene}");
        for r in &sampling {
            assert!(
                r["samples_shaded"].as_u64().is_some_and(|n| n > 0) && finite(&r["error_vs_full"]),
                "{r}"
            );
        }
        // The pyramid from 1/k shades more than uniform 1/k, and errs less.
        for k in [4, 8] {
            let at =
                |s: &str| sampling.iter().find(|r| r["sampling"] == s && r["receiver_scale"] == k).unwrap();
            let (u, a) = (at("uniform"), at("adaptive"));
            assert!(a["samples_shaded"].as_u64() > u["samples_shaded"].as_u64(), "{scene} k = {k}");
            assert!(a["error_vs_full"].as_f64() < u["error_vs_full"].as_f64(), "{scene} k = {k}");
        }
    }
    // The floors: the scene and the smallest and largest crowds with shading off.
    let unshaded: Vec<u64> =
        runs.iter().filter(|r| r["sweep"] == "unshaded").filter_map(|r| r["proxies"].as_u64()).collect();
    assert_eq!(unshaded.len(), 3, "{unshaded:?}");
    assert!(unshaded.contains(&10) && unshaded.iter().any(|&n| n >= 2000), "{unshaded:?}");
    let v = &doc["vertex_baseline"];
    assert!(v["vertices"].as_u64().is_some_and(|n| n > 1000), "{v}");
    assert!(
        finite(&v["frame_ms_median"])
            && finite(&v["wall_ms_median"])
            && finite(&v["image_space_frame_ms_median"])
            && finite(&v["image_space_wall_ms_median"])
            && finite(&v["speedup"]),
        "{v}"
    );
    let a = &doc["accumulation_comparison"];
    for key in ["width", "height", "proxies"] {
        assert!(a[key].as_u64().is_some_and(|n| n > 0), "accumulation_comparison lacks {key}: {a}");
    }
    assert_eq!(a["receiver_scale"].as_u64(), Some(1), "{a}");
    for key in ["raster_ms_median", "tiled_ms_median", "speedup"] {
        assert!(finite(&a[key]), "accumulation_comparison.{key}: {a}");
    }
    let c = &doc["crowd"];
    assert_eq!(c["mannequins"].as_u64(), Some(20), "{c}");
    for key in ["raster_ms_median", "tiled_ms_median", "raster_fps", "tiled_fps"] {
        assert!(finite(&c[key]), "crowd.{key}: {c}");
    }
    let ratios = doc["ratios"].as_object().expect("ratios is an object");
    assert!(
        ["raster", "tiled"].contains(&ratios["default_accumulation"].as_str().unwrap_or("")),
        "{ratios:?}"
    );
    for key in [
        "k4_speedup_over_k1_raster",
        "k4_speedup_over_k1_tiled",
        "k4_speedup_over_k1_default",
        "image_space_k4_speedup_over_vertex",
        "tiled_speedup_over_raster_accumulation",
        "proxies_2000_over_10_time_ratio_k4_raster",
        "proxies_2000_over_10_time_ratio_k4_tiled",
        "proxies_2000_over_10_time_ratio_k4_default",
        "proxies_2000_over_10_time_ratio_k4_unshaded",
        "proxies_10_shading_ms_k4_default",
        "proxies_2000_shading_ms_k4_default",
        "image_space_k4_unshaded_speedup_over_vertex",
    ] {
        assert!(ratios.get(key).is_some_and(finite), "ratios.{key}: {ratios:?}");
    }
}
