//! BLAS vertices at 16-bit precision (`VertexPrecision::Grid16`): the traced triangles are the
//! snapped ones (`Blas::triangle`) bit for bit, on every kernel path and after every update
//! strategy; each vertex moves by at most half a grid step; shared vertices stay shared; a box
//! too wide for the grid falls back to exact storage.

mod common;
use common::*;
use glam::Vec3;
use kinema_bvh::{with_kernel_isa, Blas, BuildConfig, Hit, KernelIsa, TriangleTest, VertexPrecision};
use proptest::prelude::*;

fn grid16(c: BuildConfig) -> BuildConfig {
    BuildConfig { vertices: VertexPrecision::Grid16, ..c }
}

/// The BLAS's stored triangles as a soup (triangle `i` at vertices `3i..3i+3`).
fn stored_soup(blas: &Blas) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let n = blas.prim_count();
    let pos = (0..n).flat_map(|i| blas.triangle(i).unwrap()).collect();
    (pos, (0..n as u32).map(|t| [3 * t, 3 * t + 1, 3 * t + 2]).collect())
}

/// `blas` is valid, its stored vertices are `pos` snapped (within half a step of the grid it
/// reports) and it hits what brute force over the stored triangles hits, bit for bit, with
/// both tests.
fn check_snapped(blas: &Blas, pos: &[Vec3], idx: &[[u32; 3]], rays: &[kinema_bvh::Ray], what: &str) {
    blas.validate().unwrap_or_else(|e| panic!("{what}: {e}"));
    let (origin, step) = blas.vertex_grid().expect("a grid");
    for (i, t) in idx.iter().enumerate() {
        let stored = blas.triangle(i).unwrap();
        for (k, &v) in t.iter().enumerate() {
            let d = (stored[k] - pos[v as usize]).abs();
            // Half a step, and the rounding of `(p - origin) / step` and `q * step + origin`.
            let tol = step * 0.5 + (pos[v as usize].abs() + origin.abs()) * 4.0 * f32::EPSILON + Vec3::splat(1e-30);
            assert!(d.cmple(tol).all(), "{what}: triangle {i} vertex {k} moved {d} (step {step})");
        }
    }
    let (spos, sidx) = stored_soup(blas);
    for test in [TriangleTest::Watertight, TriangleTest::MollerTrumbore] {
        for r in rays {
            let (mut a, mut b) = (Hit::NONE, Hit::NONE);
            blas.intersect(r, &mut a, test);
            brute_closest(&spos, &sidx, r, test, 0, &mut b);
            assert_bits_eq(&a, &b, &format!("{what} ({test:?}) vs brute force over the stored triangles"));
            assert_eq!(blas.occluded(r, test), brute_any(&spos, &sidx, r, test), "{what}");
        }
    }
}

fn wobble(rng: &mut Prng, pos: &[Vec3], amount: f32) -> Vec<Vec3> {
    let twist = rng.range(-1.0, 1.0);
    pos.iter()
        .map(|&p| {
            let (s, c) = (twist * p.y).sin_cos();
            Vec3::new(c * p.x - s * p.z, p.y, s * p.x + c * p.z) + rng.vec(-amount, amount)
        })
        .collect()
}

fn every_update(seed: u32, (pos, idx): (Vec<Vec3>, Vec<[u32; 3]>)) {
    let mut rng = Prng(seed);
    let rays = rays(&mut rng, 150);
    for cfg in configs().into_iter().map(grid16) {
        let mut blas = Blas::build(&pos, &idx, &cfg).unwrap();
        check_snapped(&blas, &pos, &idx, &rays, "build");
        let mut p = pos.clone();
        for step in 0..4 {
            p = wobble(&mut rng, &p, 0.05);
            let what = match step {
                0 => blas.refit(&p).map(|_| "refit"),
                1 => blas.refit_rotate(&p).map(|_| "refit_rotate"),
                2 => blas.refit_partial(&p, idx.len()).map(|_| "refit_partial"),
                _ => blas.rebuild(&p, &cfg).map(|_| "rebuild"),
            }
            .unwrap();
            check_snapped(&blas, &p, &idx, &rays, what);
        }
        let fresh = blas.fresh_rebuild().unwrap();
        check_snapped(&fresh, &p, &idx, &rays, "fresh_rebuild");
        let clip = Blas::build_over_poses(&[&pos, &p], &idx, &cfg).unwrap();
        check_snapped(&clip, &pos, &idx, &rays, "build_over_poses");
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 6, ..ProptestConfig::default() })]
    #[test]
    fn every_update_traces_the_snapped_soup(seed in any::<u32>(), n in 1usize..300) {
        let mut rng = Prng(seed);
        every_update(seed, soup(&mut rng, n, 0.2));
    }
}

#[test]
fn every_update_traces_the_snapped_sphere() {
    every_update(7, icosphere(3));
}

#[test]
fn shared_vertices_stay_shared() {
    let (pos, idx) = grid_cube(12);
    let blas = Blas::build(&pos, &idx, &grid16(BuildConfig::balanced())).unwrap();
    let mut seen: Vec<Option<Vec3>> = vec![None; pos.len()];
    for (i, t) in idx.iter().enumerate() {
        for (k, &v) in t.iter().enumerate() {
            let s = blas.triangle(i).unwrap()[k];
            let first = *seen[v as usize].get_or_insert(s);
            assert_eq!(first.to_array().map(f32::to_bits), s.to_array().map(f32::to_bits), "vertex {v}");
        }
    }
    // Closed and shared: rays from inside the cube towards every direction all hit.
    let mut rng = Prng(3);
    for _ in 0..2000 {
        let r = kinema_bvh::Ray::new(rng.vec(-0.2, 0.2), rng.unit());
        assert!(blas.occluded(&r, TriangleTest::Watertight), "{r:?} escaped the snapped cube");
    }
}

#[test]
fn every_kernel_path_traces_the_same_snapped_triangles() {
    let mut rng = Prng(11);
    let (pos, idx) = soup(&mut rng, 2000, 0.1);
    let blas = Blas::build(&pos, &idx, &grid16(BuildConfig::balanced())).unwrap();
    let rays = rays(&mut rng, 500);
    let answers = |isa| {
        with_kernel_isa(isa, || {
            rays.iter()
                .map(|r| {
                    let mut h = Hit::NONE;
                    blas.intersect(r, &mut h, TriangleTest::Watertight);
                    (h.t.to_bits(), h.u.to_bits(), h.v.to_bits(), h.prim, blas.occluded(r, TriangleTest::Watertight))
                })
                .collect::<Vec<_>>()
        })
        .unwrap()
    };
    let portable = answers(KernelIsa::Portable);
    assert!(portable.iter().any(|a| a.3 != u32::MAX), "no ray hit");
    for isa in KernelIsa::supported() {
        assert_eq!(answers(isa), portable, "{isa:?}");
    }
}

#[test]
fn a_box_too_wide_for_the_grid_is_stored_exactly() {
    let pos = vec![Vec3::new(-3e38, -3e38, 0.0), Vec3::new(3e38, -3e38, 0.0), Vec3::new(0.0, 3e38, 0.0)];
    let idx = vec![[0, 1, 2]];
    let cfg = grid16(BuildConfig::balanced());
    let mut blas = Blas::build(&pos, &idx, &cfg).unwrap();
    assert!(blas.vertex_grid().is_none());
    assert_eq!(blas.triangle(0).unwrap(), [pos[0], pos[1], pos[2]]);
    blas.validate().unwrap();
    // Back onto a grid once the box fits, and off it again.
    let small: Vec<Vec3> = pos.iter().map(|&p| p * 1e-30).collect();
    blas.refit(&small).unwrap();
    assert!(blas.vertex_grid().is_some());
    blas.validate().unwrap();
    blas.refit(&pos).unwrap();
    assert!(blas.vertex_grid().is_none());
    blas.validate().unwrap();
    let mut rng = Prng(5);
    for r in rays(&mut rng, 100) {
        let (mut a, mut b) = (Hit::NONE, Hit::NONE);
        blas.intersect(&r, &mut a, TriangleTest::Watertight);
        brute_closest(&pos, &idx, &r, TriangleTest::Watertight, 0, &mut b);
        assert_bits_eq(&a, &b, "exact fallback vs brute force");
    }
}

#[test]
fn exact_storage_keeps_the_vertices_bit_for_bit_and_grid_storage_is_smaller_to_trace() {
    let (pos, idx) = icosphere(3);
    let exact = Blas::build(&pos, &idx, &BuildConfig::balanced()).unwrap();
    assert!(exact.vertex_grid().is_none());
    for (i, t) in idx.iter().enumerate() {
        assert_eq!(exact.triangle(i).unwrap(), t.map(|v| pos[v as usize]));
    }
    let q = Blas::build(&pos, &idx, &grid16(BuildConfig::balanced())).unwrap();
    let (origin, step) = q.vertex_grid().unwrap();
    assert_eq!(origin, pos.iter().fold(Vec3::INFINITY, |m, &p| m.min(p)));
    assert!((step * 65535.0 - Vec3::splat(2.0)).abs().max_element() < 1e-3, "{step}");
    // An exact build over the snapped vertices is the same tree; the 16-bit copy (88 bytes
    // per packet, 6 per vertex) comes on top of its f32 one.
    let mut snapped = pos.clone();
    for (i, t) in idx.iter().enumerate() {
        for (k, &v) in t.iter().enumerate() {
            snapped[v as usize] = q.triangle(i).unwrap()[k];
        }
    }
    let same = Blas::build(&snapped, &idx, &BuildConfig::balanced()).unwrap();
    assert_eq!(same.sah_cost(), q.sah_cost());
    let packets = same.primitive_order().len() / 4;
    assert_eq!(q.memory_bytes() - same.memory_bytes(), packets * 88 + pos.len() * 6);
}
