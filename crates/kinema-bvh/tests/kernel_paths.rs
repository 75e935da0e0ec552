//! Every kernel path this CPU runs (portable, SSE2, AVX2, AVX-512: `KernelIsa::supported`)
//! returns the portable path's hits bit for bit (`t, u, v, prim, inst`), the same occlusion
//! and the same node and primitive counts, on random soups with axis-parallel, grazing, NaN
//! and infinite rays, through a TLAS, and on the shared benchmark meshes; a refit on each path
//! gives the portable refit's boxes bit for bit and the hits of a rebuild.

mod common;

use common::{assert_bits_eq, soup, Prng};
use glam::{Affine3A, Quat, Vec3};
use kinema_bvh::{
    with_kernel_isa, Blas, BuildConfig, Hit, Instance, KernelIsa, NodeLevel, Ray, Tlas, TraversalStats, TriangleTest,
};
use proptest::prelude::*;

/// What one path returns for one ray: closest hit, its counters, occlusion.
#[derive(Debug, PartialEq)]
struct Answer {
    hit: (u32, u32, u32, u32, u32),
    found: bool,
    nodes: u64,
    prims: u64,
    occluded: bool,
}

fn answer(found: bool, h: &Hit, st: &TraversalStats, occluded: bool) -> Answer {
    Answer {
        hit: (h.t.to_bits(), h.u.to_bits(), h.v.to_bits(), h.prim, h.inst),
        found,
        nodes: st.nodes_visited,
        prims: st.prims_tested,
        occluded,
    }
}

fn blas_answers(blas: &Blas, rays: &[Ray], test: TriangleTest) -> Vec<Answer> {
    rays.iter()
        .map(|r| {
            let (mut h, mut st) = (Hit::NONE, TraversalStats::default());
            let found = blas.intersect_counted(r, &mut h, test, &mut st);
            let mut plain = Hit::NONE;
            assert_eq!(blas.intersect(r, &mut plain, test), found);
            assert_bits_eq(&plain, &h, "counted and plain queries");
            answer(found, &h, &st, blas.occluded(r, test))
        })
        .collect()
}

/// Runs `f` on every supported path and checks each against the portable path's answers.
fn on_every_path<T: PartialEq + std::fmt::Debug>(what: &str, f: impl Fn() -> Vec<T>) {
    let reference = with_kernel_isa(KernelIsa::Portable, &f).expect("portable runs everywhere");
    for isa in KernelIsa::supported() {
        let got = with_kernel_isa(isa, &f).expect("a supported path");
        assert_eq!(got.len(), reference.len());
        for (i, (g, r)) in got.iter().zip(&reference).enumerate() {
            assert_eq!(g, r, "{what}: ray {i} on the {isa} path differs from the portable path");
        }
    }
}

/// Rays into the unit cube, then the hard cases: axis-parallel, along the soup's triangle
/// planes and edges (grazing), zero and negative-zero components, NaN and infinite values.
fn hard_rays(rng: &mut Prng, pos: &[Vec3], idx: &[[u32; 3]], n: usize) -> Vec<Ray> {
    let mut rays = common::rays(rng, n);
    for axis in [Vec3::X, Vec3::Y, Vec3::Z, Vec3::NEG_X, Vec3::NEG_Y, Vec3::NEG_Z] {
        for _ in 0..n / 8 {
            let o = rng.vec(-1.0, 1.0) - axis * 3.0;
            rays.push(Ray::new(o, axis));
            rays.push(Ray::new(o, axis * 1e-30 + Vec3::new(-0.0, 0.0, -0.0)));
        }
    }
    for (k, t) in idx.iter().enumerate().take(n / 4) {
        let [a, b, c] = t.map(|i| pos[i as usize]);
        // Along an edge, and in the triangle's plane through its centroid.
        rays.push(Ray::new(a - (b - a), b - a));
        let centroid = (a + b + c) / 3.0;
        rays.push(Ray::new(centroid - (c - a) * 2.0, c - a));
        if k % 4 == 0 {
            rays.push(Ray::with_range(a - (b - a), b - a, 0.0, 1.0));
        }
    }
    let (nan, inf) = (f32::NAN, f32::INFINITY);
    let o = Vec3::new(0.1, 0.2, 3.0);
    rays.extend([
        Ray::new(Vec3::new(nan, 0.0, 3.0), Vec3::NEG_Z),
        Ray::new(o, Vec3::new(0.0, nan, -1.0)),
        Ray::new(o, Vec3::new(0.0, 0.0, -inf)),
        Ray::new(Vec3::new(inf, 0.0, 0.0), Vec3::NEG_X),
        Ray::with_range(o, Vec3::NEG_Z, -inf, inf),
        Ray::with_range(o, Vec3::NEG_Z, 0.0, nan),
        Ray::new(o, Vec3::ZERO),
    ]);
    rays
}

fn check_soup(seed: u32, n: usize, size: f32) {
    let mut rng = Prng(seed);
    let (pos, idx) = soup(&mut rng, n, size);
    let rays = hard_rays(&mut rng, &pos, &idx, 96);
    for config in common::configs() {
        let blas = Blas::build(&pos, &idx, &config).expect("build");
        for test in [TriangleTest::Watertight, TriangleTest::MollerTrumbore] {
            on_every_path("soup BLAS", || blas_answers(&blas, &rays, test));
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    #[test]
    fn every_path_returns_the_portable_hits(seed in any::<u32>(), n in 1usize..300, size in 0.01f32..0.6) {
        check_soup(seed, n, size);
    }
}

#[test]
fn spheres_and_tlas_agree_on_every_path() {
    let mut rng = Prng(11);
    let spheres: Vec<(Vec3, f32)> = (0..200).map(|_| (rng.vec(-1.0, 1.0), rng.range(0.01, 0.1))).collect();
    let sph = Blas::build_spheres(&spheres, &BuildConfig::balanced()).expect("spheres");
    let (pos, idx) = soup(&mut rng, 150, 0.3);
    let tri = Blas::build(&pos, &idx, &BuildConfig::balanced()).expect("triangles");
    let rays = hard_rays(&mut rng, &pos, &idx, 128);
    on_every_path("sphere BLAS", || blas_answers(&sph, &rays, TriangleTest::Watertight));
    let blases = vec![tri, sph];
    let insts: Vec<Instance> = (0..24u32)
        .map(|i| {
            let q = Quat::from_rotation_y(i as f32 * 0.7) * Quat::from_rotation_x(i as f32 * 0.3);
            let t = Vec3::new((i % 4) as f32, (i / 4 % 3) as f32, (i / 12) as f32) * 0.8 - 1.0;
            let mut inst = Instance::new(i % 2, Affine3A::from_scale_rotation_translation(Vec3::splat(0.4), q, t));
            inst.mask = 1 << (i % 3);
            inst
        })
        .collect();
    let tlas = Tlas::build(&insts, &blases);
    for mask in [u32::MAX, 0b101] {
        on_every_path("TLAS", || {
            rays.iter()
                .map(|r| {
                    let (mut h, mut st) = (Hit::NONE, TraversalStats::default());
                    let found = tlas.intersect_counted(&blases, r, mask, TriangleTest::Watertight, &mut h, &mut st);
                    answer(found, &h, &st, tlas.occluded(&blases, r, mask, TriangleTest::Watertight))
                })
                .collect()
        });
    }
}

/// Every slot box of every level, as bits.
fn box_bits(blas: &Blas) -> Vec<[u32; 6]> {
    (0..64)
        .flat_map(|d| blas.node_boxes(NodeLevel::Depth(d)))
        .map(|b| {
            let (lo, hi) = (b.bounds.min, b.bounds.max);
            [lo.x, lo.y, lo.z, hi.x, hi.y, hi.z].map(f32::to_bits)
        })
        .collect()
}

#[test]
fn refit_on_every_path_matches_the_portable_refit_and_a_rebuild() {
    let mut rng = Prng(5);
    let (pos, idx) = common::icosphere(4);
    let moved: Vec<Vec3> = pos.iter().map(|&p| p * (1.0 + 0.3 * p.x.sin()) + rng.vec(-0.05, 0.05)).collect();
    let rays = hard_rays(&mut rng, &moved, &idx, 200);
    // Serial and (with a low threshold) parallel refits: the pool takes the caller's path.
    for threshold in [0, 64] {
        let config = BuildConfig { parallel_threshold: threshold, ..BuildConfig::balanced() };
        let rebuilt = Blas::build(&moved, &idx, &config).expect("rebuild");
        let refit_on = |isa: KernelIsa| {
            let mut blas = Blas::build(&pos, &idx, &config).expect("build");
            with_kernel_isa(isa, || blas.refit(&moved)).expect("supported").expect("refit");
            blas.validate().expect("valid after refit");
            blas
        };
        let reference = box_bits(&refit_on(KernelIsa::Portable));
        for isa in KernelIsa::supported() {
            let blas = refit_on(isa);
            assert_eq!(box_bits(&blas), reference, "refit boxes on the {isa} path");
            for (i, r) in rays.iter().enumerate() {
                let (mut a, mut b) = (Hit::NONE, Hit::NONE);
                let fa =
                    with_kernel_isa(isa, || blas.intersect(r, &mut a, TriangleTest::Watertight)).expect("supported");
                let fb = rebuilt.intersect(r, &mut b, TriangleTest::Watertight);
                assert_eq!(fa, fb, "ray {i} on {isa}");
                assert_bits_eq(&a, &b, &format!("ray {i}: refit on {isa} vs rebuild"));
            }
        }
    }
}

/// The shared benchmark meshes (bunny and head absent without ../shared: skipped with a
/// notice, a failure under CI; the sphere flake is generated), every
/// 13th standard primary ray and the shadow and diffuse rays made from its hits.
#[test]
fn shared_meshes_agree_on_every_path() {
    use kinema_bench_support::standard_rays::{self as sr, StandardView};
    for name in ["bunny", "sphereflake_d3", "head"] {
        let Some((pos, idx)) = common::shared_mesh(name) else { continue };
        let blas = Blas::build(&pos, &idx, &BuildConfig::balanced()).expect("build");
        let view = StandardView::of_points(&pos);
        let primary: Vec<Ray> = view.small_batch().into_iter().step_by(13).collect();
        let (_, hits) = sr::trace_primary(&primary, |r| {
            let mut h = Hit::NONE;
            blas.intersect(r, &mut h, TriangleTest::Watertight).then(|| (h.t, common::normal(&pos, &idx, h.prim)))
        });
        let mut rays = primary.clone();
        rays.extend(sr::shadow_rays(&view, &primary, &hits));
        rays.extend(sr::diffuse_rays(&view, &primary, &hits));
        on_every_path(name, || blas_answers(&blas, &rays, TriangleTest::Watertight));
    }
}

#[test]
fn the_process_path_is_the_widest_supported() {
    // Nothing in this test binary calls `set_kernel_isa`.
    assert_eq!(KernelIsa::current(), KernelIsa::best());
    assert_eq!(kinema_bvh::kernel_isa(), KernelIsa::best().name());
    if cfg!(target_arch = "x86_64") {
        assert!(KernelIsa::best() >= KernelIsa::Sse2);
    }
}
