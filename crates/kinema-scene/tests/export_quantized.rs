//! `write_glb_with(.., quantize)` (what `kinema bake --quantize` writes): every placed vertex
//! reads back within half a quantisation step of the float export, normals within a byte's
//! step, texture coordinates within a 16-bit step; skinned meshes stay float (bit for bit);
//! the extension is required; and the Khronos validator reports 0 errors on the output.

#[path = "../../../tests/support/data.rs"]
mod data;

use glam::{Mat3, Vec3};
use kinema_scene::export::{write_glb, write_glb_with, ExportOptions};
use kinema_scene::procedural::default_scene;
use kinema_scene::{import_file, import_slice, ImportOptions, Scene};
use std::path::PathBuf;
use std::process::Command;

fn read(bytes: &[u8]) -> Scene {
    import_slice(bytes, "quantized.glb", None, &ImportOptions::default()).expect("the export imports")
}

/// Per placed primitive: world positions, world normals (unit), texture coordinates, and
/// whether its node is skinned; in instance order.
type Placed = Vec<(Vec<Vec3>, Vec<Vec3>, Vec<glam::Vec2>, bool)>;

fn placed(scene: &Scene) -> Placed {
    let world = scene.rest_world_matrices();
    let mut out = Vec::new();
    for inst in scene.mesh_instances() {
        let m = if inst.skin.is_some() { glam::Mat4::IDENTITY } else { world[inst.node] };
        let nm = Mat3::from_mat4(m).inverse().transpose();
        for p in &scene.meshes[inst.mesh].primitives {
            let pos = p.positions.iter().map(|&v| m.transform_point3(v)).collect();
            let nrm = p.normals.iter().map(|&n| (nm * n).normalize_or_zero()).collect();
            out.push((pos, nrm, p.uvs.clone(), inst.skin.is_some()));
        }
    }
    out
}

fn scenes() -> Vec<(String, Scene)> {
    let mut v = vec![("default".to_string(), default_scene())];
    for rel in ["BoxAnimated/BoxAnimated.gltf", "Fox/Fox.glb", "CesiumMan/CesiumMan.glb"] {
        v.push((rel.to_string(), import_file(&data::gltf_sample(rel), &ImportOptions::default()).expect(rel)));
    }
    v
}

#[test]
fn quantized_export_reads_back_within_a_step() {
    for (name, scene) in scenes() {
        let float = read(&write_glb(&scene));
        let bytes = write_glb_with(&scene, &ExportOptions { quantize: true });
        let quant = read(&bytes);
        let (a, b) = (placed(&float), placed(&quant));
        assert_eq!(a.len(), b.len(), "{name}: every primitive placed once");
        let size = a.iter().flat_map(|p| &p.0).fold(Vec3::ZERO, |m, v| m.max(v.abs())).max_element().max(1.0);
        let mut quantized = 0;
        for (k, (fa, fb)) in a.iter().zip(&b).enumerate() {
            assert_eq!(fa.0.len(), fb.0.len(), "{name} primitive {k}");
            if fa.3 {
                assert_eq!(fa.0, fb.0, "{name} primitive {k}: a skinned mesh stays float");
                continue;
            }
            quantized += 1;
            let box_size = fa.0.iter().fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(l, h), &v| (l.min(v), h.max(v)));
            // Half a step of 1/65534 of the (mesh's) box per axis, in world units, plus float
            // rounding of the node transform.
            let step = (box_size.1 - box_size.0).max_element() / 65534.0;
            for (v, w) in fa.0.iter().zip(&fb.0) {
                assert!((*v - *w).abs().max_element() <= 0.87 * step + 4e-6 * size, "{name} primitive {k}: {v} vs {w}");
            }
            for (n, m) in fa.1.iter().zip(&fb.1) {
                assert!((*n - *m).length() < 0.02, "{name} primitive {k}: normal {n} vs {m}");
            }
            for (t, u) in fa.2.iter().zip(&fb.2) {
                assert!((*t - *u).abs().max_element() <= 0.51 / 65535.0 + 1e-7, "{name} primitive {k}: uv {t} vs {u}");
            }
        }
        let json = String::from_utf8_lossy(&bytes[..bytes.len().min(20_000)]).into_owned();
        if quantized > 0 {
            assert!(json.contains("\"extensionsRequired\":[\"KHR_mesh_quantization\"]"), "{name}");
            assert!(bytes.len() < write_glb(&scene).len(), "{name}: quantized is smaller");
        }
    }
}

/// The Khronos glTF-Validator (npm `gltf-validator`, pinned in
/// `tests/tools/install-gltf-tools.sh`) on every quantized export: 0 errors. Skipped with a
/// notice without it, except under CI.
#[test]
fn quantized_exports_pass_the_khronos_validator() {
    let modules = match std::env::var_os("KINEMA_NODE_MODULES") {
        Some(d) if !d.is_empty() => PathBuf::from(d),
        _ => data::repo_root().join("fuzz/.tools/node_modules"),
    };
    if !modules.join("gltf-validator").is_dir() {
        data::skip(&format!("gltf-validator not in {} (run tests/tools/install-gltf-tools.sh)", modules.display()));
        return;
    }
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("export_quantized");
    std::fs::create_dir_all(&dir).expect("scratch dir");
    let mut files = Vec::new();
    for (k, (_, scene)) in scenes().iter().enumerate() {
        let path = dir.join(format!("q{k}.glb"));
        std::fs::write(&path, write_glb_with(scene, &ExportOptions { quantize: true })).expect("write");
        files.push(path);
    }
    let script = data::repo_root().join("crates/kinema-scene/tools/validate.mjs");
    let out = Command::new("node").arg(script).args(&files).env("NODE_PATH", &modules).output().expect("run node");
    let report = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "validator errors:\n{report}{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(report.matches(": 0 errors").count(), files.len(), "{report}");
}
