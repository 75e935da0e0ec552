//! The body of the `bvh` fuzz target, shared with its regression test
//! (`fuzz/fuzz_targets/bvh.rs` and `tests/fuzz_regressions.rs` include this
//! file), so a replayed crasher runs exactly what the fuzzer ran.

use glam::{Affine3A, Vec3};
use kinema_bvh::{Blas, BuildConfig, Hit, Instance, Ray, Tlas, TriangleTest, VertexPrecision};

fn floats(data: &[u8]) -> Vec<f32> {
    data.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect()
}

/// Builds, refits and traverses BLAS and TLAS from arbitrary bytes: byte 0
/// picks the preset, the TLAS builder and the vertex precision, byte 1 the geometry length; the rest are rays and
/// instance transforms. Panics only on a broken invariant.
pub fn exercise(data: &[u8]) {
    if data.len() < 8 {
        return;
    }
    let config = match data[0] % 3 {
        0 => BuildConfig::fast(),
        1 => BuildConfig::balanced(),
        _ => BuildConfig::high(),
    };
    // Every fourth input snaps the vertices to a 16-bit grid (huge boxes fall back to f32).
    let vertices = if (data[0] / 6) & 3 == 0 { VertexPrecision::Grid16 } else { VertexPrecision::Exact };
    let config = BuildConfig { vertices, ..config };
    let split = (data[1] as usize * 4).min(data.len() - 2) + 2;
    let (geometry, rays) = (floats(&data[2..split]), floats(&data[split..]));
    let positions: Vec<Vec3> = geometry.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])).collect();
    let indices: Vec<[u32; 3]> = (0..positions.len() as u32 / 3).map(|t| [3 * t, 3 * t + 1, 3 * t + 2]).collect();
    let Ok(mut blas) = Blas::build(&positions, &indices, &config) else { return };
    assert!(blas.validate().is_ok(), "{:?}", blas.validate());
    let moved: Vec<Vec3> = positions.iter().rev().copied().collect();
    if blas.refit(&moved).is_ok() {
        assert!(blas.validate().is_ok(), "after refit: {:?}", blas.validate());
    }
    let blases = vec![blas];
    let instances: Vec<Instance> = rays
        .chunks_exact(12)
        .take(4)
        .map(|c| Instance::new(0, Affine3A::from_cols_array(&c.try_into().unwrap_or([0.0; 12]))))
        .chain(std::iter::once(Instance::new(0, Affine3A::IDENTITY)))
        .collect();
    let mut tlas = Tlas::build(&instances, &blases);
    assert!(tlas.validate(&blases, &instances).is_ok(), "{:?}", tlas.validate(&blases, &instances));
    // In place, with the other builder every second input: the same checks must hold.
    let builder = if (data[0] / 3) & 1 == 0 { Tlas::DEFAULT_BUILDER } else { kinema_bvh::Builder::Lbvh };
    tlas.rebuild(&instances, &[blases[0].bounds()], builder);
    assert!(tlas.validate(&blases, &instances).is_ok(), "rebuilt: {:?}", tlas.validate(&blases, &instances));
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
