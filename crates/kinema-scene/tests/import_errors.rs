//! Bad input yields one clear error naming the file, the element and the problem, on one
//! line. Every bad file is made here, from a valid one-triangle glTF. (That `kinema` prints
//! these errors as one line in every subcommand is the root's `tests/robustness_cli.rs`.)

#[path = "../../../tests/support/data.rs"]
mod data;
#[path = "../../../tests/support/gltf_doc.rs"]
mod support;

use data::gltf_sample;
use kinema_scene::{import_file, ImportOptions, Problem};
use serde_json::{json, Value};
use std::path::Path;
use support::*;

/// Imports `path` expecting an error at `element` whose problem satisfies `check`, and whose
/// message is one line naming the file and the element.
fn expect_error(path: &Path, element: &str, check: impl Fn(&Problem) -> bool) {
    let err = import_file(path, &ImportOptions::default()).expect_err("import must fail");
    assert_eq!(err.element, element, "wrong element in: {err}");
    assert!(check(&err.problem), "wrong problem in: {err}");
    let text = err.to_string();
    assert!(text.contains(&path.display().to_string()), "error must name the file: {text}");
    assert!(text.contains(element), "error must name the element: {text}");
    assert_eq!(text.lines().count(), 1, "one line expected: {text}");
}

fn broken(name: &str, edit: impl FnOnce(&mut Value)) -> std::path::PathBuf {
    let dir = scratch(&format!("bad-{name}"));
    let mut doc = triangle_gltf();
    edit(&mut doc);
    write_doc(&dir, &format!("{name}.gltf"), &doc)
}

#[test]
fn the_base_file_is_valid_and_warns_about_missing_normals() {
    let path = broken("valid", |_| {});
    let scene = import_file(&path, &ImportOptions::default()).expect("valid file imports");
    assert_eq!(scene.triangle_count(), 1);
    assert_eq!(scene.clips.len(), 1);
    assert!(scene.warnings.iter().any(|w| w.contains("no NORMAL attribute; shaded flat")), "{:?}", scene.warnings);
    // glTF 2.0 §3.7.2.1: flat shading (the tracer uses the geometric normal of an empty set).
    assert!(scene.meshes[0].primitives[0].normals.is_empty());
}

/// Without NORMAL, TANGENT is ignored (glTF 2.0 §3.7.2.1), so a normal map cannot bend a
/// flat face with tangents meant for normals the file does not have.
#[test]
fn tangents_are_ignored_without_normals() {
    let path = broken("tangent-no-normal", |d| {
        let mut b = triangle_buffer();
        let at = b.len();
        b.extend_from_slice(&f32_bytes(&[1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0]));
        set_buffer(d, &b);
        let views = d["bufferViews"].as_array_mut().expect("views");
        views.push(json!({"buffer": 0, "byteOffset": at, "byteLength": 48}));
        let view = views.len() - 1;
        let accessors = d["accessors"].as_array_mut().expect("accessors");
        accessors.push(json!({"bufferView": view, "componentType": 5126, "count": 3, "type": "VEC4"}));
        let acc = accessors.len() - 1;
        d["meshes"][0]["primitives"][0]["attributes"]["TANGENT"] = json!(acc);
    });
    let scene = import_file(&path, &ImportOptions::default()).expect("imports");
    let prim = &scene.meshes[0].primitives[0];
    assert!(prim.normals.is_empty() && prim.tangents.is_empty(), "{prim:?}");
}

#[test]
fn missing_file() {
    let path = scratch("missing").join("nope.glb");
    expect_error(&path, "", |p| matches!(p, Problem::Unreadable { .. }));
}

#[test]
fn a_directory_is_unreadable() {
    let dir = scratch("dir-as-file");
    expect_error(&dir, "", |p| matches!(p, Problem::Unreadable { .. }));
}

#[test]
fn not_gltf() {
    let path = scratch("not-gltf").join("photo.glb");
    std::fs::write(&path, b"\x89PNG\r\n\x1a\n not a model").expect("write");
    expect_error(&path, "", |p| matches!(p, Problem::NotGltf { .. }));
}

#[test]
fn invalid_json() {
    let path = scratch("bad-json").join("half.gltf");
    std::fs::write(&path, br#"{"asset": {"version": "2.0"}, "nodes": ["#).expect("write");
    expect_error(&path, "", |p| matches!(p, Problem::NotGltf { .. }));
}

#[test]
fn truncated_glb() {
    let src = gltf_sample("RiggedSimple/RiggedSimple.glb");
    let bytes = std::fs::read(src).expect("test sample");
    let dir = scratch("truncated");
    for cut in [10, 100, bytes.len() / 2, bytes.len() - 1] {
        let path = dir.join(format!("cut{cut}.glb"));
        std::fs::write(&path, &bytes[..cut]).expect("write");
        expect_error(&path, "", |p| matches!(p, Problem::TruncatedGlb(_)));
    }
}

#[test]
fn buffer_shorter_than_declared() {
    let path = broken("short-buffer", |d| {
        let mut b = triangle_buffer();
        b.truncate(100);
        d["buffers"][0]["uri"] = json!(data_uri(&b));
    });
    expect_error(&path, "buffers[0]", |p| matches!(p, Problem::BufferTooShort { declared: 156, actual: 100 }));
}

#[test]
fn missing_external_buffer() {
    let path = broken("missing-bin", |d| d["buffers"][0]["uri"] = json!("gone.bin"));
    expect_error(&path, "buffers[0]", |p| matches!(p, Problem::Unreadable { what, .. } if what.contains("gone.bin")));
}

/// A `.gltf` buffer without `uri` is valid when nothing reads it (the spec allows it; it is
/// how some exporters leave a placeholder): it imports with a warning. Read by a view, it
/// is an error naming the buffer.
#[test]
fn a_buffer_without_uri_is_an_error_only_when_read() {
    let path = broken("unused-uriless-buffer", |d| {
        d["buffers"].as_array_mut().expect("buffers").push(json!({"byteLength": 64}));
    });
    let scene = import_file(&path, &ImportOptions::default()).expect("an unused uri-less buffer is fine");
    assert!(
        scene.warnings.iter().any(|w| w == "buffers[1]: no uri and no bufferView refers to it; ignored"),
        "{:?}",
        scene.warnings
    );
    assert_eq!(scene.meshes.len(), 1);
    let path = broken("used-uriless-buffer", |d| {
        d["buffers"].as_array_mut().expect("buffers").push(json!({"byteLength": 64}));
        d["bufferViews"].as_array_mut().expect("views").push(json!({"buffer": 1, "byteLength": 12}));
    });
    expect_error(&path, "buffers[1]", |p| matches!(p, Problem::InvalidReference(m) if m.contains("binary chunk")));
}

/// Integers written as `3.0` (JSON does not tell them apart; some exporters write them) are
/// read, with a warning; the scene is the same as from the file written with integers. A
/// real fraction in an integer field is still refused.
#[test]
fn integers_with_a_zero_fraction_are_read() {
    let plain = import_file(&broken("integers-plain", |_| {}), &ImportOptions::default()).expect("base file");
    let path = broken("integers-as-floats", |d| {
        d["accessors"][0]["count"] = json!(3.0);
        d["bufferViews"][0]["byteLength"] = json!(36.0);
        d["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = json!(0.0);
        d["scene"] = json!(0.0);
    });
    let scene = import_file(&path, &ImportOptions::default()).expect("1.0 is an integer");
    assert_eq!(scene.warnings[0], "JSON: integers written with a zero fraction (like 1.0) accepted");
    assert_eq!(scene.warnings[1..], plain.warnings[..]);
    assert_eq!(format!("{:?}", scene.meshes), format!("{:?}", plain.meshes));
    assert_eq!(scene.nodes.len(), plain.nodes.len());
    let path = broken("integer-with-fraction", |d| d["accessors"][0]["count"] = json!(3.5));
    let err = import_file(&path, &ImportOptions::default()).expect_err("3.5 is not an integer");
    assert!(matches!(err.problem, Problem::NotGltf { .. }), "{err}");
    assert!(err.to_string().contains("3.5"), "the error shows the value: {err}");
}

#[test]
fn accessor_out_of_range() {
    let path = broken("accessor-range", |d| d["accessors"][0]["count"] = json!(4));
    expect_error(&path, "accessors[0]", |p| matches!(p, Problem::OutOfRange(_)));
}

#[test]
fn buffer_view_out_of_range() {
    let path = broken("view-range", |d| d["bufferViews"][5]["byteLength"] = json!(480));
    expect_error(&path, "bufferViews[5]", |p| matches!(p, Problem::OutOfRange(_)));
}

#[test]
fn index_out_of_range() {
    let path = broken("index-range", |d| {
        let mut b = triangle_buffer();
        b[40..42].copy_from_slice(&7u16.to_le_bytes());
        set_buffer(d, &b);
    });
    expect_error(&path, "accessors[1]", |p| matches!(p, Problem::OutOfRange(m) if m.contains("index 7")));
}

#[test]
fn nan_position() {
    let path = broken("nan-position", |d| {
        let mut b = triangle_buffer();
        b[12..16].copy_from_slice(&f32::NAN.to_le_bytes());
        set_buffer(d, &b);
    });
    expect_error(&path, "accessors[0]", |p| matches!(p, Problem::NonFinite(m) if m.contains("POSITION")));
}

#[test]
fn infinite_transform() {
    // JSON has no NaN literal; 1e39 overflows f32 to infinity.
    let path = broken("inf-transform", |d| d["nodes"][1]["translation"] = json!([1e39, 0.0, 0.0]));
    expect_error(&path, "nodes[1]", |p| matches!(p, Problem::NonFinite(_)));
    let path = broken("inf-matrix", |d| {
        let mut m: Vec<f64> = vec![1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0];
        m[12] = -1e40;
        d["nodes"][0]["matrix"] = json!(m);
    });
    expect_error(&path, "nodes[0]", |p| matches!(p, Problem::NonFinite(_)));
}

#[test]
fn unsupported_required_extension() {
    let path = broken("basisu", |d| {
        d["extensionsUsed"] = json!(["KHR_texture_basisu"]);
        d["extensionsRequired"] = json!(["KHR_texture_basisu"]);
    });
    expect_error(
        &path,
        "extensionsRequired[0]",
        |p| matches!(p, Problem::UnsupportedExtension(e) if e == "KHR_texture_basisu"),
    );
}

#[test]
fn unknown_optional_extension_is_fine() {
    let path = broken("optional-ext", |d| d["extensionsUsed"] = json!(["EXT_something_new"]));
    import_file(&path, &ImportOptions::default()).expect("optional extensions are ignored");
}

#[test]
fn skin_joint_that_is_not_a_node() {
    let path = broken("joint-not-node", |d| d["skins"][0]["joints"] = json!([9]));
    expect_error(&path, "skins[0].joints[0]", |p| matches!(p, Problem::InvalidReference(_)));
}

#[test]
fn joint_index_beyond_the_skin() {
    let path = broken("joint-index", |d| {
        let mut b = triangle_buffer();
        b[84..86].copy_from_slice(&3u16.to_le_bytes());
        set_buffer(d, &b);
    });
    expect_error(&path, "meshes[0].primitives[0].attributes.JOINTS_0", |p| matches!(p, Problem::OutOfRange(_)));
}

#[test]
fn non_increasing_keyframe_times() {
    for (name, times) in [("equal-times", [0.5f32, 0.5]), ("decreasing-times", [1.0, 0.25])] {
        let path = broken(name, |d| {
            let mut b = triangle_buffer();
            b[44..52].copy_from_slice(&f32_bytes(&times));
            set_buffer(d, &b);
        });
        expect_error(&path, "accessors[2]", |p| matches!(p, Problem::KeyframeTimes(_)));
    }
}

#[test]
fn sampler_output_count_mismatch() {
    let path = broken("output-count", |d| d["accessors"][3]["count"] = json!(1));
    expect_error(&path, "animations[0].channels[0]", |p| {
        matches!(p, Problem::SamplerCount { inputs: 2, outputs: 1, expected: 2 })
    });
}

#[test]
fn cubic_spline_needs_three_outputs_per_key() {
    let path = broken("cubic-count", |d| d["animations"][0]["samplers"][0]["interpolation"] = json!("CUBICSPLINE"));
    expect_error(&path, "animations[0].channels[0]", |p| {
        matches!(p, Problem::SamplerCount { inputs: 2, outputs: 2, expected: 6 })
    });
}

#[test]
fn cyclic_node_graph() {
    let path = broken("cycle", |d| {
        d["scenes"][0]["nodes"] = json!([0]);
        d["nodes"][0]["children"] = json!([1]);
        d["nodes"][1]["children"] = json!([0]);
    });
    let err = import_file(&path, &ImportOptions::default()).expect_err("cycle must fail");
    assert!(matches!(err.problem, Problem::Hierarchy(_)), "{err}");
}

#[test]
fn node_with_two_parents() {
    let path = broken("two-parents", |d| {
        d["nodes"] = json!([{"mesh": 0, "children": [2]}, {"children": [2]}, {}]);
        d["skins"][0]["joints"] = json!([2]);
    });
    expect_error(&path, "nodes[2]", |p| matches!(p, Problem::Hierarchy(m) if m.contains("two parents")));
}

#[test]
fn memory_cap_refuses_before_allocating() {
    let path = broken("huge", |d| d["buffers"][0]["byteLength"] = json!(1u64 << 40));
    let opts = ImportOptions { max_bytes: 1 << 30, ..Default::default() };
    let err = kinema_scene::import_file(&path, &opts).expect_err("over the cap");
    assert_eq!(err.element, "buffers");
    assert!(matches!(err.problem, Problem::TooLarge(_)), "{err}");
}

#[test]
fn fixable_oddities_become_warnings() {
    let path = broken("oddities", |d| {
        let mut b = triangle_buffer();
        // Weights of vertex 0 sum to 0.5; rotation key 1 has length 2.
        b[108..112].copy_from_slice(&0.5f32.to_le_bytes());
        b[68..84].copy_from_slice(&f32_bytes(&[0.0, std::f32::consts::SQRT_2, 0.0, std::f32::consts::SQRT_2]));
        set_buffer(d, &b);
        d["nodes"][1]["rotation"] = json!([0.0, 0.0, 0.0, 2.0]);
    });
    let scene = import_file(&path, &ImportOptions::default()).expect("oddities are fixed");
    let w = scene.warnings.join("\n");
    assert!(w.contains("skin weights not summing to 1"), "{w}");
    assert!(w.contains("nodes[1]: rotation quaternion had length 2"), "{w}");
    assert!(w.contains("rotation keys were not unit"), "{w}");
    assert!(w.contains("no NORMAL"), "{w}");
    let prim = &scene.meshes[0].primitives[0];
    assert_eq!(prim.weights[0], [1.0, 0.0, 0.0, 0.0]);
    let kinema_scene::LocalTransform::Trs(trs) = scene.nodes[1].local else { panic!("TRS expected") };
    assert!((trs.rotation.length() - 1.0).abs() < 1e-6);
    assert!(prim.normals.iter().all(|n| (n.length() - 1.0).abs() < 1e-5));
}

#[test]
fn an_accessor_without_a_buffer_view_is_zeros_with_sparse_values_on_top() {
    // glTF 2.0: "When bufferView is undefined, the accessor MUST be initialized with zeros";
    // sparse values then replace some elements. POSITION without a view: vertex 0 stays at the
    // origin, vertices 1 and 2 come from sparse values (the same triangle as the base file).
    let path = broken("viewless", |d| {
        let mut b = triangle_buffer();
        let at = b.len();
        b.extend([1u8, 2, 0, 0]); // sparse indices (u8), padded
        b.extend(f32_bytes(&[1.0, 0.0, 0.0, 0.0, 1.0, 0.0])); // sparse values
        set_buffer(d, &b);
        d["bufferViews"].as_array_mut().expect("views").extend([
            json!({"buffer": 0, "byteOffset": at, "byteLength": 2}),
            json!({"buffer": 0, "byteOffset": at + 4, "byteLength": 24}),
        ]);
        d["accessors"][0] = json!({"componentType": 5126, "count": 3, "type": "VEC3",
            "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 0.0],
            "sparse": {"count": 2, "indices": {"bufferView": 6, "componentType": 5121}, "values": {"bufferView": 7}}});
    });
    let scene = import_file(&path, &ImportOptions::default()).expect("a view-less accessor imports");
    let p = &scene.meshes[0].primitives[0].positions;
    assert_eq!(p, &[glam::Vec3::ZERO, glam::Vec3::X, glam::Vec3::Y]);
    // Without sparse values too: all zeros (a degenerate triangle, imported).
    let path = broken("viewless-zeros", |d| {
        d["accessors"][0] =
            json!({"componentType": 5126, "count": 3, "type": "VEC3", "min": [0.0, 0.0, 0.0], "max": [0.0, 0.0, 0.0]});
    });
    let scene = import_file(&path, &ImportOptions::default()).expect("an all-zero accessor imports");
    assert!(scene.meshes[0].primitives[0].positions.iter().all(|v| *v == glam::Vec3::ZERO));
}

/// A texture whose only image comes through KHR_texture_basisu (no `source`) is valid glTF:
/// Kinema does not decode KTX2, so the material's reference to it is dropped with a warning
/// (the base colour factor alone shades), texture indices stay the file's, and nothing
/// reads the image file. The same texture with a PNG `source` as well keeps that source.
#[test]
fn a_texture_with_only_an_undecoded_source_is_ignored_with_a_warning() {
    let basisu_only = |d: &mut Value| {
        d["extensionsUsed"] = json!(["KHR_texture_basisu"]);
        d["images"] = json!([{"uri": "not-there.ktx2", "mimeType": "image/ktx2"}]);
        d["textures"] = json!([{"extensions": {"KHR_texture_basisu": {"source": 0}}}]);
        d["materials"] = json!([{"pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.25, 1.0, 1.0], "baseColorTexture": {"index": 0}},
                                 "normalTexture": {"index": 0}}]);
        d["meshes"][0]["primitives"][0]["material"] = json!(0);
    };
    let scene =
        import_file(&broken("basisu-only", basisu_only), &ImportOptions::default()).expect("valid glTF imports");
    let m = &scene.materials[0];
    assert!(m.base_color_texture.is_none() && m.normal_texture.is_none(), "{m:?}");
    assert_eq!(m.base_color.x, 0.5);
    assert_eq!(scene.textures.len(), 1, "indices stay the file's");
    let w = scene.warnings.join("\n");
    assert!(
        w.contains("materials[0].baseColorTexture: textures[0] has only an image through KHR_texture_basisu"),
        "{w}"
    );
    assert!(w.contains("materials[0].normalTexture: textures[0]"), "{w}");
    // Its extension's source must still name an image.
    let path = broken("basisu-bad-source", |d| {
        basisu_only(d);
        d["textures"][0]["extensions"]["KHR_texture_basisu"]["source"] = json!(3);
    });
    expect_error(&path, "textures[0].extensions.KHR_texture_basisu.source", |p| {
        matches!(p, Problem::InvalidReference(_))
    });
    // Neither a source nor an extension naming one: refused.
    let path = broken("no-source-at-all", |d| {
        basisu_only(d);
        d["textures"] = json!([{}]);
    });
    expect_error(&path, "textures[0]", |p| matches!(p, Problem::Invalid(m) if m.contains("has no source")));
}
