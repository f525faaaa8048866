//! `proxygi accuracy --json` end to end on a tiny run, through the binary: the document's
//! fields, and errors that are finite and in a sane range (values are measured, not asserted).
//!
//! Needs a Vulkan adapter: on a machine without a GPU install lavapipe
//! (`mesa-vulkan-drivers libvulkan1`) and set `WGPU_BACKEND=vulkan`.

use std::path::Path;
use std::process::Command;

#[test]
fn accuracy_json_has_the_documented_shape() {
    let dir = std::env::temp_dir().join(format!("proxygi-accuracy-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let sky = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/skies/spiaggia_di_mondello_1k.hdr");
    let run = || {
        Command::new(env!("CARGO_BIN_EXE_proxygi"))
            .args([
                "accuracy",
                "--json",
                "--size",
                "24",
                "--spp",
                "4",
                "--seeds",
                "2",
                "--mannequin-seeds",
                "1",
            ])
            .args(["--rules", "paper,off", "--sky"])
            .arg(&sky)
            .arg("--cache")
            .arg(dir.join("cache"))
            .arg("--dump-scenes")
            .arg(dir.join("scenes"))
            .output()
            .expect("the binary runs")
    };
    let output = run();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        output.status.success(),
        "proxygi accuracy --json failed (is a Vulkan adapter installed? `mesa-vulkan-drivers`):\n{stderr}"
    );
    let doc: serde_json::Value = serde_json::from_slice(&output.stdout).expect("stdout is one JSON document");
    assert_eq!(doc["size"], 24);
    assert!(doc["adapter"].as_str().is_some_and(|a| !a.is_empty()));
    let scenes = doc["scenes"].as_array().expect("scenes");
    let names: Vec<&str> = scenes.iter().filter_map(|s| s["name"].as_str()).collect();
    assert_eq!(names, ["spheres-2", "mannequins-1"]);
    let sane = |v: &serde_json::Value, what: &str| {
        let x = v.as_f64().unwrap_or_else(|| panic!("{what} is not a number: {v}"));
        assert!(x.is_finite() && x.abs() < 5.0, "{what} = {x}");
    };
    for scene in scenes {
        assert!(scene["pixels"]["ground"].as_u64().unwrap() > 50, "{scene}");
        for region in ["ground", "objects"] {
            sane(&scene["reference_noise_direct"][region], "noise");
            sane(&scene["ideal_direct"][region]["relative_rmse"], "ideal");
        }
        let runs = scene["runs"].as_array().unwrap();
        let variants: Vec<(&str, u64)> = runs
            .iter()
            .map(|r| (r["rules"].as_str().unwrap(), r["receiver_scale"].as_u64().unwrap()))
            .collect();
        assert_eq!(variants, [("paper", 1), ("paper", 4), ("off", 1), ("off", 4)]);
        for region in ["ground", "objects"] {
            sane(&scene["truth_noise"][region], "truth noise");
        }
        for r in runs {
            assert_eq!(r["indirect_operator"], "averaged");
            for region in ["ground", "objects"] {
                // Against the all-bounce truth, and the direct term against its reference.
                for term in ["total", "indirect_truth", "direct"] {
                    sane(&r[term][region]["relative_rmse"], term);
                    sane(&r[term][region]["bias"], term);
                }
                sane(&r["direct_excess"][region], "excess");
                // The one-bounce reference has no light from the ground, which the defaults
                // add to the objects' indirect term: only finite there.
                let own = r["indirect"][region]["relative_rmse"].as_f64().expect("own-model indirect");
                assert!(own.is_finite(), "own-model indirect {own}");
            }
            sane(&r["total_lower"]["bias"], "lower halves");
        }
    }
    assert_eq!(doc["summary"].as_array().unwrap().len(), 4);
    sane(&doc["summary"][0]["direct_ground_excess"]["mean"], "summary");
    // The scenes were dumped and load back; the references were cached and are reused.
    let dumped = dir.join("scenes/spheres-2.json");
    assert!(proxygi_scene::Scene::load(&dumped).is_ok(), "{}", dumped.display());
    let cached = std::fs::read_dir(dir.join("cache")).unwrap().count();
    assert_eq!(cached, 8, "two seeds per scene of the all-bounce truth and of the one-bounce reference");
    let again = run();
    assert!(again.status.success());
    assert!(!String::from_utf8_lossy(&again.stderr).contains("reference 24^2"), "the cache is reused");
    std::fs::remove_dir_all(&dir).expect("the temporary folder is removable");
}
