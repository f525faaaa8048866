//! Bad input, one case per test: each must return an error (never panic) whose Display
//! names the file and the problem.

mod common;

use std::io::Cursor;
use std::path::Path;

use common::*;
use proxygi_scene::{
    decode_exr, decode_hdr, load_environment, load_gltf_from_slice, load_obj_from_reader, parse_rig, Scene,
    SceneError,
};

fn scene_err(json: &str) -> String {
    let err = Scene::from_json_str(json, Path::new("scenes"), "bad.json").unwrap_err();
    err.to_string()
}

fn gltf_err(bytes: &[u8]) -> SceneError {
    load_gltf_from_slice(bytes, None, Path::new("bad.glb")).unwrap_err()
}

// --- missing files -------------------------------------------------------------------

#[test]
fn missing_scene_file() {
    let err = Scene::load(Path::new("/nonexistent/proxygi/missing.json")).unwrap_err();
    assert!(matches!(err, SceneError::Io { .. }));
    assert_mentions(&err.to_string(), "missing.json", &["cannot read"]);
}

#[test]
fn missing_model_referenced_by_a_scene() {
    let text = scene_err(r#"{"meshes": [{"path": "no_such_model.glb"}]}"#);
    assert_mentions(&text, "no_such_model.glb", &["cannot read"]);
}

#[test]
fn missing_environment_map() {
    let text = scene_err(r#"{"environment": {"equirect": "no_such_map.exr"}}"#);
    assert_mentions(&text, "no_such_map.exr", &["cannot read"]);
}

#[test]
fn unsupported_file_extension() {
    let err = Scene::load(Path::new("notes.txt")).unwrap_err();
    assert_mentions(&err.to_string(), "notes.txt", &["unsupported file type"]);
}

// --- scene JSON ----------------------------------------------------------------------

#[test]
fn malformed_scene_json_reports_line_and_column() {
    let err = Scene::from_json_str("{\n  \"time\": 1.0,\n}", Path::new("scenes"), "bad.json").unwrap_err();
    assert!(matches!(err, SceneError::Json { line: 3, .. }), "{err:?}");
    assert_mentions(&err.to_string(), "bad.json", &["line 3"]);
}

#[test]
fn truncated_scene_json() {
    assert_mentions(&scene_err(r#"{"spheres": [{"center": [0, 1"#), "bad.json", &["EOF"]);
}

#[test]
fn unknown_field_in_scene_json() {
    let text = scene_err(r#"{"spheres": [{"center": [0, 1, 0], "radius": 1, "colour": [1, 0, 0]}]}"#);
    assert_mentions(&text, "bad.json", &["unknown field", "colour"]);
}

#[test]
fn nan_radius_is_not_json() {
    // JSON has no NaN literal: the parser rejects it with a position.
    let text = scene_err(r#"{"spheres": [{"center": [0, 1, 0], "radius": NaN}]}"#);
    assert_mentions(&text, "bad.json", &["line 1"]);
}

#[test]
fn infinite_radius() {
    // 1e39 overflows f32 to +inf.
    let text = scene_err(r#"{"spheres": [{"center": [0, 1, 0], "radius": 1e39}]}"#);
    assert_mentions(&text, "bad.json", &["spheres[0].radius", "finite"]);
}

#[test]
fn negative_radius() {
    let text = scene_err(r#"{"spheres": [{"center": [0, 1, 0], "radius": -0.5}]}"#);
    assert_mentions(&text, "bad.json", &["spheres[0].radius", "-0.5"]);
}

#[test]
fn zero_length_plane_normal() {
    let text = scene_err(r#"{"planes": [{"point": [0, 0, 0], "normal": [0, 0, 0], "half_extent": 1}]}"#);
    assert_mentions(&text, "bad.json", &["planes[0].normal", "zero-length"]);
}

#[test]
fn zero_quaternion() {
    let text =
        scene_err(r#"{"meshes": [{"builtin": "mannequin", "transform": {"rotation_quat": [0, 0, 0, 0]}}]}"#);
    assert_mentions(&text, "bad.json", &["rotation_quat", "unit quaternion"]);
}

#[test]
fn non_unit_quaternion() {
    let text =
        scene_err(r#"{"meshes": [{"builtin": "mannequin", "transform": {"rotation_quat": [0, 0, 0, 2]}}]}"#);
    assert_mentions(&text, "bad.json", &["rotation_quat", "length 2"]);
}

#[test]
fn fifteen_sh_coefficients() {
    let coeffs = vec!["[0.1, 0.1, 0.1]"; 15].join(", ");
    let text = scene_err(&format!(r#"{{"environment": {{"sh": [{coeffs}]}}}}"#));
    assert_mentions(&text, "bad.json", &["environment.sh", "9 or 16", "got 15"]);
}

#[test]
fn two_kinds_of_environment() {
    let text = scene_err(r#"{"environment": {"sky": {}, "sh": [[1, 1, 1]]}}"#);
    assert_mentions(&text, "bad.json", &["environment", "exactly one"]);
}

#[test]
fn albedo_above_one() {
    let text = scene_err(r#"{"spheres": [{"center": [0, 1, 0], "radius": 1, "albedo": [1.5, 0, 0]}]}"#);
    assert_mentions(&text, "bad.json", &["spheres[0].albedo", "[0, 1]"]);
}

#[test]
fn camera_eye_equals_target() {
    let text = scene_err(r#"{"camera": {"eye": [1, 2, 3], "target": [1, 2, 3]}}"#);
    assert_mentions(&text, "bad.json", &["camera.target", "differ"]);
}

#[test]
fn unknown_builtin_model() {
    let text = scene_err(r#"{"meshes": [{"builtin": "robot"}]}"#);
    assert_mentions(&text, "bad.json", &["meshes[0].builtin", "robot", "mannequin"]);
}

#[test]
fn unknown_animation_name() {
    let text = scene_err(r#"{"meshes": [{"builtin": "mannequin", "animation": "Dance"}]}"#);
    assert_mentions(&text, "bad.json", &["meshes[0].animation", "Dance", "Walk"]);
}

#[test]
fn inline_proxy_on_an_unknown_joint() {
    let text = scene_err(
        r#"{"meshes": [{"builtin": "mannequin", "proxies": [{"joint": "tail", "offset": [0, 0, 0], "radius": 0.1}]}]}"#,
    );
    assert_mentions(&text, "bad.json", &["proxies[0]", "tail", "hips"]);
}

#[test]
fn inline_proxy_with_negative_radius() {
    let text = scene_err(
        r#"{"meshes": [{"builtin": "mannequin", "proxies": [{"joint": "head", "offset": [0, 0, 0], "radius": -1}]}]}"#,
    );
    assert_mentions(&text, "bad.json", &["proxies[0]", "radius"]);
}

#[test]
fn rig_file_with_negative_radius() {
    let dir = temp_dir("rig-negative");
    std::fs::write(dir.join("rig.json"), r#"{"head": [{"offset": [0, 0, 0], "radius": -0.2}]}"#).unwrap();
    let json = r#"{"meshes": [{"builtin": "mannequin", "proxies": "rig.json"}]}"#;
    let err = Scene::from_json_str(json, &dir, "scene.json").unwrap_err();
    assert_mentions(&err.to_string(), "rig.json", &["radius", "-0.2"]);
}

#[test]
fn malformed_rig_file() {
    let err = parse_rig(r#"{"head": [{"offset": [0, 0], "radius": 1}]}"#, Path::new("rig.json")).unwrap_err();
    assert_mentions(&err.to_string(), "rig.json", &["line 1"]);
}

#[test]
fn nan_and_negative_radius_edits_are_rejected() {
    let mut scene = Scene::builtin("spheres").unwrap();
    for r in [f32::NAN, f32::INFINITY, -1.0, 0.0] {
        let err = scene.set_proxy_radius(0, r).unwrap_err();
        assert_mentions(&err.to_string(), "spheres.json", &["proxy 0", "radius"]);
    }
    let err = scene.set_proxy_radius(99, 1.0).unwrap_err();
    assert_mentions(&err.to_string(), "spheres.json", &["proxy 99", "no such proxy"]);
}

// --- glTF ----------------------------------------------------------------------------

#[test]
fn truncated_glb() {
    let bytes = glb(&triangle_json(r#"{"byteLength": 44}"#, 3, ""), &triangle_bin());
    let err = gltf_err(&bytes[..bytes.len() / 2]);
    assert_mentions(&err.to_string(), "bad.glb", &["invalid glTF"]);
    let err = gltf_err(&bytes[..7]);
    assert_mentions(&err.to_string(), "bad.glb", &["truncated GLB header"]);
}

#[test]
fn malformed_gltf_json() {
    let err = gltf_err(br#"{"asset": {"version": "2.0"}, "nodes": [{"mesh": }]}"#);
    assert_mentions(&err.to_string(), "bad.glb", &["invalid glTF"]);
}

#[test]
fn gltf_referencing_a_missing_mesh() {
    let err = gltf_err(br#"{"asset": {"version": "2.0"}, "nodes": [{"mesh": 3}]}"#);
    assert_mentions(&err.to_string(), "bad.glb", &["invalid glTF", "nodes[0].mesh: mesh 3 does not exist"]);
}

#[test]
fn gltf_with_a_misspelled_accessors_key_is_an_error_naming_the_json_path() {
    // The gltf fuzz target's crash: the unknown key "accesorss" is ignored, so the file has
    // no accessors, and gltf-json's validation indexed the empty list (a panic). The index
    // check reports it before that validation runs.
    let json =
        triangle_json(&data_uri_buffer(&triangle_bin(), 44), 3, "").replace("\"accessors\"", "\"accesorss\"");
    let err = gltf_err(json.as_bytes());
    assert!(matches!(err, SceneError::Gltf { .. }), "{err:?}");
    assert_eq!(
        err.to_string(),
        "bad.glb: invalid glTF: meshes[0].primitives[0].attributes.POSITION: accessor 0 does not exist \
         (the file has 0 accessors)"
    );
}

#[test]
fn gltf_accessor_past_the_end_of_its_buffer() {
    // 1000 positions declared in a 36-byte view.
    let json = triangle_json(&data_uri_buffer(&triangle_bin(), 44), 1000, "");
    let err = gltf_err(json.as_bytes());
    assert_mentions(&err.to_string(), "bad.glb", &["POSITION", "past the end"]);
}

#[test]
fn gltf_declaring_a_100_gb_buffer() {
    let json = triangle_json(&data_uri_buffer(&triangle_bin(), 100_000_000_000), 3, "");
    let err = gltf_err(json.as_bytes());
    assert!(matches!(err, SceneError::TooLarge { .. }), "{err:?}");
    assert_mentions(&err.to_string(), "bad.glb", &["buffer 0 byteLength", "100000000000"]);
}

#[test]
fn glb_declaring_a_100_gb_buffer() {
    let bytes = glb(&triangle_json(r#"{"byteLength": 100000000000}"#, 3, ""), &triangle_bin());
    let err = gltf_err(&bytes);
    assert!(matches!(err, SceneError::TooLarge { .. }), "{err:?}");
}

#[test]
fn glb_texture_declaring_100000_by_100000_texels() {
    let png = png_header(100_000, 100_000);
    let mut bin = triangle_bin();
    let png_offset = bin.len();
    bin.extend(&png);
    let extra = r#", "images": [{"bufferView": 2, "mimeType": "image/png"}], "textures": [{"source": 0}],
 "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]"#;
    let json = triangle_json(&format!(r#"{{"byteLength": {}}}"#, bin.len()), 3, extra)
        .replace(r#"{"buffer": 0, "byteOffset": 36, "byteLength": 6}]"#, &format!(
            r#"{{"buffer": 0, "byteOffset": 36, "byteLength": 6}}, {{"buffer": 0, "byteOffset": {png_offset}, "byteLength": {}}}]"#,
            png.len()
        ))
        .replace(r#""indices": 1}"#, r#""indices": 1, "material": 0}"#);
    let err = gltf_err(&glb(&json, &bin));
    assert!(matches!(err, SceneError::TooLarge { .. }), "{err:?}");
    assert_mentions(&err.to_string(), "image 0", &["image width", "100000", "16384"]);
}

// --- OBJ -----------------------------------------------------------------------------

#[test]
fn malformed_obj() {
    let err = load_obj_from_reader(&mut Cursor::new("v 1 x 3\nf 1 2 3\n"), Path::new("bad.obj")).unwrap_err();
    assert_mentions(&err.to_string(), "bad.obj", &["invalid OBJ"]);
}

#[test]
fn truncated_obj() {
    // Cut in the middle of the face list: the last face refers to vertices never written.
    let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 4";
    let err = load_obj_from_reader(&mut Cursor::new(text), Path::new("cut.obj")).unwrap_err();
    assert_mentions(&err.to_string(), "cut.obj", &["invalid OBJ"]);
}

#[test]
fn obj_without_triangles() {
    let err =
        load_obj_from_reader(&mut Cursor::new("# nothing\nv 0 0 0\n"), Path::new("empty.obj")).unwrap_err();
    assert_mentions(&err.to_string(), "empty.obj", &["no triangles"]);
}

// --- EXR and HDR ---------------------------------------------------------------------

#[test]
fn truncated_exr() {
    let dir = temp_dir("truncated-exr");
    let bytes = small_exr(&dir, 16, 8, (1.0, 2.0, 3.0));
    let err = decode_exr(&bytes[..bytes.len() * 2 / 3], Path::new("cut.exr")).unwrap_err();
    assert_mentions(&err.to_string(), "cut.exr", &["cannot decode image"]);
}

#[test]
fn malformed_exr() {
    let mut bytes = vec![0x76, 0x2f, 0x31, 0x01, 2, 0, 0, 0];
    bytes.extend(b"channels\0chlist\0garbage garbage garbage");
    let err = decode_exr(&bytes, Path::new("bad.exr")).unwrap_err();
    assert_mentions(&err.to_string(), "bad.exr", &["cannot decode image"]);
}

#[test]
fn exr_header_declaring_100000_by_100000_texels() {
    let dir = temp_dir("huge-exr");
    let mut bytes = small_exr(&dir, 16, 8, (1.0, 1.0, 1.0));
    // Patch the data window (box2i: xMin, yMin, xMax, yMax) to 100000 x 100000.
    let key = b"dataWindow\0box2i\0";
    let at = bytes.windows(key.len()).position(|w| w == key).unwrap() + key.len() + 4;
    bytes[at + 8..at + 12].copy_from_slice(&99_999i32.to_le_bytes());
    bytes[at + 12..at + 16].copy_from_slice(&99_999i32.to_le_bytes());
    let err = decode_exr(&bytes, Path::new("huge.exr")).unwrap_err();
    assert!(matches!(err, SceneError::TooLarge { .. }), "{err:?}");
    assert_mentions(&err.to_string(), "huge.exr", &["image width", "100000"]);
}

#[test]
fn exr_header_declaring_16384_by_16384_texels() {
    // Each side is within MAX_IMAGE_SIDE, the whole (3 GiB of f32 RGB) is not: the decoder
    // would allocate it before finding the pixels missing (found by the env_image fuzzer).
    let dir = temp_dir("huge-square-exr");
    let mut bytes = small_exr(&dir, 16, 8, (1.0, 1.0, 1.0));
    let key = b"dataWindow\0box2i\0";
    let at = bytes.windows(key.len()).position(|w| w == key).unwrap() + key.len() + 4;
    bytes[at + 8..at + 12].copy_from_slice(&16_383i32.to_le_bytes());
    bytes[at + 12..at + 16].copy_from_slice(&16_383i32.to_le_bytes());
    let err = decode_exr(&bytes, Path::new("square.exr")).unwrap_err();
    assert!(matches!(err, SceneError::TooLarge { .. }), "{err:?}");
    assert_mentions(&err.to_string(), "square.exr", &["image texel count", "268435456", "33554432"]);
}

#[test]
fn truncated_hdr() {
    let bytes = small_hdr(32, 16);
    let err = decode_hdr(&bytes[..bytes.len() / 2], Path::new("cut.hdr")).unwrap_err();
    assert_mentions(&err.to_string(), "cut.hdr", &["cannot decode image"]);
}

#[test]
fn malformed_hdr() {
    let err =
        decode_hdr(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y nonsense\n", Path::new("bad.hdr")).unwrap_err();
    assert_mentions(&err.to_string(), "bad.hdr", &["cannot decode image"]);
}

#[test]
fn hdr_header_declaring_100000_by_100000_texels() {
    let dir = temp_dir("huge-hdr");
    let path = dir.join("huge.hdr");
    std::fs::write(&path, b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 100000 +X 100000\n\x02\x02").unwrap();
    let err = load_environment(&path, 1.0, 0.0).unwrap_err();
    assert!(matches!(err, SceneError::TooLarge { .. }), "{err:?}");
    assert_mentions(&err.to_string(), "huge.hdr", &["image width", "100000", "16384"]);
}

#[test]
fn hdr_header_declaring_16384_by_16384_texels() {
    let bytes = b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 16384 +X 16384\n\x02\x02";
    let err = decode_hdr(bytes, Path::new("square.hdr")).unwrap_err();
    assert!(matches!(err, SceneError::TooLarge { .. }), "{err:?}");
    assert_mentions(&err.to_string(), "square.hdr", &["image texel count", "268435456"]);
}

#[test]
fn environment_with_negative_intensity() {
    let dir = temp_dir("negative-intensity");
    std::fs::write(dir.join("env.hdr"), small_hdr(8, 4)).unwrap();
    let json = r#"{"environment": {"equirect": "env.hdr", "intensity": -1}}"#;
    let err = Scene::from_json_str(json, &dir, "scene.json").unwrap_err();
    assert_mentions(&err.to_string(), "scene.json", &["environment.intensity", "-1"]);
}
