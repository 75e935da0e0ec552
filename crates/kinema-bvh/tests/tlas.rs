//! TLAS against brute force over every instance and triangle.

mod common;
use common::*;
use glam::{Affine3A, Quat, Vec3};
use kinema_bvh::{intersect_triangle, Blas, BuildConfig, Hit, Instance, Ray, Tlas, TraversalStats, TriangleTest};
use proptest::prelude::*;

struct Mesh {
    pos: Vec<Vec3>,
    idx: Vec<[u32; 3]>,
}

fn brute(meshes: &[Mesh], insts: &[Instance], ray: &Ray, mask: u32) -> (Hit, bool) {
    let mut hit = Hit::NONE;
    let mut any = false;
    for (i, inst) in insts.iter().enumerate() {
        if inst.mask & mask == 0 || inst.world_from_object.matrix3.determinant() == 0.0 {
            continue;
        }
        let m = &inst.object_from_world;
        let r = Ray::with_range(m.transform_point3(ray.origin), m.transform_vector3(ray.dir), ray.tmin, ray.tmax);
        let mesh = &meshes[inst.blas as usize];
        brute_closest(&mesh.pos, &mesh.idx, &r, TriangleTest::Watertight, i as u32, &mut hit);
        any |= mesh
            .idx
            .iter()
            .any(|t| intersect_triangle(&r, t.map(|k| mesh.pos[k as usize]), TriangleTest::Watertight).is_some());
    }
    (hit, any)
}

fn random_instances(rng: &mut Prng, n: usize, blases: u32) -> Vec<Instance> {
    (0..n)
        .map(|i| {
            let q = Quat::from_axis_angle(rng.unit(), rng.range(0.0, 6.3));
            let s = Vec3::new(rng.range(0.2, 1.0), rng.range(0.2, 1.0), rng.range(0.2, 1.0));
            let m = Affine3A::from_scale_rotation_translation(s, q, rng.vec(-3.0, 3.0));
            Instance::new(rng.u32() % blases, m).with_mask(1 << (i % 3))
        })
        .collect()
}

fn check(seed: u32, n_inst: usize) {
    let mut rng = Prng(seed);
    let meshes: Vec<Mesh> = (0..3)
        .map(|k| {
            let (pos, idx) = soup(&mut rng, 50 + 40 * k, 0.3);
            Mesh { pos, idx }
        })
        .collect();
    let blases: Vec<Blas> =
        meshes.iter().map(|m| Blas::build(&m.pos, &m.idx, &BuildConfig::balanced()).unwrap()).collect();
    let insts = random_instances(&mut rng, n_inst, 3);
    let sah = Tlas::build(&insts, &blases);
    let lbvh = Tlas::build_with(&insts, &blases, kinema_bvh::Builder::Lbvh);
    for tlas in [&sah, &lbvh] {
        assert!(tlas.warnings().is_empty());
        tlas.validate(&blases, &insts).unwrap();
    }
    for i in 0..300 {
        let tlas = if i % 2 == 0 { &sah } else { &lbvh };
        let o = rng.unit() * 8.0;
        let ray = Ray::new(o, rng.vec(-3.0, 3.0) - o);
        for mask in [!0u32, 1, 6] {
            let mut h = Hit::NONE;
            tlas.intersect(&blases, &ray, mask, TriangleTest::Watertight, &mut h);
            let (b, any) = brute(&meshes, &insts, &ray, mask);
            assert_bits_eq(&h, &b, "tlas");
            assert_eq!(tlas.occluded(&blases, &ray, mask, TriangleTest::Watertight), any);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 8, ..ProptestConfig::default() })]
    #[test]
    fn tlas_matches_brute_force(seed in any::<u32>(), n in 1usize..40) {
        check(seed, n);
    }
}

#[test]
fn many_instances_match_brute_force() {
    check(99, 200);
}

#[test]
fn singular_and_bad_instances_are_skipped_without_nan() {
    let (pos, idx) = icosphere(1);
    let blases = vec![Blas::build(&pos, &idx, &BuildConfig::balanced()).unwrap()];
    let good = Instance::new(0, Affine3A::from_translation(Vec3::new(5.0, 0.0, 0.0)));
    let flat = Instance::new(0, Affine3A::from_scale(Vec3::new(1.0, 0.0, 1.0)));
    let nan = Instance::new(0, Affine3A::from_translation(Vec3::NAN));
    let missing = Instance::new(3, Affine3A::IDENTITY);
    let insts = [flat, good, nan, missing];
    let tlas = Tlas::build(&insts, &blases);
    assert_eq!(tlas.warnings().len(), 3, "{:?}", tlas.warnings());
    assert_eq!(tlas.instance_count(), 1);
    tlas.validate(&blases, &insts).unwrap();
    // Straight through where the flat instance would be: no hit, no NaN.
    let mut h = Hit::NONE;
    assert!(!tlas.intersect(
        &blases,
        &Ray::new(Vec3::new(0.0, 5.0, 0.0), Vec3::NEG_Y),
        !0,
        TriangleTest::Watertight,
        &mut h
    ));
    assert_eq!(h, Hit::NONE);
    let mut h = Hit::NONE;
    assert!(tlas.intersect(
        &blases,
        &Ray::new(Vec3::new(5.0, 5.0, 0.0), Vec3::NEG_Y),
        !0,
        TriangleTest::Watertight,
        &mut h
    ));
    assert_eq!(h.inst, 1);
    assert!(h.t.is_finite() && h.u.is_finite() && h.v.is_finite());
    // An empty TLAS is fine too.
    let empty = Tlas::build(&[], &blases);
    assert!(!empty.occluded(&blases, &Ray::new(Vec3::ZERO, Vec3::X), !0, TriangleTest::Watertight));
}

#[test]
fn identical_instances_tie_to_the_smaller_index() {
    let (pos, idx) = icosphere(1);
    let blases = vec![Blas::build(&pos, &idx, &BuildConfig::balanced()).unwrap()];
    let insts: Vec<Instance> = (0..5).map(|_| Instance::new(0, Affine3A::IDENTITY)).collect();
    let tlas = Tlas::build(&insts, &blases);
    let mut h = Hit::NONE;
    tlas.intersect(&blases, &Ray::new(Vec3::new(0.1, 0.2, 5.0), Vec3::NEG_Z), !0, TriangleTest::Watertight, &mut h);
    assert_eq!(h.inst, 0);
}

/// A refitted TLAS over moved instances is valid and returns what brute force and a fresh
/// build return; it refuses (and stays as it was) when the instance set no longer fits.
/// Three triangle soups of `first`, `first + step` and `first + 2 step` triangles, and their
/// BLASes.
fn three_soups(rng: &mut Prng, first: usize, step: usize) -> (Vec<Mesh>, Vec<Blas>) {
    let meshes: Vec<Mesh> = (0..3)
        .map(|k| {
            let (pos, idx) = soup(rng, first + step * k, 0.3);
            Mesh { pos, idx }
        })
        .collect();
    let blases = meshes.iter().map(|m| Blas::build(&m.pos, &m.idx, &BuildConfig::balanced()).unwrap()).collect();
    (meshes, blases)
}

/// 100 random rays through both trees give bit-identical closest hits; returns each ray with
/// its hit.
fn same_hits(rng: &mut Prng, blases: &[Blas], a: &Tlas, b: &Tlas, what: &str) -> Vec<(Ray, Hit)> {
    (0..100)
        .map(|_| {
            let o = rng.unit() * 8.0;
            let ray = Ray::new(o, rng.vec(-3.0, 3.0) - o);
            let (mut ha, mut hb) = (Hit::NONE, Hit::NONE);
            a.intersect(blases, &ray, !0, TriangleTest::Watertight, &mut ha);
            b.intersect(blases, &ray, !0, TriangleTest::Watertight, &mut hb);
            assert_bits_eq(&ha, &hb, what);
            (ray, ha)
        })
        .collect()
}

#[test]
fn refit_over_moved_instances_matches_a_rebuild() {
    let mut rng = Prng(77);
    let (meshes, blases) = three_soups(&mut rng, 40, 30);
    let mut insts = random_instances(&mut rng, 300, 3);
    insts[7] = Instance::new(0, Affine3A::ZERO); // skipped at build
    let mut tlas = Tlas::build(&insts, &blases);
    let built = tlas.sah_cost();
    assert_eq!(tlas.built_sah_cost(), built);
    for step in 0..4 {
        let mut moved = random_instances(&mut rng, 300, 3);
        for (m, o) in moved.iter_mut().zip(&insts) {
            m.blas = o.blas;
        }
        moved[7] = Instance::new(0, Affine3A::ZERO);
        assert!(tlas.refit(&moved, &blases), "step {step}");
        tlas.validate(&blases, &moved).unwrap();
        assert_eq!(tlas.built_sah_cost(), built, "refit keeps the build's cost");
        let fresh = Tlas::build(&moved, &blases);
        for (ray, a) in same_hits(&mut rng, &blases, &tlas, &fresh, "refit vs rebuild") {
            assert_bits_eq(&a, &brute(&meshes, &moved, &ray, !0).0, "refit vs brute force");
        }
        insts = moved;
    }
    // The skipped instance becomes valid, or the count changes: refused, tree untouched.
    let before = tlas.sah_cost();
    let mut revived = insts.clone();
    revived[7] = Instance::new(0, Affine3A::IDENTITY);
    assert!(!tlas.refit(&revived, &blases));
    assert!(!tlas.refit(&insts[..299], &blases));
    let mut broken = insts.clone();
    broken[3] = Instance::new(0, Affine3A::ZERO);
    assert!(!tlas.refit(&broken, &blases));
    assert_eq!(tlas.sah_cost(), before);
    tlas.validate(&blases, &insts).unwrap();
}

/// `refit_with_boxes` given every BLAS's box is `refit`: the same tree, SAH and hits; a box
/// list too short for an instance's BLAS is refused like a missing BLAS, tree untouched.
#[test]
fn refit_with_given_boxes_equals_refit() {
    let mut rng = Prng(91);
    let (_, blases) = three_soups(&mut rng, 30, 20);
    let boxes: Vec<_> = blases.iter().map(Blas::bounds).collect();
    let insts = random_instances(&mut rng, 200, 3);
    let (mut a, mut b) = (Tlas::build(&insts, &blases), Tlas::build(&insts, &blases));
    let mut moved = random_instances(&mut rng, 200, 3);
    for (m, o) in moved.iter_mut().zip(&insts) {
        m.blas = o.blas;
    }
    assert!(a.refit(&moved, &blases));
    assert!(b.refit_with_boxes(&moved, &boxes));
    b.validate(&blases, &moved).unwrap();
    assert_eq!(a.sah_cost().to_bits(), b.sah_cost().to_bits());
    same_hits(&mut rng, &blases, &a, &b, "given boxes vs read boxes");
    let before = b.sah_cost();
    assert!(!b.refit_with_boxes(&insts, &boxes[..1]), "instances of BLAS 1 and 2 have no box");
    assert_eq!(b.sah_cost(), before);
}

/// Per-BLAS counting attributes every node and primitive the counted traversal visits to the
/// BLAS it was in (or the TLAS, last), and finds the same hits; a BLAS no instance uses gets
/// nothing.
#[test]
fn per_blas_counts_add_up_to_the_counted_traversal() {
    let mut rng = Prng(41);
    let (_, blases) = three_soups(&mut rng, 20, 30);
    // Instances of BLAS 0 and 2 only.
    let insts: Vec<Instance> = (0..6)
        .map(|k| {
            let m = Affine3A::from_translation(Vec3::new(k as f32 * 1.5 - 4.0, 0.0, 0.0));
            Instance::new(if k % 2 == 0 { 0 } else { 2 }, m)
        })
        .collect();
    let tlas = Tlas::build(&insts, &blases);
    let mut per = vec![TraversalStats::default(); blases.len() + 1];
    let mut total = TraversalStats::default();
    for _ in 0..300 {
        let o = rng.unit() * 8.0;
        let ray = Ray::new(o, rng.vec(-3.0, 3.0) - o);
        let (mut a, mut b) = (Hit::NONE, Hit::NONE);
        tlas.intersect_counted(&blases, &ray, !0, TriangleTest::Watertight, &mut a, &mut total);
        tlas.intersect_per_blas(&blases, &ray, !0, TriangleTest::Watertight, &mut b, &mut per);
        assert_bits_eq(&a, &b, "per-BLAS counting changes no hit");
    }
    let nodes: u64 = per.iter().map(|s| s.nodes_visited).sum();
    let prims: u64 = per.iter().map(|s| s.prims_tested).sum();
    assert_eq!((nodes, prims), (total.nodes_visited, total.prims_tested));
    assert_eq!(per[blases.len()].rays, 300, "the TLAS entry counts the rays");
    assert_eq!((per[1].nodes_visited, per[1].prims_tested), (0, 0), "no instance of BLAS 1");
    assert!(per[0].prims_tested > 0 && per[2].prims_tested > 0, "{per:?}");
    assert_eq!(per[blases.len()].prims_tested, 0, "the TLAS tests no primitive itself");
    // A short slice drops nothing it cannot hold into the wrong BLAS: the excess goes last.
    let mut short = vec![TraversalStats::default(); 2];
    let mut h = Hit::NONE;
    tlas.intersect_per_blas(
        &blases,
        &Ray::new(Vec3::new(0.0, 0.0, 9.0), Vec3::NEG_Z),
        !0,
        TriangleTest::Watertight,
        &mut h,
        &mut short,
    );
    tlas.intersect_per_blas(&blases, &Ray::new(Vec3::Z, Vec3::NEG_Z), !0, TriangleTest::Watertight, &mut h, &mut []);
}

#[test]
fn rebuild_in_place_gives_what_a_new_build_gives() {
    let mut rng = Prng(4242);
    let (_, blases) = three_soups(&mut rng, 40, 30);
    let boxes: Vec<kinema_bvh::Aabb> = blases.iter().map(Blas::bounds).collect();
    let bad = |mut v: Vec<Instance>| {
        v[3].world_from_object = Affine3A::ZERO;
        v[7].blas = 9;
        v
    };
    for builder in [kinema_bvh::Builder::BinnedSah { bins: 16 }, kinema_bvh::Builder::Lbvh] {
        // A tree over other instances first, so stale state would show.
        let mut tlas = Tlas::build_with(&random_instances(&mut rng, 5000, 3), &blases, builder);
        for n in [300, 6000, 20] {
            let insts = bad(random_instances(&mut rng, n, 3));
            tlas.rebuild(&insts, &boxes, builder);
            let fresh = Tlas::build_with(&insts, &blases, builder);
            tlas.validate(&blases, &insts).unwrap();
            assert_eq!(tlas.warnings(), fresh.warnings());
            assert_eq!(tlas.warnings().len(), 2, "{:?}", tlas.warnings());
            assert_eq!(tlas.instance_count(), n - 2);
            assert_eq!(tlas.node_count(), fresh.node_count());
            assert_eq!(tlas.sah_cost().to_bits(), fresh.sah_cost().to_bits());
            assert_eq!(tlas.built_sah_cost().to_bits(), fresh.sah_cost().to_bits());
            same_hits(&mut rng, &blases, &tlas, &fresh, "rebuilt in place");
            assert!(tlas.refit(&insts, &blases), "a rebuilt tree refits");
        }
    }
}
