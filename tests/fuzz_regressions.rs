//! Every input that once crashed a fuzz target, replayed: each must import
//! (or fail) without a panic. Files live in tests/fuzz-regressions/TARGET/.

use glam::{Affine3A, Vec3};
use kinema_bvh::{Blas, BuildConfig, Hit, Instance, Ray, Tlas, TriangleTest};
use kinema_scene::{import_slice, ImportOptions};
use std::path::Path;

fn inputs(target: &str) -> Vec<(String, Vec<u8>)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz-regressions").join(target);
    let mut out: Vec<(String, Vec<u8>)> = std::fs::read_dir(&dir)
        .map(|d| d.filter_map(Result::ok).map(|e| e.path()).collect::<Vec<_>>())
        .unwrap_or_default()
        .into_iter()
        .filter_map(|p| Some((p.file_name()?.to_string_lossy().into_owned(), std::fs::read(&p).ok()?)))
        .collect();
    out.sort();
    out
}

#[test]
fn import_crashers_no_longer_panic() {
    let cases = inputs("import_gltf");
    assert!(!cases.is_empty(), "regression inputs missing");
    for (name, bytes) in cases {
        let result =
            std::panic::catch_unwind(|| import_slice(&bytes, &name, None, &ImportOptions::default()).map(|_| ()));
        assert!(result.is_ok(), "{name} panics the importer");
    }
}

fn floats(data: &[u8]) -> Vec<f32> {
    data.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect()
}

/// The `bvh` fuzz target's body (fuzz/fuzz_targets/bvh.rs), replayed.
fn exercise_bvh(data: &[u8]) {
    if data.len() < 8 {
        return;
    }
    let config = [BuildConfig::fast(), BuildConfig::balanced(), BuildConfig::high()][data[0] as usize % 3].clone();
    let split = (data[1] as usize * 4).min(data.len() - 2) + 2;
    let (geometry, rays) = (floats(&data[2..split]), floats(&data[split..]));
    let positions: Vec<Vec3> = geometry.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])).collect();
    let indices: Vec<[u32; 3]> = (0..positions.len() as u32 / 3).map(|t| [3 * t, 3 * t + 1, 3 * t + 2]).collect();
    let Ok(mut blas) = Blas::build(&positions, &indices, &config) else { return };
    assert!(blas.validate().is_ok());
    let moved: Vec<Vec3> = positions.iter().rev().copied().collect();
    if blas.refit(&moved).is_ok() {
        assert!(blas.validate().is_ok());
    }
    let blases = vec![blas];
    let instances: Vec<Instance> = rays
        .chunks_exact(12)
        .take(4)
        .map(|c| Instance::new(0, Affine3A::from_cols_array(&c.try_into().unwrap_or([0.0; 12]))))
        .chain(std::iter::once(Instance::new(0, Affine3A::IDENTITY)))
        .collect();
    let tlas = Tlas::build(&instances, &blases);
    for r in rays.chunks_exact(8).take(64) {
        let ray = Ray { origin: Vec3::new(r[0], r[1], r[2]), dir: Vec3::new(r[3], r[4], r[5]), tmin: r[6], tmax: r[7] };
        for test in [TriangleTest::Watertight, TriangleTest::MollerTrumbore] {
            let mut hit = Hit::NONE;
            if blases[0].intersect(&ray, &mut hit, test) {
                assert!(hit.t.is_finite() && hit.t <= ray.tmax, "{hit:?}");
            }
            let _ = blases[0].occluded(&ray, test);
            let mut hit = Hit::NONE;
            let _ = tlas.intersect(&blases, &ray, !0, test, &mut hit);
            let _ = tlas.occluded(&blases, &ray, !0, test);
        }
    }
}

#[test]
fn bvh_crashers_no_longer_panic() {
    let cases = inputs("bvh");
    assert!(!cases.is_empty(), "regression inputs missing");
    for (name, bytes) in cases {
        assert!(std::panic::catch_unwind(|| exercise_bvh(&bytes)).is_ok(), "{name} panics the BVH");
    }
}
