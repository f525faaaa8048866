//! Every `.wgsl` file of the crate parses and validates with naga (WebGPU capabilities), no
//! GPU needed.
//!
//! Most files are whole modules. Some are assembled from shared snippets the way their
//! Rust modules assemble them (`accumulate/shader.rs`, `accumulate/resolve/mod.rs`,
//! `vertex_baseline/mod.rs`): the accumulation's prelude (its `common`, `sh`, `proxy_terms`,
//! `shade`, `coarse_sample` plus `proxygi-tables`' `tables.wgsl` and `proxygi-core`'s
//! generated `product_gen.wgsl`), then the pass's snippets (`splat.wgsl` for the splats,
//! `cull.wgsl` for the passes that cull proxies, the composite and the resolve's inputs and
//! outputs for the resolve passes, the pyramid's `levels.wgsl` after the tiled or resolve pass
//! its level shaders extend), then the file. A file is validated with each of these
//! assemblies in turn and fails when none validates (or when it declares no entry point).
//! The snippets are validated as the prelude with every snippet.

use std::path::{Path, PathBuf};

const SRC: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/src");
const ACCUMULATE_PRELUDE: [&str; 7] = [
    "src/accumulate/common.wgsl",
    "src/accumulate/sh.wgsl",
    "../tables/src/tables.wgsl",
    "../core/src/product_gen.wgsl",
    "src/accumulate/proxy_terms.wgsl",
    "src/accumulate/shade.wgsl",
    "src/accumulate/coarse_sample.wgsl",
];
const SPLAT: &str = "src/accumulate/splat.wgsl";
const CULL: &str = "src/accumulate/cull.wgsl";
/// The resolve passes' snippets, in their modules' order.
const COMPOSITE: &str = "src/composite/composite.wgsl";
const RESOLVE_INPUTS: &str = "src/accumulate/resolve/inputs.wgsl";
const RESOLVE_OUTPUTS: &str = "src/accumulate/resolve/outputs.wgsl";
/// The adaptive pyramid's shared levels, and the passes its level shaders extend.
const LEVELS: &str = "src/accumulate/pyramid/levels.wgsl";
const TILED: &str = "src/accumulate/tiled/tiled.wgsl";
const RESOLVE: &str = "src/accumulate/resolve/resolve.wgsl";

fn wgsl_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let entries = std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    for entry in entries {
        let path = entry.expect("directory entry").path();
        if path.is_dir() {
            wgsl_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "wgsl") {
            out.push(path);
        }
    }
}

fn read(relative: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(relative);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn join(parts: &[&str]) -> String {
    parts.iter().map(|p| read(p)).collect::<Vec<_>>().join("\n")
}

/// Parses and validates `source`; the error text on failure.
fn validate(source: &str, needs_entry_point: bool) -> Result<(), String> {
    let module = naga::front::wgsl::parse_str(source).map_err(|e| e.emit_to_string(source))?;
    if needs_entry_point && module.entry_points.is_empty() {
        return Err("no entry point".to_owned());
    }
    naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::default())
        .validate(&module)
        .map(|_| ())
        .map_err(|e| e.emit_to_string(source))
}

/// The prelude followed by `snippets`.
fn with_prelude<'a>(snippets: &[&'a str]) -> Vec<&'a str> {
    ACCUMULATE_PRELUDE.iter().chain(snippets).copied().collect()
}

/// Validates `file` (crate-relative, `/`-separated); see the module docs.
fn check(file: &str) -> Result<(), String> {
    let snippets: [&str; 5] = [SPLAT, CULL, COMPOSITE, RESOLVE_INPUTS, RESOLVE_OUTPUTS];
    if file == LEVELS {
        return validate(&join(&with_prelude(&[LEVELS])), false)
            .map_err(|e| format!("as prelude + levels: {e}"));
    }
    if ACCUMULATE_PRELUDE.contains(&file) || snippets.contains(&file) {
        validate(&join(&with_prelude(&[SPLAT])), false).map_err(|e| format!("as prelude + splat: {e}"))?;
        let resolve = with_prelude(&[CULL, COMPOSITE, RESOLVE_INPUTS, RESOLVE_OUTPUTS]);
        return validate(&join(&resolve), false).map_err(|e| format!("as prelude + resolve snippets: {e}"));
    }
    let assemblies: [(&str, Vec<&str>); 10] = [
        ("alone", vec![]),
        ("with the prelude", with_prelude(&[])),
        ("with prelude + splat", with_prelude(&[SPLAT])),
        ("with prelude + cull", with_prelude(&[CULL])),
        ("with prelude + composite + inputs", with_prelude(&[COMPOSITE, RESOLVE_INPUTS])),
        (
            "with prelude + composite + inputs + outputs",
            with_prelude(&[COMPOSITE, RESOLVE_INPUTS, RESOLVE_OUTPUTS]),
        ),
        (
            "with prelude + composite + inputs + outputs + cull",
            with_prelude(&[COMPOSITE, RESOLVE_INPUTS, RESOLVE_OUTPUTS, CULL]),
        ),
        ("with prelude + levels", with_prelude(&[LEVELS])),
        ("with prelude + cull + tiled + levels", with_prelude(&[CULL, TILED, LEVELS])),
        (
            "with prelude + composite + inputs + outputs + resolve + levels",
            with_prelude(&[COMPOSITE, RESOLVE_INPUTS, RESOLVE_OUTPUTS, RESOLVE, LEVELS]),
        ),
    ];
    let mut errors = Vec::new();
    for (how, mut parts) in assemblies {
        parts.push(file);
        match validate(&join(&parts), true) {
            Ok(()) => return Ok(()),
            Err(err) => errors.push(format!("{how}: {err}")),
        }
    }
    Err(errors.join("\n"))
}

#[test]
fn every_wgsl_file_validates() {
    let mut files = Vec::new();
    wgsl_files(Path::new(SRC), &mut files);
    files.sort();
    assert!(files.len() >= 3, "found only {files:?}");
    let failures: Vec<String> = files
        .iter()
        .filter_map(|path| {
            let relative = path
                .strip_prefix(env!("CARGO_MANIFEST_DIR"))
                .expect("under the crate")
                .to_string_lossy()
                .replace('\\', "/")
                .trim_start_matches('/')
                .to_owned();
            check(&relative).err().map(|err| format!("{relative}:\n{err}"))
        })
        .collect();
    assert!(
        failures.is_empty(),
        "{} of {} files fail:\n{}",
        failures.len(),
        files.len(),
        failures.join("\n")
    );
    eprintln!("validated {} files", files.len());
}

/// The checker itself: a broken file fails in every assembly.
#[test]
fn a_broken_module_is_reported() {
    assert!(validate("fn f() -> f32 { return undefined_name; }", false).is_err());
    assert!(validate("fn f() -> f32 { return 1.0; }", true).is_err(), "no entry point");
    assert!(validate("@compute @workgroup_size(1) fn main() {}", true).is_ok());
}
