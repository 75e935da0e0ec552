//! Refit of the traced layout against a rebuild: bit-identical hits, valid tight trees.

mod common;
use common::*;
use glam::Vec3;
use kinema_bvh::{Blas, BuildConfig, BvhError, Hit, TriangleTest};
use proptest::prelude::*;

fn deform(rng: &mut Prng, pos: &[Vec3], amount: f32) -> Vec<Vec3> {
    let twist = rng.range(-1.0, 1.0);
    pos.iter()
        .map(|&p| {
            let a = twist * p.y;
            let (s, c) = a.sin_cos();
            Vec3::new(c * p.x - s * p.z, p.y * 1.1, s * p.x + c * p.z) + rng.vec(-amount, amount)
        })
        .collect()
}

fn check(seed: u32, mesh: (Vec<Vec3>, Vec<[u32; 3]>), frames: usize) {
    let mut rng = Prng(seed);
    let (mut pos, idx) = mesh;
    let rays = rays(&mut rng, 200);
    for cfg in configs() {
        let mut refitted = Blas::build(&pos, &idx, &cfg).unwrap();
        let mut rebuilt = refitted.clone();
        let sah0 = refitted.sah_cost();
        for _ in 0..frames {
            pos = deform(&mut rng, &pos, 0.05);
            refitted.refit(&pos).unwrap();
            refitted.validate().unwrap();
            rebuilt.rebuild(&pos, &cfg).unwrap();
            rebuilt.validate().unwrap();
            let fresh = Blas::build(&pos, &idx, &cfg).unwrap();
            assert_eq!(fresh.sah_cost(), rebuilt.sah_cost());
            for r in &rays {
                let (mut a, mut b, mut c) = (Hit::NONE, Hit::NONE, Hit::NONE);
                refitted.intersect(r, &mut a, TriangleTest::Watertight);
                rebuilt.intersect(r, &mut b, TriangleTest::Watertight);
                brute_closest(&pos, &idx, r, TriangleTest::Watertight, 0, &mut c);
                assert_bits_eq(&a, &b, "refit vs rebuild");
                assert_bits_eq(&a, &c, "refit vs brute force");
                let occ = refitted.occluded(r, TriangleTest::Watertight);
                assert_eq!(occ, rebuilt.occluded(r, TriangleTest::Watertight));
            }
        }
        assert!(sah0 > 0.0 && refitted.sah_cost() > 0.0);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 8, ..ProptestConfig::default() })]
    #[test]
    fn refit_equals_rebuild_on_soups(seed in any::<u32>(), n in 1usize..300) {
        let mut rng = Prng(seed);
        check(seed, soup(&mut rng, n, 0.2), 2);
    }
}

#[test]
fn refit_equals_rebuild_on_indexed_sphere() {
    check(5, icosphere(3), 3);
}

#[test]
fn parallel_refit_of_a_large_mesh() {
    let (pos, idx) = icosphere(5); // 20480 triangles
    let cfg = BuildConfig { parallel_threshold: 1000, ..BuildConfig::balanced() };
    let mut blas = Blas::build(&pos, &idx, &cfg).unwrap();
    let moved: Vec<Vec3> = pos.iter().map(|p| *p * Vec3::new(2.0, 0.5, 1.0) + Vec3::X).collect();
    blas.refit(&moved).unwrap();
    blas.validate().unwrap();
    let serial = {
        let mut b = Blas::build(&pos, &idx, &BuildConfig { parallel_threshold: 0, ..cfg }).unwrap();
        b.refit(&moved).unwrap();
        b
    };
    assert_eq!(blas.bounds(), serial.bounds());
    assert_eq!(blas.sah_cost(), serial.sah_cost());
}

#[test]
fn refit_rejects_bad_input_and_keeps_the_tree() {
    let (pos, idx) = icosphere(1);
    let mut blas = Blas::build(&pos, &idx, &BuildConfig::balanced()).unwrap();
    let before = blas.bounds();
    assert_eq!(blas.refit(&pos[1..]), Err(BvhError::CountMismatch { expected: pos.len(), got: pos.len() - 1 }));
    let mut bad = pos.clone();
    bad[7].y = f32::NAN;
    assert_eq!(blas.refit(&bad), Err(BvhError::NonFinite { index: 7 }));
    assert_eq!(blas.rebuild(&bad, &BuildConfig::fast()), Err(BvhError::NonFinite { index: 7 }));
    assert_eq!(blas.bounds(), before);
    blas.validate().unwrap();
    assert!(matches!(blas.refit_spheres(&[]), Err(BvhError::WrongPrimitiveKind { .. })));
}

#[test]
fn sphere_refit_equals_rebuild() {
    let mut rng = Prng(9);
    let mut s: Vec<(Vec3, f32)> = (0..300).map(|_| (rng.vec(-1.0, 1.0), rng.range(0.01, 0.1))).collect();
    let cfg = BuildConfig::balanced();
    let mut blas = Blas::build_spheres(&s, &cfg).unwrap();
    for p in &mut s {
        p.0 += rng.vec(-0.3, 0.3);
    }
    blas.refit_spheres(&s).unwrap();
    blas.validate().unwrap();
    let fresh = Blas::build_spheres(&s, &cfg).unwrap();
    for r in rays(&mut rng, 300) {
        let (mut a, mut b) = (Hit::NONE, Hit::NONE);
        blas.intersect(&r, &mut a, TriangleTest::Watertight);
        fresh.intersect(&r, &mut b, TriangleTest::Watertight);
        assert_bits_eq(&a, &b, "sphere refit");
    }
    assert!(matches!(blas.refit(&[]), Err(BvhError::WrongPrimitiveKind { .. })));
}

#[test]
fn sah_degrades_under_scrambling_refit() {
    let (pos, idx) = icosphere(3);
    let mut blas = Blas::build(&pos, &idx, &BuildConfig::balanced()).unwrap();
    let before = blas.sah_cost();
    let mut rng = Prng(1);
    let scrambled: Vec<Vec3> = pos.iter().map(|_| rng.unit()).collect();
    blas.refit(&scrambled).unwrap();
    blas.validate().unwrap();
    assert!(blas.sah_cost() > 1.5 * before, "{} vs {}", blas.sah_cost(), before);
}

/// The finite check accepts the largest finite values and subnormals, and names the first
/// non-finite vertex whichever coordinate and kind (NaN with any payload, either infinity).
#[test]
fn refit_names_the_first_non_finite_vertex() {
    let (pos, idx) = icosphere(1);
    let mut blas = Blas::build(&pos, &idx, &BuildConfig::balanced()).unwrap();
    let mut extreme = pos.clone();
    extreme[3] = Vec3::new(f32::MAX, -f32::MAX, f32::MIN_POSITIVE / 4.0);
    blas.refit(&extreme).unwrap();
    blas.validate().unwrap();
    let bad_values = [f32::NAN, -f32::NAN, f32::from_bits(0x7f80_0001), f32::INFINITY, f32::NEG_INFINITY];
    for (k, &bad) in bad_values.iter().enumerate() {
        let mut p = pos.clone();
        p[9 + k][k % 3] = bad;
        p[20][1] = f32::NAN;
        assert_eq!(blas.refit(&p), Err(BvhError::NonFinite { index: 9 + k }), "{bad:?}");
    }
}

/// The index buffer comes back in the caller's order, whatever order the BVH stores it in.
#[test]
fn caller_indices_round_trip() {
    let (pos, idx) = icosphere(2);
    for cfg in [BuildConfig::fast(), BuildConfig::balanced()] {
        let mut blas = Blas::build(&pos, &idx, &cfg).unwrap();
        assert_eq!(blas.caller_indices(), idx);
        assert_ne!(blas.primitive_order()[..idx.len()], (0..idx.len() as u32).collect::<Vec<_>>()[..]);
        blas.rebuild(&pos, &cfg).unwrap();
        assert_eq!(blas.caller_indices(), idx);
        assert_eq!(blas.fresh_rebuild().unwrap().caller_indices(), idx);
    }
}

/// `triangle(prim)` gives back the caller's triangle as last given, bit for bit, after the
/// build, a refit and a rebuild; `None` past the end and for spheres.
#[test]
fn triangle_reads_back_the_current_vertices() {
    let (pos, idx) = icosphere(2);
    let mut blas = Blas::build(&pos, &idx, &BuildConfig::balanced()).unwrap();
    let mut rng = Prng(5);
    let moved = deform(&mut rng, &pos, 0.3);
    for (step, p) in [&pos, &moved].into_iter().enumerate() {
        if step == 1 {
            blas.refit(p).unwrap();
        }
        for (t, tri) in idx.iter().enumerate() {
            let want = tri.map(|i| p[i as usize].to_array().map(f32::to_bits));
            let got = blas.triangle(t).expect("in range").map(|v| v.to_array().map(f32::to_bits));
            assert_eq!(got, want, "step {step}, triangle {t}");
        }
    }
    blas.rebuild(&pos, &BuildConfig::fast()).unwrap();
    assert_eq!(blas.triangle(3), Some(idx[3].map(|i| pos[i as usize])));
    assert_eq!(blas.triangle(idx.len()), None);
    let spheres = Blas::build_spheres(&[(Vec3::ZERO, 1.0)], &BuildConfig::balanced()).unwrap();
    assert_eq!(spheres.triangle(0), None);
}
