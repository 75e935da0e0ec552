//! Refit with rotations against a rebuild and brute force: bit-identical hits, valid tight
//! trees, and a lower SAH than a plain refit where the mesh's parts trade places.

mod common;
use common::*;
use glam::Vec3;
use kinema_bvh::{Blas, BuildConfig, BvhError, Hit, TriangleTest};
use proptest::prelude::*;

fn check(seed: u32, mesh: (Vec<Vec3>, Vec<[u32; 3]>), frames: usize, amount: f32) {
    let mut rng = Prng(seed);
    let (mut pos, idx) = mesh;
    let rays = rays(&mut rng, 200);
    for cfg in configs() {
        let mut rotated = Blas::build(&pos, &idx, &cfg).unwrap();
        for _ in 0..frames {
            pos = scatter_triangles(&mut rng, &pos, &idx, amount);
            rotated.refit_rotate(&pos).unwrap();
            rotated.validate().unwrap();
            let rebuilt = Blas::build(&pos, &idx, &cfg).unwrap();
            for r in &rays {
                let (mut a, mut b, mut c) = (Hit::NONE, Hit::NONE, Hit::NONE);
                rotated.intersect(r, &mut a, TriangleTest::Watertight);
                rebuilt.intersect(r, &mut b, TriangleTest::Watertight);
                brute_closest(&pos, &idx, r, TriangleTest::Watertight, 0, &mut c);
                assert_bits_eq(&a, &b, "rotate vs rebuild");
                assert_bits_eq(&a, &c, "rotate vs brute force");
                assert_eq!(
                    rotated.occluded(r, TriangleTest::Watertight),
                    rebuilt.occluded(r, TriangleTest::Watertight)
                );
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 8, ..ProptestConfig::default() })]
    #[test]
    fn rotate_equals_rebuild_on_soups(seed in any::<u32>(), n in 1usize..300) {
        let mut rng = Prng(seed);
        check(seed, soup(&mut rng, n, 0.2), 3, 0.5);
    }
}

#[test]
fn rotate_equals_rebuild_on_a_sphere_blown_apart() {
    let (pos, idx) = icosphere(3);
    let idx_flat: Vec<[u32; 3]> = (0..idx.len() as u32).map(|t| [3 * t, 3 * t + 1, 3 * t + 2]).collect();
    let unshared: Vec<Vec3> = idx.iter().flat_map(|t| t.map(|i| pos[i as usize])).collect();
    check(3, (unshared, idx_flat), 3, 0.4);
}

/// Vertices that wander and mix: rotations keep the SAH's growth over a rebuild's under
/// half a plain refit's (measured: 1.018 against 1.144).
#[test]
fn rotations_beat_plain_refit_when_triangles_mix() {
    let (pos, idx) = icosphere(4);
    let cfg = BuildConfig::balanced();
    let mut plain = Blas::build(&pos, &idx, &cfg).unwrap();
    let mut rotated = plain.clone();
    let mut rng = Prng(11);
    let mut now = pos.clone();
    let mut swaps = 0;
    for _ in 0..6 {
        now = now.iter().map(|&p| p + rng.vec(-0.3, 0.3)).collect();
        plain.refit(&now).unwrap();
        swaps += rotated.refit_rotate(&now).unwrap();
        rotated.validate().unwrap();
    }
    let fresh = Blas::build(&now, &idx, &cfg).unwrap().sah_cost();
    let (p, r) = (plain.sah_cost() / fresh, rotated.sah_cost() / fresh);
    assert!(swaps > 0, "no rotation was made");
    assert!(p > 1.1 && r - 1.0 < 0.5 * (p - 1.0), "rotate {r:.3} vs refit {p:.3} (SAH over a rebuild's)");
    assert!(rotated.memory_bytes() > plain.memory_bytes(), "the binary tree is counted");
}

#[test]
fn rotate_on_an_unmoved_mesh_keeps_every_hit() {
    let (pos, idx) = grid_cube(6);
    let cfg = BuildConfig::fast();
    let mut blas = Blas::build(&pos, &idx, &cfg).unwrap();
    let before = blas.sah_cost();
    blas.refit_rotate(&pos).unwrap();
    blas.validate().unwrap();
    let fresh = Blas::build(&pos, &idx, &cfg).unwrap();
    for r in rays(&mut Prng(2), 300) {
        let (mut a, mut b) = (Hit::NONE, Hit::NONE);
        blas.intersect(&r, &mut a, TriangleTest::Watertight);
        fresh.intersect(&r, &mut b, TriangleTest::Watertight);
        assert_bits_eq(&a, &b, "rotate at rest");
    }
    // The greedy pairing and rotations may find a slightly different tree, not a worse one
    // by much.
    assert!(blas.sah_cost() < 1.1 * before, "{} vs {before}", blas.sah_cost());
}

#[test]
fn rotate_rejects_bad_input_and_keeps_the_tree() {
    let (pos, idx) = icosphere(1);
    let mut blas = Blas::build(&pos, &idx, &BuildConfig::balanced()).unwrap();
    let before = blas.bounds();
    assert_eq!(blas.refit_rotate(&pos[1..]), Err(BvhError::CountMismatch { expected: pos.len(), got: pos.len() - 1 }));
    let mut bad = pos.clone();
    bad[3].x = f32::INFINITY;
    assert_eq!(blas.refit_rotate(&bad), Err(BvhError::NonFinite { index: 3 }));
    assert_eq!(blas.bounds(), before);
    blas.validate().unwrap();
    let mut spheres = Blas::build_spheres(&[(Vec3::ZERO, 1.0)], &BuildConfig::balanced()).unwrap();
    assert!(matches!(spheres.refit_rotate(&[]), Err(BvhError::WrongPrimitiveKind { .. })));
    let mut empty = Blas::build(&[], &[], &BuildConfig::balanced()).unwrap();
    assert_eq!(empty.refit_rotate(&[]), Ok(0));
    empty.validate().unwrap();
    let mut one = Blas::build(&pos, &idx[..1], &BuildConfig::balanced()).unwrap();
    one.refit_rotate(&pos).unwrap();
    one.validate().unwrap();
}
