//! BLAS queries against brute force over every triangle, for every builder and both tests.

mod common;
use common::*;
use kinema_bvh::{Blas, Hit, Ray, TraversalStats, TriangleTest};
use proptest::prelude::*;

fn check_soup(seed: u32, n: usize, size: f32) {
    let mut rng = Prng(seed);
    let (pos, idx) = soup(&mut rng, n, size);
    let rays = rays(&mut rng, 300);
    for cfg in configs() {
        let blas = Blas::build(&pos, &idx, &cfg).unwrap();
        blas.validate().unwrap();
        assert_eq!(blas.prim_count(), n);
        for test in [TriangleTest::Watertight, TriangleTest::MollerTrumbore] {
            for r in &rays {
                let mut a = Hit::NONE;
                let mut b = Hit::NONE;
                let found = blas.intersect(r, &mut a, test);
                brute_closest(&pos, &idx, r, test, 0, &mut b);
                assert_eq!(found, b.is_hit());
                assert_bits_eq(&a, &b, &format!("{cfg:?} {test:?} {r:?}"));
                assert_eq!(blas.occluded(r, test), brute_any(&pos, &idx, r, test), "{cfg:?} {r:?}");
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]
    #[test]
    fn random_soups_match_brute_force(seed in any::<u32>(), n in 1usize..400, size in 0.01f32..0.6) {
        check_soup(seed, n, size);
    }
}

#[test]
fn larger_soup_matches_brute_force() {
    check_soup(7, 3000, 0.05);
}

#[test]
fn empty_and_single_triangle() {
    let cfg = kinema_bvh::BuildConfig::balanced();
    let empty = Blas::build(&[], &[], &cfg).unwrap();
    empty.validate().unwrap();
    assert_eq!(empty.node_count(), 0);
    assert!(empty.bounds().is_empty());
    let r = Ray::new(glam::Vec3::Z, glam::Vec3::NEG_Z);
    let mut h = Hit::NONE;
    assert!(!empty.intersect(&r, &mut h, TriangleTest::Watertight));
    assert!(!empty.occluded(&r, TriangleTest::Watertight));
    assert_eq!(empty.sah_cost(), 0.0);

    let pos = [glam::Vec3::ZERO, glam::Vec3::X, glam::Vec3::Y];
    let one = Blas::build(&pos, &[[0, 1, 2]], &cfg).unwrap();
    one.validate().unwrap();
    let r = Ray::new(glam::Vec3::new(0.2, 0.2, 1.0), glam::Vec3::NEG_Z);
    assert!(one.intersect(&r, &mut h, TriangleTest::Watertight));
    assert_eq!((h.prim, h.inst), (0, 0));
}

#[test]
fn counters_count_and_plain_query_agrees() {
    let mut rng = Prng(3);
    let (pos, idx) = soup(&mut rng, 2000, 0.05);
    let blas = Blas::build(&pos, &idx, &kinema_bvh::BuildConfig::balanced()).unwrap();
    let mut st = TraversalStats::default();
    for r in rays(&mut rng, 200) {
        let (mut a, mut b) = (Hit::NONE, Hit::NONE);
        blas.intersect(&r, &mut a, TriangleTest::Watertight);
        blas.intersect_counted(&r, &mut b, TriangleTest::Watertight, &mut st);
        assert_eq!(a, b);
    }
    assert_eq!(st.rays, 200);
    assert!(st.nodes_visited >= 200 && st.prims_tested > 0);
    assert!(st.prims_per_ray() < 2000.0 / 4.0, "the tree prunes: {st:?}");
}

#[test]
fn exact_ties_go_to_the_smaller_primitive() {
    // The same triangle three times: every hit must report primitive 0, for every builder.
    let pos = [glam::Vec3::ZERO, glam::Vec3::X, glam::Vec3::Y];
    let idx = [[0, 1, 2]; 3];
    for cfg in configs() {
        let blas = Blas::build(&pos, &idx, &cfg).unwrap();
        let mut h = Hit::NONE;
        blas.intersect(&Ray::new(glam::Vec3::new(0.2, 0.3, 1.0), glam::Vec3::NEG_Z), &mut h, TriangleTest::Watertight);
        assert_eq!(h.prim, 0);
    }
}

#[test]
fn spheres_match_brute_force() {
    let mut rng = Prng(11);
    let spheres: Vec<(glam::Vec3, f32)> = (0..500).map(|_| (rng.vec(-1.0, 1.0), rng.range(0.0, 0.1))).collect();
    let rays = rays(&mut rng, 400);
    for cfg in configs() {
        let blas = Blas::build_spheres(&spheres, &cfg).unwrap();
        blas.validate().unwrap();
        assert!(blas.is_spheres());
        for r in &rays {
            let mut a = Hit::NONE;
            blas.intersect(r, &mut a, TriangleTest::Watertight);
            let mut b = Hit::NONE;
            for (i, &(c, rad)) in spheres.iter().enumerate() {
                if let Some((t, u, v)) = kinema_bvh::intersect_sphere(r, c, rad) {
                    if Hit::closer_than(t, 0, i as u32, &b) {
                        b = Hit { t, u, v, prim: i as u32, inst: 0 };
                    }
                }
            }
            assert_bits_eq(&a, &b, "spheres");
            assert_eq!(blas.occluded(r, TriangleTest::Watertight), b.is_hit());
        }
    }
}
