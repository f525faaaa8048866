//! Every `.wgsl` file of the crate parses and validates with naga (WebGPU capabilities), no
//! GPU needed.
//!
//! Most files are whole modules. The accumulation's files (`src/accumulate/`) are
//! assembled the way `accumulate/shader.rs` assembles them: the shared snippets (its own
//! `common`, `sh`, `proxy_terms`, `shade` plus `proxygi-tables`' `tables.wgsl` and
//! `proxygi-core`'s generated `product_gen.wgsl`), then `splat.wgsl` for the splat passes,
//! then the pass's file; the snippets themselves are validated as that prelude.

use std::path::{Path, PathBuf};

const SRC: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/src");
const ACCUMULATE_PRELUDE: [&str; 6] = [
    "src/accumulate/common.wgsl",
    "src/accumulate/sh.wgsl",
    "../tables/src/tables.wgsl",
    "../core/src/product_gen.wgsl",
    "src/accumulate/proxy_terms.wgsl",
    "src/accumulate/shade.wgsl",
];
const SPLAT: &str = "src/accumulate/splat.wgsl";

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

/// The source naga sees for `file` (crate-relative, `/`-separated), and whether it must
/// declare at least one entry point.
fn assemble(file: &str) -> (String, bool) {
    if !file.starts_with("src/accumulate/") {
        return (read(file), true);
    }
    let snippet = ACCUMULATE_PRELUDE.contains(&file) || file == SPLAT;
    let mut parts: Vec<&str> = ACCUMULATE_PRELUDE.to_vec();
    let folder = Path::new(file)
        .parent()
        .and_then(Path::file_name)
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    if folder.ends_with("_splat") || file == SPLAT {
        parts.push(SPLAT);
    }
    if !parts.contains(&file) {
        parts.push(file);
    }
    let source = parts.iter().map(|p| read(p)).collect::<Vec<_>>().join("\n");
    (source, !snippet)
}

#[test]
fn every_wgsl_file_validates() {
    let mut files = Vec::new();
    wgsl_files(Path::new(SRC), &mut files);
    files.sort();
    assert!(files.len() >= 3, "found only {files:?}");
    let mut failures = Vec::new();
    for path in &files {
        let relative = path
            .strip_prefix(env!("CARGO_MANIFEST_DIR"))
            .expect("under the crate")
            .to_string_lossy()
            .replace('\\', "/")
            .trim_start_matches('/')
            .to_owned();
        let (source, needs_entry_point) = assemble(&relative);
        let module = match naga::front::wgsl::parse_str(&source) {
            Ok(module) => module,
            Err(err) => {
                failures.push(format!("{relative}: {}", err.emit_to_string(&source)));
                continue;
            }
        };
        if needs_entry_point && module.entry_points.is_empty() {
            failures.push(format!("{relative}: no entry point"));
        }
        let mut validator = naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::default(),
        );
        if let Err(err) = validator.validate(&module) {
            failures.push(format!("{relative}: {}", err.emit_to_string(&source)));
        }
    }
    assert!(failures.is_empty(), "{} of {} files fail:\n{}", failures.len(), files.len(), failures.join("\n"));
    eprintln!("validated {} files", files.len());
}
