//! Rays aimed exactly at shared vertices and edges of closed meshes never miss.

mod common;
use common::*;
use glam::Vec3;
use kinema_bvh::{Blas, BuildConfig, Hit, Ray, TriangleTest};

/// Rays at every vertex and edge midpoint, from inside (the centre) and from outside eyes.
/// From outside only rays that cross every triangle at the target at a clear angle are used
/// (a ray touching the silhouette may legitimately pass by); from inside every ray must exit.
fn misses(pos: &[Vec3], idx: &[[u32; 3]], test: TriangleTest) -> (usize, usize) {
    let blas = Blas::build(pos, idx, &BuildConfig::balanced()).unwrap();
    let normal = |t: &[u32; 3]| kinema_bvh::triangle_normal(pos[t[0] as usize], pos[t[1] as usize], pos[t[2] as usize]);
    // (target, normals of the triangles that touch it)
    let mut targets: Vec<(Vec3, Vec<Vec3>)> = pos.iter().map(|&p| (p, Vec::new())).collect();
    let mut edges = std::collections::HashMap::new();
    for t in idx {
        for k in 0..3 {
            targets[t[k] as usize].1.push(normal(t));
            let (a, b) = (t[k].min(t[(k + 1) % 3]), t[k].max(t[(k + 1) % 3]));
            edges.entry((a, b)).or_insert_with(Vec::new).push(normal(t));
        }
    }
    for ((a, b), ns) in edges {
        targets.push(((pos[a as usize] + pos[b as usize]) * 0.5, ns));
    }
    let eyes = [Vec3::ZERO, Vec3::splat(1e-3), Vec3::new(3.1, 2.3, -4.7), Vec3::new(0.0, 9.0, 0.0)];
    let (mut n, mut miss) = (0, 0);
    for eye in eyes {
        let inside = eye.length() < 0.5;
        for (p, normals) in &targets {
            let d = (*p - eye).normalize();
            if !inside && !normals.iter().all(|nrm| d.dot(*nrm) < -0.05) {
                continue;
            }
            n += 1;
            let mut h = Hit::NONE;
            if !blas.intersect(&Ray::new(eye, *p - eye), &mut h, test) {
                miss += 1;
            }
        }
    }
    (n, miss)
}

#[test]
fn icosphere_is_watertight() {
    let (pos, idx) = icosphere(3);
    let (n, miss) = misses(&pos, &idx, TriangleTest::Watertight);
    assert!(n > 5000);
    assert_eq!(miss, 0, "watertight test missed {miss} of {n}");
    let (_, mt) = misses(&pos, &idx, TriangleTest::MollerTrumbore);
    eprintln!("Möller–Trumbore misses {mt} of {n} edge/vertex rays");
}

#[test]
fn grid_cube_is_watertight_with_axis_aligned_rays() {
    let (pos, idx) = grid_cube(8);
    let (n, miss) = misses(&pos, &idx, TriangleTest::Watertight);
    assert_eq!(miss, 0, "watertight test missed {miss} of {n}");
    // Axis-parallel rays exactly along grid lines of the faces they cross.
    let blas = Blas::build(&pos, &idx, &BuildConfig::balanced()).unwrap();
    let mut count = 0;
    for i in 0..=8 {
        for j in 0..=8 {
            let (a, b) = (-1.0 + i as f32 * 0.25, -1.0 + j as f32 * 0.25);
            for (o, d) in [
                (Vec3::new(a, b, 5.0), Vec3::NEG_Z),
                (Vec3::new(5.0, a, b), Vec3::NEG_X),
                (Vec3::new(a, -5.0, b), Vec3::Y),
                (Vec3::new(a, b, 0.0), Vec3::Z),
            ] {
                let mut h = Hit::NONE;
                assert!(blas.intersect(&Ray::new(o, d), &mut h, TriangleTest::Watertight), "{o} {d}");
                count += 1;
            }
        }
    }
    assert_eq!(count, 81 * 4);
}
