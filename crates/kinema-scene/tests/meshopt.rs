//! EXT_meshopt_compression and KHR_meshopt_compression: files as gltfpack and glTF-Transform
//! compress them import to exactly the scene that an independent decoder gives.
//!
//! The references (`*.meshopt-ref.glb`, tests/data/optimised/README.md) were decoded by
//! meshoptimizer's JavaScript decoder through glTF-Transform and written uncompressed; Kinema
//! decodes through meshoptimizer's C++ decoder. Every mode and filter gltfpack and
//! glTF-Transform write is covered: ATTRIBUTES and TRIANGLES, filters NONE, OCTAHEDRAL,
//! QUATERNION and EXPONENTIAL, both extension names, and a fallback buffer with data of its
//! own. The filters are lossy, so "the same scene" is a real check of their decoding.

#[path = "../../../tests/support/corrupt.rs"]
mod corrupt;
#[path = "../../../tests/support/data.rs"]
mod data;
#[path = "../../../tests/support/glb.rs"]
mod glb;
#[path = "../../../tests/support/scene_compare.rs"]
mod scene_compare;

use corrupt::{flip_bits, imports, XorShift};
use glb::{join, split};
use kinema_scene::{import_slice, ImportOptions, Problem, Scene};
use scene_compare::{assert_same_scene, load, optimised, ULP8};
use serde_json::Value;

#[test]
fn gltfpack_ext_lossless_streams_decode_exactly() {
    // `gltfpack -c`: ATTRIBUTES (strides 4, 8, 12, 64) and TRIANGLES, no filters.
    assert_same_scene("Fox-c.meshopt.glb", "Fox-c.meshopt-ref.glb", 0.0);
}

#[test]
fn gltfpack_filters_decode_like_meshoptimizers_own_decoder() {
    // `gltfpack -cc`: OCTAHEDRAL normals, QUATERNION rotations.
    assert_same_scene("RiggedFigure-cc.meshopt.glb", "RiggedFigure-cc.meshopt-ref.glb", ULP8);
    // `-cc -vpf -vnf`: EXPONENTIAL float positions and normals, including morph target
    // deltas (an exact filter: integer arithmetic on the bits).
    assert_same_scene(
        "MorphPrimitivesTest-cc-vpf-vnf.meshopt.glb",
        "MorphPrimitivesTest-cc-vpf-vnf.meshopt-ref.glb",
        0.0,
    );
}

#[test]
fn khr_meshopt_compression_decodes() {
    // `gltfpack -cz` and `-cc -ce khr`: the Khronos extension, version 1 attribute streams.
    assert_same_scene("RiggedFigure-cz.meshopt.glb", "RiggedFigure-cz.meshopt-ref.glb", ULP8);
    assert_same_scene("BoxAnimated-cc-cekhr.meshopt.glb", "BoxAnimated-cc-cekhr.meshopt-ref.glb", ULP8);
}

#[test]
fn gltf_transform_meshopt_output_decodes() {
    // `gltf-transform meshopt`: EXPONENTIAL and QUATERNION animation outputs.
    assert_same_scene("Fox-gt.meshopt.glb", "Fox-gt.meshopt-ref.glb", 0.0);
}

#[test]
fn a_fallback_buffer_with_data_is_not_read() {
    // `gltfpack -cf`: the uncompressed data sits in Fox-cf.fallback.bin; the compressed views
    // are decoded instead (the same data as the `-c` file's).
    assert_same_scene("Fox-cf.meshopt.glb", "Fox-c.meshopt-ref.glb", 0.0);
    assert!(optimised("Fox-cf.fallback.bin").exists());
}

#[test]
fn extension_is_reported_as_read() {
    let s = load("Fox-c.meshopt.glb");
    assert!(s.extensions_used.iter().any(|e| e == "EXT_meshopt_compression"));
    assert_eq!(
        kinema_scene::import::extension_use("EXT_meshopt_compression"),
        kinema_scene::import::ExtensionUse::Read
    );
    assert_eq!(
        kinema_scene::import::extension_use("KHR_meshopt_compression"),
        kinema_scene::import::ExtensionUse::Read
    );
}

fn import_edited(edit: impl FnOnce(&mut Value, &mut Vec<u8>)) -> Result<Scene, kinema_scene::ImportError> {
    let (mut json, mut bin) = split(&std::fs::read(optimised("Fox-c.meshopt.glb")).unwrap());
    edit(&mut json, &mut bin);
    import_slice(&join(&json, &bin), "edited.glb", None, &ImportOptions::default())
}

/// The first compressed view of `mode`, and its extension object.
fn first_view<'a>(json: &'a mut Value, mode: &str) -> (usize, &'a mut Value) {
    view_where(json, |e| e["mode"] == mode)
}

/// The first compressed view whose extension object passes `pick`.
fn view_where(json: &mut Value, pick: impl Fn(&Value) -> bool) -> (usize, &mut Value) {
    let views = json["bufferViews"].as_array_mut().unwrap();
    let i = views.iter().position(|v| pick(&v["extensions"]["EXT_meshopt_compression"])).unwrap();
    (i, &mut views[i]["extensions"]["EXT_meshopt_compression"])
}

#[track_caller]
fn assert_error(r: Result<Scene, kinema_scene::ImportError>, element: &str, says: &str) {
    let e = r.expect_err("the edited file is refused");
    let text = e.to_string();
    assert!(!matches!(e.problem, Problem::Internal(_)), "a panic was caught: {text}");
    assert!(e.element.starts_with(element), "names {element}: {text}");
    assert!(text.contains(says), "says {says:?}: {text}");
}

#[test]
fn a_truncated_stream_is_an_error_naming_the_view() {
    for mode in ["ATTRIBUTES", "TRIANGLES"] {
        let mut at = 0;
        let r = import_edited(|json, _| {
            let (i, ext) = first_view(json, mode);
            at = i;
            ext["byteLength"] = Value::from(ext["byteLength"].as_u64().unwrap() / 2);
        });
        assert_error(r, &format!("bufferViews[{at}].extensions.EXT_meshopt_compression"), "does not decode");
    }
}

#[test]
fn layouts_the_specification_forbids_are_refused_before_decoding() {
    // (mode, byteStride of the view to edit, key, new value, what the error says)
    let cases: [(&str, u64, &str, Value, &str); 7] = [
        ("ATTRIBUTES", 8, "byteStride", Value::from(6), "byteStride"),
        ("ATTRIBUTES", 12, "filter", Value::from("QUATERNION"), "QUATERNION"),
        ("ATTRIBUTES", 12, "filter", Value::from("OCTAHEDRAL"), "OCTAHEDRAL"),
        ("ATTRIBUTES", 8, "filter", Value::from("COLOR"), "unknown filter"),
        ("TRIANGLES", 2, "count", Value::from(7), "count"),
        ("TRIANGLES", 2, "mode", Value::from("POINTS"), "unknown mode"),
        ("TRIANGLES", 2, "filter", Value::from("OCTAHEDRAL"), "only allowed with mode ATTRIBUTES"),
    ];
    for (mode, stride, key, value, says) in cases {
        let mut at = 0;
        let r = import_edited(|json, _| {
            let (i, ext) = view_where(json, |e| e["mode"] == mode && e["byteStride"] == stride);
            at = i;
            ext[key] = value.clone();
        });
        assert_error(r, &format!("bufferViews[{at}]"), says);
    }
}

#[test]
fn compressed_bytes_outside_their_buffer_are_an_error() {
    let r = import_edited(|json, _| {
        first_view(json, "ATTRIBUTES").1["byteOffset"] = Value::from(1u64 << 40);
    });
    assert_error(r, "bufferViews[", "out of range");
    let r = import_edited(|json, _| {
        first_view(json, "ATTRIBUTES").1["buffer"] = Value::from(9);
    });
    assert_error(r, "bufferViews[", "does not exist");
}

#[test]
fn a_fallback_buffer_read_by_a_plain_view_is_an_error() {
    let r = import_edited(|json, _| {
        let views = json["bufferViews"].as_array_mut().unwrap();
        let i = views.iter().position(|v| v["extensions"]["EXT_meshopt_compression"].is_object()).unwrap();
        views[i].as_object_mut().unwrap().remove("extensions");
    });
    assert_error(r, "buffers[1]", "fallback");
}

/// Flipped bytes inside the compressed streams decode to garbage or fail, but never panic or
/// abort (meshoptimizer's decoder is written for untrusted input; the garbage then meets
/// the importer's usual checks).
#[test]
fn corrupt_streams_never_panic() {
    let (json, bin) = split(&std::fs::read(optimised("Fox-c.meshopt.glb")).unwrap());
    let ranges: Vec<(usize, usize)> = json["bufferViews"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|v| v["extensions"].get("EXT_meshopt_compression"))
        .map(|e| (e["byteOffset"].as_u64().unwrap_or(0) as usize, e["byteLength"].as_u64().unwrap() as usize))
        .collect();
    let mut rng = XorShift::new(0x9e37_79b9_7f4a_7c15);
    let (mut ok, mut refused) = (0, 0);
    for _ in 0..200 {
        let mut b = bin.clone();
        let (off, len) = ranges[rng.below(ranges.len())];
        flip_bits(&mut b, off..off + len, 8, &mut rng);
        if imports(&join(&json, &b)) {
            ok += 1;
        } else {
            refused += 1;
        }
    }
    eprintln!("200 corrupted files: {ok} imported (garbage data), {refused} refused with an error");
}
