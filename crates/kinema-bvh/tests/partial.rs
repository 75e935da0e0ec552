//! Partial rebuilds against a rebuild and brute force: bit-identical hits, valid tight trees
//! after every update, the triangle budget kept, and an SAH that recovers where a plain
//! refit's keeps growing.

mod common;
use common::*;
use glam::Vec3;
use kinema_bvh::{Blas, BuildConfig, BvhError, MIN_SUBTREE};
use proptest::prelude::*;

fn check(seed: u32, mesh: (Vec<Vec3>, Vec<[u32; 3]>), frames: usize, amount: f32, budget: usize) {
    let mut rng = Prng(seed);
    let (mut pos, idx) = mesh;
    let rays = rays(&mut rng, 200);
    for cfg in configs() {
        let mut blas = Blas::build(&pos, &idx, &cfg).unwrap();
        for _ in 0..frames {
            pos = scatter_triangles(&mut rng, &pos, &idx, amount);
            let report = blas.refit_partial(&pos, budget).unwrap();
            blas.validate().unwrap();
            assert!(report.primitives <= budget, "{report:?} over a budget of {budget}");
            assert_eq!(blas.prim_count(), idx.len());
            same_hits_as_a_rebuild(&blas, (&pos, &idx), &cfg, &rays, "partial");
            // Every caller triangle reads back at its current vertices.
            for (t, tri) in idx.iter().enumerate().step_by(7) {
                assert_eq!(blas.triangle(t), Some(tri.map(|i| pos[i as usize])));
            }
        }
        assert_eq!(blas.caller_indices(), idx, "the index buffer survives the rebuilt subtrees");
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 8, ..ProptestConfig::default() })]
    #[test]
    fn partial_equals_rebuild_on_soups(seed in any::<u32>(), n in 1usize..400, budget in 0usize..500) {
        let mut rng = Prng(seed);
        check(seed, soup(&mut rng, n, 0.2), 3, 0.5, budget);
    }
}

#[test]
fn partial_equals_rebuild_on_a_sphere_blown_apart() {
    let (pos, idx) = icosphere(3);
    let idx_flat: Vec<[u32; 3]> = (0..idx.len() as u32).map(|t| [3 * t, 3 * t + 1, 3 * t + 2]).collect();
    let unshared: Vec<Vec3> = idx.iter().flat_map(|t| t.map(|i| pos[i as usize])).collect();
    check(3, (unshared, idx_flat), 4, 0.4, idx.len() / 4);
}

/// Triangles that wander and mix: with a quarter of the mesh rebuilt per update the SAH stays
/// well below a plain refit's (measured: 1.065 against 1.146 over a rebuild's after 8
/// updates), subtrees are rebuilt from the second update on, and none past the budget.
#[test]
fn partial_rebuilds_keep_the_sah_down_when_triangles_mix() {
    let (pos, idx) = icosphere(4);
    let cfg = BuildConfig::balanced();
    let mut plain = Blas::build(&pos, &idx, &cfg).unwrap();
    let mut partial = plain.clone();
    let budget = idx.len() / 4;
    let mut rng = Prng(11);
    let mut now = pos.clone();
    for frame in 0..8 {
        now = scatter_triangles(&mut rng, &now, &idx, 0.08);
        plain.refit(&now).unwrap();
        let report = partial.refit_partial(&now, budget).unwrap();
        partial.validate().unwrap();
        // The first update sets the references, so only later ones find growth.
        assert!(frame == 0 || report.subtrees > 0 && report.primitives >= MIN_SUBTREE, "{report:?}");
        assert!(report.primitives <= budget, "{report:?}");
    }
    let fresh = Blas::build(&now, &idx, &cfg).unwrap().sah_cost();
    let (p, q) = (plain.sah_cost() / fresh, partial.sah_cost() / fresh);
    assert!(p > 1.1 && q - 1.0 < 0.6 * (p - 1.0), "partial {q:.3} vs refit {p:.3} (SAH over a rebuild's)");
    assert!(partial.memory_bytes() > plain.memory_bytes(), "the binary tree and its state are counted");
}

/// A budget of the whole mesh on a mesh that only moved rigidly finds nothing to gain; a zero
/// budget rebuilds nothing. Either way the hits stay a rebuild's.
#[test]
fn nothing_is_rebuilt_without_growth_or_budget() {
    let (pos, idx) = grid_cube(6);
    let cfg = BuildConfig::fast();
    let mut blas = Blas::build(&pos, &idx, &cfg).unwrap();
    let report = blas.refit_partial(&pos, idx.len()).unwrap();
    assert_eq!((report.subtrees, report.primitives), (0, 0), "{report:?}");
    let moved: Vec<Vec3> = pos.iter().map(|&p| p + Vec3::new(3.0, -1.0, 0.5)).collect();
    let report = blas.refit_partial(&moved, idx.len()).unwrap();
    assert_eq!(report.subtrees, 0, "a translation changes no subtree's cost over its area: {report:?}");
    blas.validate().unwrap();
    let twisted: Vec<Vec3> = moved.iter().map(|&p| p + Vec3::new(0.0, p.x * p.x * 0.3, 0.0)).collect();
    assert_eq!(blas.refit_partial(&twisted, 0).unwrap().subtrees, 0);
    blas.validate().unwrap();
    same_hits_as_a_rebuild(&blas, (&twisted, &idx), &cfg, &rays(&mut Prng(2), 300), "partial");
}

#[test]
fn partial_rejects_bad_input_and_keeps_the_tree() {
    let (pos, idx) = icosphere(1);
    let mut blas = Blas::build(&pos, &idx, &BuildConfig::balanced()).unwrap();
    let (before, bytes) = (blas.bounds(), blas.memory_bytes());
    assert_eq!(
        blas.refit_partial(&pos[1..], 100),
        Err(BvhError::CountMismatch { expected: pos.len(), got: pos.len() - 1 })
    );
    let mut bad = pos.clone();
    bad[3].x = f32::NAN;
    assert_eq!(blas.refit_partial(&bad, 100), Err(BvhError::NonFinite { index: 3 }));
    assert_eq!(blas.bounds(), before);
    assert_eq!(blas.memory_bytes(), bytes, "a refused first call keeps no binary tree");
    blas.validate().unwrap();
    let mut spheres = Blas::build_spheres(&[(Vec3::ZERO, 1.0)], &BuildConfig::balanced()).unwrap();
    assert!(matches!(spheres.refit_partial(&[], 10), Err(BvhError::WrongPrimitiveKind { .. })));
    let mut empty = Blas::build(&[], &[], &BuildConfig::balanced()).unwrap();
    assert_eq!(empty.refit_partial(&[], 10).map(|r| r.subtrees), Ok(0));
    empty.validate().unwrap();
}

/// Rotations after partial rebuilds (and partial rebuilds after rotations) work on the same
/// binary tree and keep every hit.
#[test]
fn partial_and_rotate_take_turns() {
    let (pos, idx) = icosphere(3);
    let cfg = BuildConfig::balanced();
    let mut blas = Blas::build(&pos, &idx, &cfg).unwrap();
    let mut rng = Prng(5);
    let mut now = pos.clone();
    let rays = rays(&mut rng, 200);
    for k in 0..6 {
        now = scatter_triangles(&mut rng, &now, &idx, 0.1);
        if k % 2 == 0 {
            blas.refit_partial(&now, idx.len() / 3).unwrap();
        } else {
            blas.refit_rotate(&now).unwrap();
        }
        blas.validate().unwrap();
        same_hits_as_a_rebuild(&blas, (&now, &idx), &cfg, &rays, "partial and rotate");
        blas.refit(&now).unwrap();
        blas.validate().unwrap();
    }
}
