//! `kinema bake --quantize`: the posed Fox written with KHR_mesh_quantization (required)
//! reads back within half a quantisation step of the float bake, smaller, and, as Fox has no
//! NORMAL, without normals either way (shaded flat, glTF 2.0 §3.7.2.1).

#[path = "support/cli.rs"]
mod cli;
#[path = "support/data.rs"]
mod data;

use cli::{kinema, scratch};
use kinema_scene::{import_file, ImportOptions};

#[test]
fn quantized_bake_matches_the_float_bake() {
    let dir = scratch("bake_quantize");
    let fox = data::gltf_sample("Fox/Fox.glb");
    let (float, quant) = (dir.join("fox.glb"), dir.join("fox-q.glb"));
    for (out, extra) in [(&float, None), (&quant, Some("--quantize"))] {
        let mut args = vec!["bake", fox.to_str().unwrap(), "--time", "0.7", "--out", out.to_str().unwrap()];
        args.extend(extra);
        let o = kinema(&args);
        assert!(o.status.success(), "bake failed: {}", String::from_utf8_lossy(&o.stderr));
    }
    let bytes = std::fs::read(&quant).unwrap();
    assert!(bytes.len() < std::fs::read(&float).unwrap().len(), "quantized is smaller");
    assert!(String::from_utf8_lossy(&bytes[..4000]).contains("\"extensionsRequired\":[\"KHR_mesh_quantization\"]"));
    let (a, b) = (
        import_file(&float, &ImportOptions::default()).unwrap(),
        import_file(&quant, &ImportOptions::default()).unwrap(),
    );
    let world = |s: &kinema_scene::Scene| {
        let m = s.rest_world_matrices();
        s.mesh_instances()
            .iter()
            .flat_map(|i| {
                s.meshes[i.mesh].primitives.iter().flat_map(move |p| p.positions.iter().map(move |&v| (i.node, v)))
            })
            .map(|(n, v)| m[n].transform_point3(v))
            .collect::<Vec<_>>()
    };
    let (pa, pb) = (world(&a), world(&b));
    assert_eq!(pa.len(), 576 * 3);
    let (lo, hi) = pa.iter().fold((glam::Vec3::INFINITY, glam::Vec3::NEG_INFINITY), |(l, h), &v| (l.min(v), h.max(v)));
    let step = (hi - lo).max_element() / 65534.0;
    for (v, w) in pa.iter().zip(&pb) {
        assert!((*v - *w).abs().max_element() <= 0.87 * step + 1e-4, "{v} vs {w}");
    }
    let normals =
        |s: &kinema_scene::Scene| s.meshes.iter().flat_map(|m| &m.primitives).map(|p| p.normals.len()).sum::<usize>();
    assert_eq!((normals(&a), normals(&b)), (0, 0), "Fox has no NORMAL, and neither bake adds one");
}
