//! The box overlay draws exactly where the world's node boxes project: every line pixel lies
//! on an edge projected here with independent pinhole math, and every such edge is drawn.
//! A scene without geometry draws nothing; hidden edges are dimmed, not dropped.

use glam::{Quat, Vec3};
use kinema_bvh::{Aabb, NodeLevel};
use kinema_scene::procedural::{box_mesh, SceneBuilder};
use kinema_scene::Material;
use kinema_trace::overlay::{draw_overlay, OverlayLines, OverlaySpec};
use kinema_trace::{Camera, ClipSelection, World, WorldConfig};

const W: u32 = 160;
const H: u32 = 100;

fn world_of(meshes: &[(Vec3, Vec3)]) -> World {
    let mut b = SceneBuilder::new("boxes");
    let m = b.material(Material::diffuse("white", Vec3::ONE));
    for (i, &(at, half)) in meshes.iter().enumerate() {
        let mesh = b.mesh(&format!("box {i}"), box_mesh(half), Some(m));
        b.instance(&format!("box {i}"), None, mesh, at, Quat::from_rotation_y(0.3 * i as f32), Vec3::ONE);
    }
    let scene = b.finish();
    let config = WorldConfig { default_light: false, ..Default::default() };
    World::posed(&scene, ClipSelection::One(0), 0.0, &config).unwrap()
}

/// Pixels an edge from `a` to `b` covers, projected with the camera's look-at basis by hand.
fn expected_pixels(cam: &Camera, edges: &[(Vec3, Vec3)], (w, h): (u32, u32)) -> Vec<(i64, i64)> {
    let f = (cam.target - cam.position).normalize();
    let r = f.cross(cam.up).normalize();
    let u = r.cross(f);
    let tan = (cam.vfov * 0.5).tan();
    let aspect = w as f32 / h as f32;
    let mut out = Vec::new();
    for &(a, b) in edges {
        for k in 0..=400 {
            let p = a.lerp(b, k as f32 / 400.0) - cam.position;
            let z = p.dot(f);
            assert!(z > 0.1, "the test scene is in front of the camera");
            let x = (p.dot(r) / (z * tan * aspect) + 1.0) * 0.5 * w as f32;
            let y = (1.0 - p.dot(u) / (z * tan)) * 0.5 * h as f32;
            out.push((x.floor() as i64, y.floor() as i64));
        }
    }
    out
}

/// The 12 edges of every box, world space (a BLAS box under its instance's transform).
fn world_edges(world: &World, level: NodeLevel) -> Vec<(Vec3, Vec3)> {
    let mut boxes: Vec<(glam::Affine3A, Aabb)> =
        world.tlas().node_boxes(level).into_iter().map(|b| (glam::Affine3A::IDENTITY, b.bounds)).collect();
    for inst in world.instances() {
        let blas = &world.blases()[inst.blas as usize];
        boxes.extend(blas.node_boxes(level).into_iter().map(|b| (inst.world_from_object, b.bounds)));
    }
    let mut edges = Vec::new();
    for (m, b) in boxes {
        let c: Vec<Vec3> = (0..8)
            .map(|i: usize| {
                let v = Vec3::new(
                    if i & 1 != 0 { b.max.x } else { b.min.x },
                    if i & 2 != 0 { b.max.y } else { b.min.y },
                    if i & 4 != 0 { b.max.z } else { b.min.z },
                );
                m.transform_point3(v)
            })
            .collect();
        for i in 0..8 {
            for bit in [1, 2, 4] {
                if i & bit == 0 {
                    edges.push((c[i], c[i | bit]));
                }
            }
        }
    }
    edges
}

/// The pixels `spec` draws over a black `W x H` trace shown at `scale` times its size.
fn drawn_at(spec: &str, world: &World, cam: &Camera, scale: u32) -> (Vec<(i64, i64)>, Vec<u8>) {
    let spec: OverlaySpec = spec.parse().unwrap();
    let lines = OverlayLines::gather(world, &kinema_anim::Skeleton::default(), &spec);
    let (w, h) = (W * scale, H * scale);
    let (rgba, size, _) = draw_overlay(&lines, &spec, world, cam, vec![0; (W * H * 4) as usize], (W, H), (w, h));
    assert_eq!(size, (w, h));
    let px = (0..w * h).filter(|&i| rgba[i as usize * 4..i as usize * 4 + 3] != [0, 0, 0]);
    (px.map(|i| (i64::from(i % w), i64::from(i / w))).collect(), rgba)
}

fn drawn(spec: &str, world: &World, cam: &Camera) -> (Vec<(i64, i64)>, Vec<u8>) {
    drawn_at(spec, world, cam, 1)
}

fn near(p: (i64, i64), set: &std::collections::HashSet<(i64, i64)>) -> bool {
    (-1..=1).any(|dx| (-1..=1).any(|dy| set.contains(&(p.0 + dx, p.1 + dy))))
}

#[test]
fn line_pixels_are_where_the_node_boxes_project() {
    let world = world_of(&[
        (Vec3::new(-1.5, 0.0, 0.0), Vec3::splat(0.6)),
        (Vec3::new(1.2, 0.3, -0.5), Vec3::new(0.4, 0.9, 0.5)),
    ]);
    let cam = Camera::look_at(Vec3::new(0.5, 2.0, 7.0), Vec3::ZERO, 0.8);
    let cases = [
        ("bvh:0,nolegend", NodeLevel::Depth(0), 1),
        ("bvh:1,nolegend", NodeLevel::Depth(1), 1),
        ("bvh:leaves,nolegend", NodeLevel::Leaves, 1),
        // Drawn at three times the traced size (the viewer's upscaled display).
        ("bvh:leaves,nolegend", NodeLevel::Leaves, 3),
    ];
    for (spec, level, scale) in cases {
        let edges = world_edges(&world, level);
        assert!(!edges.is_empty());
        let (w, h) = (i64::from(W * scale), i64::from(H * scale));
        let inside = |&(x, y): &(i64, i64)| x >= 0 && y >= 0 && x < w && y < h;
        let expected: std::collections::HashSet<_> =
            expected_pixels(&cam, &edges, (W * scale, H * scale)).into_iter().filter(inside).collect();
        let (got, _) = drawn_at(spec, &world, &cam, scale);
        let got: std::collections::HashSet<_> = got.into_iter().collect();
        let stray: Vec<_> = got.iter().filter(|p| !near(**p, &expected)).collect();
        let missed: Vec<_> = expected.iter().filter(|p| !near(**p, &got)).collect();
        let what = format!("{spec} x{scale}");
        assert!(
            stray.is_empty(),
            "{what}: {} pixels drawn off every edge, e.g. {:?}",
            stray.len(),
            &stray[..stray.len().min(5)]
        );
        assert!(
            missed.is_empty(),
            "{what}: {} edge pixels not drawn, e.g. {:?}",
            missed.len(),
            &missed[..missed.len().min(5)]
        );
        assert!(got.len() > 50, "{what}: only {} pixels", got.len());
    }
}

#[test]
fn hidden_edges_are_dimmed_and_an_empty_scene_draws_nothing() {
    // One box seen face-on from the front: its back edges are behind its front face.
    let world = world_of(&[(Vec3::ZERO, Vec3::splat(1.0))]);
    let cam = Camera::look_at(Vec3::new(0.4, 0.5, 6.0), Vec3::ZERO, 0.7);
    let (_, rgba) = drawn("blas:0,nolegend", &world, &cam);
    let levels: std::collections::BTreeSet<u8> = rgba.chunks(4).map(|p| p[1]).filter(|&g| g > 0).collect();
    let full = *levels.iter().max().unwrap();
    assert!(levels.iter().any(|&g| g < full / 2), "no dimmed pixels: {levels:?}");
    let empty = world_of(&[]);
    let (got, _) = drawn("bvh:leaves,skeleton", &empty, &cam);
    assert!(got.is_empty(), "{} pixels on an empty scene", got.len());
    // Huge coordinates and a camera inside the box: clipped, no panic, still lines.
    let huge = world_of(&[(Vec3::splat(1e30), Vec3::splat(1e29)), (Vec3::ZERO, Vec3::splat(20.0))]);
    let (got, _) = drawn("bvh:leaves,nolegend", &huge, &Camera::look_at(Vec3::ZERO, Vec3::Z, 1.0));
    assert!(!got.is_empty());
}
