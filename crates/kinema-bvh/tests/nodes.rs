//! Node boxes for overlays: they nest, cover every primitive, report refit's growth exactly
//! (a uniform scale by s grows every area by s²), and a fresh rebuild is a rebuild.

mod common;
use common::*;
use glam::{Affine3A, Vec3};
use kinema_bvh::{Aabb, Blas, Hit, Instance, NodeBox, NodeLevel, Tlas, TriangleTest};

fn contains(outer: &Aabb, inner: &Aabb) -> bool {
    outer.min.cmple(inner.min).all() && outer.max.cmpge(inner.max).all()
}

fn growths(boxes: &[NodeBox]) -> Vec<f32> {
    boxes.iter().map(|b| b.growth.expect("a refitted tree has a reference")).collect()
}

#[test]
fn levels_nest_and_leaves_cover_every_triangle() {
    let mut rng = Prng(7);
    let (pos, idx) = soup(&mut rng, 3000, 10.0);
    for cfg in configs() {
        let blas = Blas::build(&pos, &idx, &cfg).unwrap();
        blas.validate().unwrap();
        let root = blas.node_boxes(NodeLevel::Depth(0));
        assert_eq!(root.len(), 1);
        assert_eq!(root[0].bounds, blas.bounds());
        let mut depth = 1;
        loop {
            let upper = blas.node_boxes(NodeLevel::Depth(depth - 1));
            let lower = blas.node_boxes(NodeLevel::Depth(depth));
            if lower.is_empty() {
                assert!(depth as usize > blas.depth(), "depth {depth} of a {}-deep tree is empty", blas.depth());
                break;
            }
            assert!(lower.iter().all(|b| b.depth == depth && upper.iter().any(|u| contains(&u.bounds, &b.bounds))));
            assert!(upper.iter().all(|b| b.growth == Some(1.0)), "a fresh tree has grown: {upper:?}");
            depth += 1;
        }
        let leaves = blas.node_boxes(NodeLevel::Leaves);
        assert!(leaves.iter().all(|l| l.leaf && l.growth == Some(1.0)));
        assert!(!leaves.is_empty());
        for t in &idx {
            let b = Aabb::from_points(&t.map(|i| pos[i as usize]));
            assert!(leaves.iter().any(|l| contains(&l.bounds, &b)), "triangle {t:?} is in no leaf box");
        }
    }
}

#[test]
fn a_uniform_scale_grows_every_box_by_its_square() {
    let (pos, idx) = icosphere(3);
    let blas0 = Blas::build(&pos, &idx, &configs()[0]).unwrap();
    let mut blas = blas0.clone();
    let scaled: Vec<Vec3> = pos.iter().map(|p| *p * 3.0).collect();
    blas.refit(&scaled).unwrap();
    blas.validate().unwrap();
    for level in [NodeLevel::Depth(0), NodeLevel::Depth(1), NodeLevel::Depth(2), NodeLevel::Leaves] {
        let g = growths(&blas.node_boxes(level));
        assert!(!g.is_empty());
        assert!(g.iter().all(|g| (g - 9.0).abs() < 1e-3), "{level:?}: {g:?}");
    }
    // A fresh rebuild of the scaled mesh is the rebuild, and starts again at growth 1.
    let fresh = blas.fresh_rebuild().unwrap();
    fresh.validate().unwrap();
    let mut rebuilt = blas0.clone();
    rebuilt.rebuild(&scaled, &configs()[0]).unwrap();
    assert_eq!(fresh.node_boxes(NodeLevel::Leaves), rebuilt.node_boxes(NodeLevel::Leaves));
    assert!(growths(&fresh.node_boxes(NodeLevel::Leaves)).iter().all(|&g| g == 1.0));
    let mut rng = Prng(3);
    for r in rays(&mut rng, 300) {
        let r = kinema_bvh::Ray::new(r.origin * 3.0, r.dir);
        let (mut a, mut b) = (Hit::NONE, Hit::NONE);
        fresh.intersect(&r, &mut a, TriangleTest::Watertight);
        rebuilt.intersect(&r, &mut b, TriangleTest::Watertight);
        assert_bits_eq(&a, &b, "fresh rebuild vs rebuild");
    }
}

#[test]
fn exploding_refit_grows_leaves_and_rotations_drop_the_reference() {
    let (pos, idx) = grid_cube(8);
    let cfg = configs()[0];
    let mut refit = Blas::build(&pos, &idx, &cfg).unwrap();
    // Each triangle flies out from the centre along its own direction.
    let mut exploded = pos.clone();
    for t in &idx {
        let c = (pos[t[0] as usize] + pos[t[1] as usize] + pos[t[2] as usize]) / 3.0;
        for &i in t {
            exploded[i as usize] = pos[i as usize] + c * 4.0;
        }
    }
    refit.refit(&exploded).unwrap();
    let mean = |b: &Blas| {
        let g = growths(&b.node_boxes(NodeLevel::Depth(1)));
        g.iter().sum::<f32>() / g.len() as f32
    };
    assert!(mean(&refit) > 2.0, "exploded upper nodes grew by only {}", mean(&refit));
    assert_eq!(mean(&refit.fresh_rebuild().unwrap()), 1.0);
    let mut rotated = Blas::build(&pos, &idx, &cfg).unwrap();
    rotated.refit_rotate(&exploded).unwrap();
    assert!(rotated.node_boxes(NodeLevel::Leaves).iter().all(|b| b.growth.is_none()));
    let spheres = [(Vec3::ZERO, 1.0), (Vec3::X * 3.0, 0.5)];
    let s = Blas::build_spheres(&spheres, &cfg).unwrap();
    let fresh = s.fresh_rebuild().unwrap();
    assert_eq!(fresh.node_boxes(NodeLevel::Leaves), s.node_boxes(NodeLevel::Leaves));
    assert!(Blas::build(&[], &[], &cfg).unwrap().node_boxes(NodeLevel::Depth(0)).is_empty());
}

#[test]
fn tlas_leaves_are_the_instance_boxes_and_refit_grows_them() {
    let (pos, idx) = icosphere(1);
    let blases = vec![Blas::build(&pos, &idx, &configs()[0]).unwrap()];
    let at = |x: f32| Instance::new(0, Affine3A::from_translation(Vec3::new(x, 0.0, 0.0)));
    let mut instances: Vec<Instance> = (0..20).map(|i| at(i as f32 * 3.0)).collect();
    let mut tlas = Tlas::build(&instances, &blases);
    let leaves = tlas.node_boxes(NodeLevel::Leaves);
    assert_eq!(leaves.len(), 20);
    assert!(leaves.iter().all(|l| l.growth == Some(1.0)));
    for inst in &instances {
        let c = inst.world_from_object.translation;
        assert!(leaves.iter().any(|l| (l.bounds.center() - Vec3::from(c)).length() < 1e-4));
    }
    // Spread the instances twice as far apart: upper boxes grow, leaves (same spheres) do not.
    for (i, inst) in instances.iter_mut().enumerate() {
        *inst = at(i as f32 * 6.0);
    }
    assert!(tlas.refit(&instances, &blases));
    tlas.validate(&blases, &instances).unwrap();
    assert!(tlas.node_boxes(NodeLevel::Leaves).iter().all(|l| (l.growth.unwrap() - 1.0).abs() < 1e-3));
    let root = tlas.node_boxes(NodeLevel::Depth(0))[0].growth.unwrap();
    assert!(root > 1.5, "root grew by {root}");
    assert!(Tlas::build(&[], &blases).node_boxes(NodeLevel::Leaves).is_empty());
}
