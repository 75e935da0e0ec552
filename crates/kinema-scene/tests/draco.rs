//! KHR_draco_mesh_compression: files as glTF-Transform compresses them import to the scene that
//! Google's own Draco decoder gives.
//!
//! The references (`*.draco-ref.glb`, tests/data/optimised/README.md) were decoded by Draco's
//! decoder (npm `draco3dgltf`, through `gltf-transform copy`, which writes the meshes
//! uncompressed); Kinema decodes with the pure-Rust `draco-core`. Covered: the edgebreaker and
//! sequential methods, the slowest-decoding setting (valence edgebreaker), skinned meshes
//! (joints and weights as generic attributes), texture coordinates, and a primitive whose morph
//! targets stay uncompressed beside its Draco attributes.

#[path = "../../../tests/support/corrupt.rs"]
mod corrupt;
#[path = "../../../tests/support/data.rs"]
mod data;
#[path = "../../../tests/support/glb.rs"]
mod glb;
#[path = "../../../tests/support/scene_compare.rs"]
mod scene_compare;

use corrupt::{flip_bits, imports, XorShift};
use kinema_scene::{import_slice, ImportOptions, Problem};
use scene_compare::{assert_same_scene, load, optimised};

/// Draco dequantises positions, normals and texture coordinates with float arithmetic, and
/// `draco-core` follows the C++ decoder's operations: every number agrees exactly.
const FLOAT_ULPS: f64 = 0.0;

#[test]
fn edgebreaker_skinned_and_textured() {
    assert_same_scene("Fox.draco.glb", "Fox.draco-ref.glb", FLOAT_ULPS);
}

#[test]
fn sequential_method() {
    assert_same_scene("RiggedFigure-seq.draco.glb", "RiggedFigure-seq.draco-ref.glb", FLOAT_ULPS);
}

#[test]
fn slowest_encoding_and_decoding_speed() {
    assert_same_scene("BoxAnimated-speed0.draco.glb", "BoxAnimated-speed0.draco-ref.glb", FLOAT_ULPS);
}

#[test]
fn uncompressed_morph_targets_beside_draco_attributes() {
    assert_same_scene("MorphPrimitivesTest.draco.glb", "MorphPrimitivesTest.draco-ref.glb", FLOAT_ULPS);
    let s = load("MorphPrimitivesTest.draco.glb");
    assert!(s.meshes.iter().flat_map(|m| &m.primitives).any(|p| !p.targets.is_empty()), "morph targets read");
}

#[test]
fn extension_is_reported_as_read() {
    let s = load("Fox.draco.glb");
    assert!(s.extensions_used.iter().any(|e| e == "KHR_draco_mesh_compression"));
    assert_eq!(
        kinema_scene::import::extension_use("KHR_draco_mesh_compression"),
        kinema_scene::import::ExtensionUse::Read
    );
}

/// Flipped bytes anywhere in the binary chunk (which is mostly the Draco streams) decode to
/// garbage or fail, but never panic. `KINEMA_DRACO_FLIPS=N` runs N files instead of 150.
#[test]
fn corrupt_streams_never_panic() {
    let glb = std::fs::read(optimised("Fox.draco.glb")).expect("file");
    let json_len = u32::from_le_bytes(glb[12..16].try_into().expect("4 bytes")) as usize;
    let bin = 20 + json_len + 8;
    let mut rng = XorShift::new(0x2545_f491_4f6c_dd1d);
    let (mut ok, mut refused) = (0, 0);
    let runs: usize = std::env::var("KINEMA_DRACO_FLIPS").ok().and_then(|v| v.parse().ok()).unwrap_or(150);
    for _ in 0..runs {
        let mut b = glb.clone();
        let len = b.len();
        flip_bits(&mut b, bin..len, 6, &mut rng);
        if imports(&b) {
            ok += 1;
        } else {
            refused += 1;
        }
    }
    eprintln!("{runs} corrupted files: {ok} imported (garbage data), {refused} refused with an error");
}

#[test]
fn a_truncated_stream_is_an_error_naming_the_primitive() {
    let (mut json, bin) = glb::split(&std::fs::read(optimised("Fox.draco.glb")).expect("file"));
    let view = json["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]["bufferView"]
        .as_u64()
        .expect("view") as usize;
    let len = json["bufferViews"][view]["byteLength"].as_u64().expect("len");
    json["bufferViews"][view]["byteLength"] = (len / 3).into();
    let e = import_slice(&glb::join(&json, &bin), "cut.glb", None, &ImportOptions::default()).expect_err("refused");
    assert_eq!(e.element, "meshes[0].primitives[0].extensions.KHR_draco_mesh_compression", "{e}");
    assert!(e.to_string().contains("does not decode"), "{e}");
    assert!(!matches!(e.problem, Problem::Internal(_)), "{e}");
}
