//! Extreme inputs: far from the origin, tiny and huge scales, axis-parallel rays, NaN.

mod common;
use common::*;
use glam::Vec3;
use kinema_bvh::{Blas, BuildConfig, BvhError, Hit, Ray, TriangleTest};

/// Soup transformed by `p * scale + offset`, rays aimed at triangle centroids from nearby;
/// BVH must equal brute force bit for bit and hit nearly every centroid.
fn check(scale: f32, offset: Vec3) {
    let mut rng = Prng(17);
    let (pos0, idx) = soup(&mut rng, 500, 0.2);
    let pos: Vec<Vec3> = pos0.iter().map(|&p| p * scale + offset).collect();
    for cfg in configs() {
        let blas = Blas::build(&pos, &idx, &cfg).unwrap();
        blas.validate().unwrap();
        let (mut hits, mut total) = (0, 0);
        for (k, t) in idx.iter().enumerate() {
            let c = (pos[t[0] as usize] + pos[t[1] as usize] + pos[t[2] as usize]) / 3.0;
            let eye = offset + rng.unit() * 3.0 * scale;
            let r = Ray::new(eye, c - eye);
            let (mut a, mut b) = (Hit::NONE, Hit::NONE);
            blas.intersect(&r, &mut a, TriangleTest::Watertight);
            brute_closest(&pos, &idx, &r, TriangleTest::Watertight, 0, &mut b);
            assert_bits_eq(&a, &b, &format!("scale {scale} offset {offset}"));
            assert_eq!(blas.occluded(&r, TriangleTest::Watertight), b.is_hit());
            if k % 17 > 1 {
                total += 1;
                hits += a.is_hit() as usize;
            }
        }
        assert!(hits * 10 >= total * 9, "{hits} of {total} centroid rays hit");
    }
}

#[test]
fn translated_far_from_origin() {
    for off in [1e5f32, 1e6, 1e7] {
        check(off * 1e-3, Vec3::new(off, -off, 0.5 * off));
    }
}

#[test]
fn tiny_and_huge_scales() {
    check(1e-6, Vec3::ZERO);
    check(1e6, Vec3::ZERO);
}

#[test]
fn axis_parallel_rays_and_flat_boxes() {
    // A flat axis-aligned quad grid in z = 0 (every box has zero thickness in z).
    let (cube, idx) = grid_cube(4);
    let flat: Vec<Vec3> = cube.iter().map(|p| Vec3::new(p.x, p.y, 0.0)).collect();
    for pos in [&cube, &flat] {
        let blas = Blas::build(pos, &idx, &BuildConfig::balanced()).unwrap();
        blas.validate().unwrap();
        let mut rng = Prng(4);
        for _ in 0..2000 {
            let o = Vec3::new(
                (rng.range(-6.0, 6.0)).round() * 0.25,
                (rng.range(-6.0, 6.0)).round() * 0.25,
                (rng.range(-6.0, 6.0)).round() * 0.25,
            );
            let axis = rng.u32() % 3;
            let mut d = Vec3::ZERO;
            d[axis as usize] = if rng.f() < 0.5 { -1.0 } else { 1.0 };
            if rng.f() < 0.2 {
                d = d * -0.0 + d; // keep; exercise -0.0 components below
                d[((axis + 1) % 3) as usize] = -0.0;
            }
            let r = Ray::new(o, d);
            let (mut a, mut b) = (Hit::NONE, Hit::NONE);
            blas.intersect(&r, &mut a, TriangleTest::Watertight);
            brute_closest(pos, &idx, &r, TriangleTest::Watertight, 0, &mut b);
            assert_bits_eq(&a, &b, &format!("{r:?}"));
            assert_eq!(r.tmax, f32::INFINITY);
        }
    }
}

#[test]
fn non_finite_and_bad_indices_are_rejected() {
    let pos = vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(f32::NAN, 0.0, 0.0)];
    let cfg = BuildConfig::balanced();
    assert_eq!(Blas::build(&pos, &[[0, 1, 2]], &cfg).unwrap_err(), BvhError::NonFinite { index: 3 });
    let inf = vec![Vec3::ZERO, Vec3::X, Vec3::new(0.0, f32::INFINITY, 0.0)];
    assert_eq!(Blas::build(&inf, &[[0, 1, 2]], &cfg).unwrap_err(), BvhError::NonFinite { index: 2 });
    let ok = &pos[..3];
    assert_eq!(
        Blas::build(ok, &[[0, 1, 2], [0, 1, 3]], &cfg).unwrap_err(),
        BvhError::IndexOutOfRange { triangle: 1, index: 3, vertex_count: 3 }
    );
    assert_eq!(Blas::build_spheres(&[(Vec3::ZERO, -1.0)], &cfg).unwrap_err(), BvhError::NegativeRadius { index: 0 });
    assert_eq!(
        Blas::build_spheres(&[(Vec3::ZERO, 1.0), (Vec3::NAN, 1.0)], &cfg).unwrap_err(),
        BvhError::NonFinite { index: 1 }
    );
}

#[test]
fn all_degenerate_inputs_build() {
    let p = Vec3::new(1.0, 2.0, 3.0);
    let point = vec![p; 30];
    let idx: Vec<[u32; 3]> = (0..10).map(|i| [3 * i, 3 * i + 1, 3 * i + 2]).collect();
    for cfg in configs() {
        let blas = Blas::build(&point, &idx, &cfg).unwrap();
        blas.validate().unwrap();
        assert!(blas.sah_cost().is_finite());
        let mut h = Hit::NONE;
        assert!(!blas.intersect(&Ray::new(Vec3::ZERO, p), &mut h, TriangleTest::Watertight));
        // Identical centroids but real triangles: many copies of one triangle.
        let tri = [Vec3::ZERO, Vec3::X, Vec3::Y];
        let pos: Vec<Vec3> = (0..300).map(|i| tri[i % 3]).collect();
        let idx2: Vec<[u32; 3]> = (0..100).map(|i| [3 * i, 3 * i + 1, 3 * i + 2]).collect();
        let blas = Blas::build(&pos, &idx2, &cfg).unwrap();
        blas.validate().unwrap();
        let mut h = Hit::NONE;
        assert!(blas.intersect(&Ray::new(Vec3::new(0.2, 0.2, 1.0), Vec3::NEG_Z), &mut h, TriangleTest::Watertight));
        assert_eq!(h.prim, 0);
    }
}
