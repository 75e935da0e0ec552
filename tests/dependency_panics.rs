//! Files that once panicked inside the `gltf` crate (issue #19) and their siblings: each is
//! refused with one line naming the file, the element and the problem, through the library
//! and through `kinema info`, and never through the panic net (`Problem::Internal`).

mod support;

use kinema_scene::{import_file, import_slice, ImportOptions, Problem};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use support::*;

/// The smallest file of the issue: a texture whose image has only a `mimeType`.
const ISSUE_FILE: &str = r#"{"asset":{"version":"2.0"},"textures":[{"source":0}],"images":[{"mimeType":"image/png"}]}"#;

/// Imports `path` expecting a refusal at `element` whose message contains `words`, then runs
/// `kinema info` on it expecting exit 1 and one line naming the file and the element.
fn expect_refused(path: &Path, element: &str, words: &str) {
    let err = import_file(path, &ImportOptions::default()).expect_err("import must fail");
    assert!(!matches!(err.problem, Problem::Internal(_)), "reached the panic net: {err}");
    assert_eq!(err.element, element, "wrong element in: {err}");
    assert!(err.to_string().contains(words), "expected {words:?} in: {err}");
    let out = kinema(&["info", path.to_str().expect("utf-8")]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "kinema info must exit 1: {stderr}");
    assert!(!stderr.contains("panicked") && !stderr.contains("internal error"), "panic: {stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "one line expected: {stderr}");
    assert!(stderr.contains(element) && stderr.contains(&path.display().to_string()), "{stderr}");
}

fn write(dir: &str, name: &str, doc: &Value) -> PathBuf {
    write_doc(&scratch(dir), name, doc)
}

/// A document with one texture of one image, both given as JSON.
fn with_image(image: Value, texture: Value) -> Value {
    json!({"asset": {"version": "2.0"}, "textures": [texture], "images": [image]})
}

#[test]
fn the_issue_file_is_refused_with_one_line() {
    let dir = scratch("issue-19");
    let path = dir.join("image-mime-only.gltf");
    std::fs::write(&path, ISSUE_FILE).expect("write");
    expect_refused(&path, "images[0]", "neither uri nor bufferView");
}

#[test]
fn an_image_with_a_buffer_view_and_no_mime_type_is_refused() {
    let mut doc = triangle_gltf();
    doc["images"] = json!([{"bufferView": 0}]);
    doc["textures"] = json!([{"source": 0}]);
    let path = write("image-no-mime", "view-no-mime.gltf", &doc);
    expect_refused(&path, "images[0]", "bufferView without mimeType");
}

#[test]
fn an_image_whose_buffer_view_does_not_exist_is_refused() {
    let doc = with_image(json!({"bufferView": 9, "mimeType": "image/png"}), json!({"source": 0}));
    let path = write("image-view-range", "view-range.gltf", &doc);
    expect_refused(&path, "images[0].bufferView", "bufferViews[9] does not exist");
}

#[test]
fn an_image_with_both_uri_and_buffer_view_is_refused() {
    let mut doc = triangle_gltf();
    doc["images"] = json!([{"bufferView": 0, "mimeType": "image/png", "uri": "a.png"}]);
    let path = write("image-both", "both.gltf", &doc);
    expect_refused(&path, "images[0]", "both uri and bufferView");
}

#[test]
fn a_texture_whose_source_does_not_exist_is_refused() {
    let doc = with_image(json!({"uri": "a.png"}), json!({"source": 3}));
    let path = write("texture-source-range", "source-range.gltf", &doc);
    expect_refused(&path, "textures[0].source", "images[3] does not exist");
}

#[test]
fn the_same_inside_ext_texture_webp_is_refused() {
    let webp = |source: Value| json!({"source": 0, "extensions": {"EXT_texture_webp": {"source": source}}});
    let doc = with_image(json!({"uri": "a.png"}), webp(json!(5)));
    let path = write("webp-range", "webp-range.gltf", &doc);
    expect_refused(&path, "textures[0].extensions.EXT_texture_webp.source", "images[5] does not exist");
    let doc = with_image(json!({"uri": "a.png"}), webp(json!("zero")));
    let path = write("webp-not-index", "webp-not-index.gltf", &doc);
    expect_refused(&path, "textures[0].extensions.EXT_texture_webp.source", "not an image index");
    // The extension's image itself: only a mimeType, as in the issue file.
    let doc = with_image(json!({"mimeType": "image/webp"}), webp(json!(0)));
    let path = write("webp-mime-only", "webp-mime-only.gltf", &doc);
    expect_refused(&path, "images[0]", "neither uri nor bufferView");
    let doc = with_image(json!({"uri": "a.webp"}), json!({"extensions": {"EXT_texture_webp": {}}}));
    let path = write("webp-no-source", "webp-no-source.gltf", &doc);
    expect_refused(&path, "textures[0].extensions.EXT_texture_webp.source", "missing");
}

#[test]
fn a_texture_with_no_source_at_all_is_refused() {
    let doc = with_image(json!({"uri": "a.png"}), json!({}));
    let path = write("texture-no-source", "no-source.gltf", &doc);
    expect_refused(&path, "textures[0]", "has no source");
}

/// A 2x2 lossless WebP: red, green / blue, white (opaque).
fn webp_2x2() -> Vec<u8> {
    let px = [255u8, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 255, 255, 255, 255];
    let mut out = Vec::new();
    image::codecs::webp::WebPEncoder::new_lossless(&mut out)
        .encode(&px, 2, 2, image::ExtendedColorType::Rgba8)
        .expect("encode webp");
    out
}

#[test]
fn an_ext_texture_webp_image_is_decoded_in_place_of_the_fallback() {
    let webp = webp_2x2();
    let mut doc = triangle_gltf();
    doc["images"] = json!([{"uri": "missing-fallback.png"}, {"uri": data_uri(&webp), "mimeType": "image/webp"}]);
    // With a fallback `source` (never read) and without one (valid when the extension is used).
    for texture in [
        json!({"source": 0, "extensions": {"EXT_texture_webp": {"source": 1}}}),
        json!({"extensions": {"EXT_texture_webp": {"source": 1}}}),
    ] {
        doc["textures"] = json!([texture]);
        doc["materials"] = json!([{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]);
        doc["meshes"][0]["primitives"][0]["material"] = json!(0);
        doc["extensionsUsed"] = json!(["EXT_texture_webp"]);
        doc["extensionsRequired"] = json!(["EXT_texture_webp"]);
        let bytes = serde_json::to_vec(&doc).expect("json");
        let scene = import_slice(&bytes, "webp.gltf", None, &ImportOptions::default()).expect("imports");
        let t = &scene.textures[0];
        assert_eq!((t.width, t.height), (2, 2));
        assert_eq!(&t.rgba8[..8], &[255, 0, 0, 255, 0, 255, 0, 255]);
        assert_eq!(&t.rgba8[8..], &[0, 0, 255, 255, 255, 255, 255, 255]);
    }
}

#[test]
fn a_panic_outside_the_libraries_is_one_line_and_exit_1() {
    // KINEMA_DEBUG_PANIC makes the CLI panic on purpose after parsing its arguments: the
    // binary's net must report it in one line, without the default hook's report.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_kinema"))
        .args(["info"])
        .env("KINEMA_DEBUG_PANIC", "1")
        .env_remove("RUST_BACKTRACE")
        .output()
        .expect("run kinema");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "one line expected: {stderr}");
    assert!(stderr.contains("internal error") && stderr.contains("KINEMA_DEBUG_PANIC"), "{stderr}");
    assert!(stderr.contains("panicked at src/cli/mod.rs"), "location expected: {stderr}");
    assert!(!stderr.contains("thread 'main' panicked"), "{stderr}");
}

#[test]
fn rust_backtrace_brings_the_default_report_back() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_kinema"))
        .args(["info"])
        .env("KINEMA_DEBUG_PANIC", "1")
        .env("RUST_BACKTRACE", "1")
        .output()
        .expect("run kinema");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("panicked at") && stderr.contains("stack backtrace"), "{stderr}");
}

/// The audit's finds (docs/robustness.md): a camera whose `type` names a missing object
/// (`gltf::Camera::projection` unwraps it), byteLengths whose sum overflows, empty skinning.
#[test]
fn the_audit_finds_are_refused_with_one_line() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz-regressions/import_gltf");
    let cases = [
        ("audit-camera-perspective-missing.gltf", "cameras[0].perspective", "perspective object is missing"),
        ("audit-camera-orthographic-missing.gltf", "cameras[0].orthographic", "orthographic object is missing"),
        ("audit-buffer-length-overflow.gltf", "buffers", "over the cap"),
        ("audit-joints-empty.gltf", "meshes[0].primitives[0]", "JOINTS_0 has 0 entries for 1 vertices"),
        ("audit-weights-empty.gltf", "meshes[0].primitives[0]", "WEIGHTS_0 has 0 entries for 1 vertices"),
    ];
    for (file, element, words) in cases {
        expect_refused(&dir.join(file), element, words);
    }
}

#[test]
fn a_utf8_byte_order_mark_is_tolerated() {
    let mut bytes = vec![0xEF, 0xBB, 0xBF];
    bytes.extend(serde_json::to_vec(&triangle_gltf()).expect("json"));
    let scene = import_slice(&bytes, "bom.gltf", None, &ImportOptions::default()).expect("imports with a BOM");
    assert_eq!(scene.triangle_count(), 1);
}
