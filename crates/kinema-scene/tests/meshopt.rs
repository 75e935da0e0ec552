//! EXT_meshopt_compression and KHR_meshopt_compression: files as gltfpack and glTF-Transform
//! compress them import to exactly the scene that an independent decoder gives.
//!
//! The references (`*.meshopt-ref.glb`, tests/data/optimised/README.md) were decoded by
//! meshoptimizer's JavaScript decoder through glTF-Transform and written uncompressed; Kinema
//! decodes through meshoptimizer's C++ decoder. Every mode and filter gltfpack and
//! glTF-Transform write is covered: ATTRIBUTES and TRIANGLES, filters NONE, OCTAHEDRAL,
//! QUATERNION and EXPONENTIAL, both extension names, and a fallback buffer with data of its
//! own. The filters are lossy, so "the same scene" is a real check of their decoding.

#[path = "../../../tests/support/data.rs"]
mod data;

use kinema_scene::{import_file, import_slice, ImportOptions, Problem, Scene};
use serde_json::Value;
use std::path::PathBuf;

fn optimised(name: &str) -> PathBuf {
    data::repo_root().join("tests/data/optimised").join(name)
}

fn load(name: &str) -> Scene {
    let path = optimised(name);
    import_file(&path, &ImportOptions::default()).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Everything the scene holds that decoding could change, as text (`{:?}` prints each f32
/// exactly, so equal text means equal bits). Textures by size only (images are not
/// compressed by the extension, and their pixels would make the text huge).
///
/// Node transforms are compared apart, to 1e-6 ([`same_transforms`]): glTF-Transform writes
/// a node's matrix as translation, rotation and scale.
fn fingerprint(s: &Scene) -> Vec<(String, String)> {
    let textures: Vec<_> = s.textures.iter().map(|t| (t.width, t.height)).collect();
    let mut nodes = s.nodes.clone();
    for n in &mut nodes {
        n.local = kinema_scene::LocalTransform::Matrix(glam::Mat4::IDENTITY);
    }
    vec![
        ("nodes".into(), format!("{nodes:?}")),
        ("roots".into(), format!("{:?}", s.roots)),
        ("meshes".into(), format!("{:?}", s.meshes)),
        ("skins".into(), format!("{:?}", s.skins)),
        ("clips".into(), format!("{:?}", s.clips)),
        ("materials".into(), format!("{:?}", s.materials)),
        ("textures".into(), format!("{textures:?}")),
    ]
}

fn same_transforms(a: &Scene, b: &Scene) -> bool {
    a.nodes.len() == b.nodes.len()
        && a.nodes.iter().zip(&b.nodes).all(|(x, y)| x.local.matrix().abs_diff_eq(y.local.matrix(), 1e-6))
}

/// Runs of number characters, and every other character on its own.
fn tokens(s: &str) -> Vec<&str> {
    let num = |c: char| c.is_ascii_digit() || matches!(c, '.' | '-' | '+' | 'e' | 'E');
    let mut out = Vec::new();
    let mut start = 0;
    for (i, c) in s.char_indices() {
        if !num(c) {
            if start < i {
                out.push(&s[start..i]);
            }
            out.push(&s[i..i + c.len_utf8()]);
            start = i + c.len_utf8();
        }
    }
    if start < s.len() {
        out.push(&s[start..]);
    }
    out
}

/// Compares two fingerprints token by token: text exactly, numbers to within `tol`.
/// Returns how many numbers differed, and by how much at most.
fn compare(what: &str, x: &str, y: &str, tol: f64) -> (usize, f64) {
    let (a, b) = (tokens(x), tokens(y));
    assert_eq!(a.len(), b.len(), "{what}: different shapes");
    let (mut n, mut worst) = (0, 0.0f64);
    for (i, (p, q)) in a.iter().zip(&b).enumerate() {
        if p == q {
            continue;
        }
        let (Ok(u), Ok(v)) = (p.parse::<f64>(), q.parse::<f64>()) else {
            panic!("{what}: token {i} differs: {p:?} vs {q:?} (...{}...)", a[i.saturating_sub(20)..i + 1].concat());
        };
        let d = (u - v).abs();
        assert!(
            d <= tol,
            "{what}: token {i} is {u} vs {v} (off by {d}, over {tol}): ...{}",
            a[i.saturating_sub(30)..i + 1].concat()
        );
        n += 1;
        worst = worst.max(d);
    }
    (n, worst)
}

/// The compressed file imports to the reference's scene: exactly where `tol` is 0 (lossless
/// streams), else every number within `tol` (the filters are specified to one unit in the
/// last place of their integer output: 1/127 for 8-bit octahedral normals, 1/32767 for
/// quaternions; meshoptimizer's SIMD C++ and its JavaScript decoder differ by that much).
fn assert_same_scene(compressed: &str, reference: &str, tol: f64) {
    let (a, b) = (load(compressed), load(reference));
    assert!(same_transforms(&a, &b), "{compressed} vs {reference}: node transforms differ");
    assert!(a.meshes.iter().flat_map(|m| &m.primitives).any(|p| !p.positions.is_empty()), "{compressed}: has geometry");
    for ((what, x), (_, y)) in fingerprint(&a).into_iter().zip(fingerprint(&b)) {
        let (n, worst) = compare(&format!("{compressed} vs {reference}: {what}"), &x, &y, tol);
        if n > 0 {
            eprintln!("{compressed}: {what}: {n} numbers differ from the reference, by at most {worst:.3e}");
        }
    }
    let meshopt = |s: &Scene| s.warnings.iter().filter(|w| w.contains("meshopt")).cloned().collect::<Vec<_>>();
    assert!(meshopt(&a).is_empty(), "{compressed}: {:?}", a.warnings);
}

/// One unit in the last place of an 8-bit normalised integer, and a little for the
/// renormalisation of normals after it.
const ULP8: f64 = 1.05 / 127.0;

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

/// A GLB's JSON and binary chunk.
fn split(glb: &[u8]) -> (Value, Vec<u8>) {
    let u = |at: usize| u32::from_le_bytes(glb[at..at + 4].try_into().unwrap()) as usize;
    let json_len = u(12);
    let json = serde_json::from_slice(&glb[20..20 + json_len]).unwrap();
    let bin_at = 20 + json_len;
    let bin = glb[bin_at + 8..bin_at + 8 + u(bin_at)].to_vec();
    (json, bin)
}

fn join(json: &Value, bin: &[u8]) -> Vec<u8> {
    let mut j = serde_json::to_vec(json).unwrap();
    while !j.len().is_multiple_of(4) {
        j.push(b' ');
    }
    let mut b = bin.to_vec();
    while !b.len().is_multiple_of(4) {
        b.push(0);
    }
    let total = 12 + 8 + j.len() + 8 + b.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(j.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&j);
    out.extend_from_slice(&(b.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&b);
    out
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
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let (mut ok, mut refused) = (0, 0);
    for _ in 0..200 {
        let mut b = bin.clone();
        let (off, len) = ranges[next() as usize % ranges.len()];
        for _ in 0..1 + next() % 8 {
            b[off + next() as usize % len] ^= 1 << (next() % 8);
        }
        match import_slice(&join(&json, &b), "flipped.glb", None, &ImportOptions::default()) {
            Ok(_) => ok += 1,
            Err(e) => {
                assert!(!matches!(e.problem, Problem::Internal(_)), "a panic was caught: {e}");
                refused += 1;
            }
        }
    }
    eprintln!("200 corrupted files: {ok} imported (garbage data), {refused} refused with an error");
}
