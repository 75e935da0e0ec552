//! A BLAS built over several poses (T-SAH): valid, a rebuild's hits at every pose once
//! refitted, and a better tree over the clip than one built for its first pose.

mod common;
use common::*;
use glam::Vec3;
use kinema_bvh::{Blas, BuildConfig, BvhError, MAX_POSES};
use proptest::prelude::*;

/// Pose `w` in [0, 1] of a mesh whose triangles fly along their own random paths (so the
/// pose-0 topology is wrong by the end and T-SAH has something to find).
fn flight(rng: &mut Prng, pos: &[Vec3], idx: &[[u32; 3]], reach: f32) -> Vec<Vec3> {
    let mut d = vec![Vec3::ZERO; pos.len()];
    for t in idx {
        let v = rng.vec(-reach, reach);
        for &i in t {
            d[i as usize] = v;
        }
    }
    d
}

fn at(pos: &[Vec3], d: &[Vec3], w: f32) -> Vec<Vec3> {
    pos.iter().zip(d).map(|(&p, &d)| p + w * d).collect()
}

fn unshared((pos, idx): (Vec<Vec3>, Vec<[u32; 3]>)) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let p: Vec<Vec3> = idx.iter().flat_map(|t| t.map(|i| pos[i as usize])).collect();
    (p, (0..idx.len() as u32).map(|t| [3 * t, 3 * t + 1, 3 * t + 2]).collect())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 8, ..ProptestConfig::default() })]
    #[test]
    fn refitted_temporal_tree_equals_rebuild(seed in any::<u32>(), n in 1usize..300, k in 1usize..6) {
        let mut rng = Prng(seed);
        let (pos, idx) = soup(&mut rng, n, 0.2);
        let d = flight(&mut rng, &pos, &idx, 1.0);
        let poses: Vec<Vec<Vec3>> = (0..k).map(|i| at(&pos, &d, i as f32 / k as f32)).collect();
        let refs: Vec<&[Vec3]> = poses.iter().map(Vec::as_slice).collect();
        let rays = rays(&mut rng, 150);
        for cfg in configs() {
            let mut blas = Blas::build_over_poses(&refs, &idx, &cfg).unwrap();
            blas.validate().unwrap();
            same_hits_as_a_rebuild(&blas, (&poses[0], &idx), &cfg, &rays, "temporal");
            for w in [0.3f32, 1.0] {
                let now = at(&pos, &d, w);
                blas.refit(&now).unwrap();
                blas.validate().unwrap();
                same_hits_as_a_rebuild(&blas, (&now, &idx), &cfg, &rays, "temporal");
            }
        }
    }
}

/// Over a clip whose triangles fly apart, the tree built over eight poses stays closer to a
/// per-pose rebuild than one built at the first pose and refitted.
#[test]
fn temporal_tree_degrades_less_over_the_clip() {
    let (pos, idx) = unshared(icosphere(3));
    let mut rng = Prng(4);
    let d = flight(&mut rng, &pos, &idx, 3.0);
    let cfg = BuildConfig::balanced();
    let samples: Vec<Vec<Vec3>> = (0..8).map(|i| at(&pos, &d, i as f32 / 7.0)).collect();
    let refs: Vec<&[Vec3]> = samples.iter().map(Vec::as_slice).collect();
    let mut temporal = Blas::build_over_poses(&refs, &idx, &cfg).unwrap();
    let mut refit = Blas::build(&pos, &idx, &cfg).unwrap();
    let (mut worst_t, mut worst_r) = (0.0f32, 0.0f32);
    for f in 0..=20 {
        let now = at(&pos, &d, f as f32 / 20.0);
        temporal.refit(&now).unwrap();
        refit.refit(&now).unwrap();
        let fresh = Blas::build(&now, &idx, &cfg).unwrap().sah_cost();
        worst_t = worst_t.max(temporal.sah_cost() / fresh);
        worst_r = worst_r.max(refit.sah_cost() / fresh);
    }
    // Measured: 11.3 against 16.5 (random flights leave no tree good everywhere).
    assert!(worst_r > 2.0 && worst_t < 0.8 * worst_r, "temporal {worst_t:.2} vs refit {worst_r:.2}");
}

#[test]
fn one_pose_is_an_ordinary_tree() {
    let (pos, idx) = grid_cube(5);
    let cfg = BuildConfig::balanced();
    let one = Blas::build_over_poses(&[&pos], &idx, &cfg).unwrap();
    one.validate().unwrap();
    let plain = Blas::build(&pos, &idx, &cfg).unwrap();
    assert!(one.sah_cost() < 1.1 * plain.sah_cost(), "{} vs {}", one.sah_cost(), plain.sah_cost());
    same_hits_as_a_rebuild(&one, (&pos, &idx), &cfg, &rays(&mut Prng(8), 200), "temporal");
}

#[test]
fn bad_poses_are_refused() {
    let (pos, idx) = icosphere(1);
    let cfg = BuildConfig::balanced();
    assert_eq!(Blas::build_over_poses(&[], &idx, &cfg).err(), Some(BvhError::NoPoses { count: 0, limit: MAX_POSES }));
    let many: Vec<&[Vec3]> = vec![&pos; MAX_POSES + 1];
    assert!(matches!(Blas::build_over_poses(&many, &idx, &cfg), Err(BvhError::NoPoses { .. })));
    let short = &pos[1..];
    assert_eq!(
        Blas::build_over_poses(&[&pos, short], &idx, &cfg).err(),
        Some(BvhError::CountMismatch { expected: pos.len(), got: pos.len() - 1 })
    );
    let mut bad = pos.clone();
    bad[2].z = f32::NAN;
    assert_eq!(Blas::build_over_poses(&[&pos, &bad], &idx, &cfg).err(), Some(BvhError::NonFinite { index: 2 }));
    let empty = Blas::build_over_poses(&[&pos, &pos], &[], &cfg).unwrap();
    empty.validate().unwrap();
    assert_eq!(empty.prim_count(), 0);
    assert!(matches!(Blas::build_over_poses(&[&pos], &[[0, 1, 999]], &cfg), Err(BvhError::IndexOutOfRange { .. })));
}

/// Building both halves of large nodes in parallel makes the same tree as one thread does.
#[test]
fn parallel_and_serial_builds_agree() {
    let (pos, idx) = unshared(icosphere(3));
    let mut rng = Prng(6);
    let d = flight(&mut rng, &pos, &idx, 2.0);
    let samples: Vec<Vec<Vec3>> = (0..5).map(|i| at(&pos, &d, i as f32 / 4.0)).collect();
    let refs: Vec<&[Vec3]> = samples.iter().map(Vec::as_slice).collect();
    let serial = BuildConfig { parallel_threshold: 0, ..BuildConfig::balanced() };
    let parallel = BuildConfig { parallel_threshold: 64, ..BuildConfig::balanced() };
    let a = Blas::build_over_poses(&refs, &idx, &serial).unwrap();
    let b = Blas::build_over_poses(&refs, &idx, &parallel).unwrap();
    a.validate().unwrap();
    b.validate().unwrap();
    assert_eq!(a.sah_cost(), b.sah_cost());
    assert_eq!(a.primitive_order(), b.primitive_order());
    same_hits_as_a_rebuild(&b, (&pos, &idx), &parallel, &rays(&mut rng, 200), "temporal");
}
