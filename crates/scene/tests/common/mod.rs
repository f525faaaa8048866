//! Helpers shared by the integration tests: temporary folders and small handcrafted files.

#![allow(dead_code)] // Each test binary uses a different subset.

use std::path::{Path, PathBuf};

/// A fresh, empty folder under the system temp dir, unique to this process and `name`.
pub fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("proxygi-scene-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The repository's `tests/data/` folder: the small shipped test set (its SOURCES.md).
pub fn test_data_dir() -> PathBuf {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/data")).to_path_buf()
}

/// The environment variable naming the full data set's folder (with SOURCES.md); `.ci/run`
/// sets it when `../shared/data` exists beside the repository.
pub const EXTENDED_DATA_VAR: &str = "PROXYGI_EXTENDED_DATA";

/// The full data set named by [`EXTENDED_DATA_VAR`], or `None` when the variable is unset:
/// then this test binary says once, on the terminal, that the extended tests did not run.
/// Panics when the variable names a folder without SOURCES.md.
pub fn extended_data_dir() -> Option<PathBuf> {
    static NOTICE: std::sync::Once = std::sync::Once::new();
    let Some(dir) = std::env::var_os(EXTENDED_DATA_VAR) else {
        NOTICE.call_once(|| {
            // Straight to stderr: the test harness captures eprintln! of passing tests.
            use std::io::Write as _;
            let _ = writeln!(
                std::io::stderr(),
                "note: the extended data set was not run: set {EXTENDED_DATA_VAR} to the full data \
                 folder (.ci/run sets it when ../shared/data exists)"
            );
        });
        return None;
    };
    let dir = PathBuf::from(dir);
    assert!(
        dir.join("SOURCES.md").is_file(),
        "{EXTENDED_DATA_VAR}={} is not the data set: it has no SOURCES.md",
        dir.display()
    );
    Some(dir)
}

/// The repository's `assets/` folder.
pub fn assets_dir() -> PathBuf {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets")).to_path_buf()
}

/// Little-endian bytes of one triangle: 3 positions (VEC3 f32), then indices 0, 1, 2 (u16)
/// padded to 4 bytes. 44 bytes.
pub fn triangle_bin() -> Vec<u8> {
    let mut bin = Vec::new();
    for v in [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] {
        for c in v {
            bin.extend(c.to_le_bytes());
        }
    }
    for i in [0u16, 1, 2, 0] {
        bin.extend(i.to_le_bytes());
    }
    bin
}

/// glTF JSON for [`triangle_bin`], with `buffer` as the buffers array entry and
/// `extra` spliced into the top-level object (e.g. `, "images": [...]`).
pub fn triangle_json(buffer: &str, position_count: usize, extra: &str) -> String {
    format!(
        r#"{{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": [0]}}], "nodes": [{{"mesh": 0}}],
 "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}, "indices": 1}}]}}],
 "accessors": [
  {{"bufferView": 0, "componentType": 5126, "count": {position_count}, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}},
  {{"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}}],
 "bufferViews": [{{"buffer": 0, "byteOffset": 0, "byteLength": 36}}, {{"buffer": 0, "byteOffset": 36, "byteLength": 6}}],
 "buffers": [{buffer}]{extra}}}"#
    )
}

/// A data-URI buffer entry holding `bin`, declaring `byte_length` bytes.
pub fn data_uri_buffer(bin: &[u8], byte_length: u64) -> String {
    format!(
        r#"{{"byteLength": {byte_length}, "uri": "data:application/octet-stream;base64,{}"}}"#,
        base64::encode(bin)
    )
}

/// A GLB container of `json` and `bin`.
pub fn glb(json: &str, bin: &[u8]) -> Vec<u8> {
    let mut json = json.as_bytes().to_vec();
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    let mut bin = bin.to_vec();
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut out = Vec::new();
    out.extend(b"glTF");
    out.extend(2u32.to_le_bytes());
    out.extend((total as u32).to_le_bytes());
    out.extend((json.len() as u32).to_le_bytes());
    out.extend(b"JSON");
    out.extend(&json);
    out.extend((bin.len() as u32).to_le_bytes());
    out.extend(b"BIN\0");
    out.extend(&bin);
    out
}

/// CRC-32 (IEEE 802.3, as PNG uses), bitwise.
pub fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = 0xffff_ffffu32;
    for &b in bytes {
        crc ^= u32::from(b);
        for _ in 0..8 {
            crc = if crc & 1 != 0 { (crc >> 1) ^ 0xedb8_8320 } else { crc >> 1 };
        }
    }
    !crc
}

/// The signature and IHDR chunk of a PNG declaring `width` x `height` RGBA8 texels, then an
/// empty IDAT and IEND: a header that promises far more than it holds.
pub fn png_header(width: u32, height: u32) -> Vec<u8> {
    let mut out = vec![0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a];
    let mut chunk = |kind: &[u8; 4], data: &[u8]| {
        out.extend((data.len() as u32).to_be_bytes());
        let mut body = kind.to_vec();
        body.extend(data);
        out.extend(&body);
        out.extend(crc32(&body).to_be_bytes());
    };
    let mut ihdr = Vec::new();
    ihdr.extend(width.to_be_bytes());
    ihdr.extend(height.to_be_bytes());
    ihdr.extend([8, 6, 0, 0, 0]);
    chunk(b"IHDR", &ihdr);
    chunk(b"IDAT", &[]);
    chunk(b"IEND", &[]);
    out
}

/// A small valid RGB float EXR (ZIP compressed by the exr crate's default), as bytes.
pub fn small_exr(dir: &Path, width: usize, height: usize, color: (f32, f32, f32)) -> Vec<u8> {
    let path = dir.join(format!("constant-{width}x{height}.exr"));
    exr::prelude::write_rgb_file(&path, width, height, |_, _| color).unwrap();
    std::fs::read(&path).unwrap()
}

/// A small valid Radiance HDR, as bytes.
pub fn small_hdr(width: usize, height: usize) -> Vec<u8> {
    let pixels: Vec<image::Rgb<f32>> =
        (0..width * height).map(|i| image::Rgb([0.5 + (i % 7) as f32, 1.0, 2.0])).collect();
    let mut out = Vec::new();
    image::codecs::hdr::HdrEncoder::new(&mut out).encode(&pixels, width, height).unwrap();
    out
}

/// Asserts that `text` (an error's Display) mentions `file` and every one of `words`.
pub fn assert_mentions(text: &str, file: &str, words: &[&str]) {
    assert!(text.contains(file), "error does not name {file:?}: {text}");
    for w in words {
        assert!(text.to_lowercase().contains(&w.to_lowercase()), "error does not mention {w:?}: {text}");
    }
}
