//! `kinema render --overlay bvh:2` on a known scene draws line pixels exactly where the
//! world's node boxes project: the pixels the overlay changed are compared with the edges of
//! `World`'s TLAS and BLAS boxes at depth 2, projected here with independent pinhole math
//! from the file's camera. A scene without geometry gets no line at all.

use glam::{Quat, Vec3};
use kinema_bvh::NodeLevel;
use kinema_scene::procedural::{box_mesh, torus, SceneBuilder};
use kinema_scene::Material;
use kinema_trace::{Camera, ClipSelection, Preset, World, WorldConfig};
use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::process::Command;

const W: u32 = 160;
const H: u32 = 90;

/// A torus of 2,304 triangles (a BLAS three levels deep) and a ring of 12 boxes (a TLAS of
/// 13 instances, two levels deep), and a camera, written as GLB; `empty`: the camera alone.
fn scene_file(dir: &Path, empty: bool) -> PathBuf {
    let mut b = SceneBuilder::new("boxes");
    let m = b.material(Material::diffuse("white", Vec3::ONE));
    if !empty {
        let torus = b.mesh("torus", torus(1.0, 0.35, 48, 24), Some(m));
        b.instance("torus", None, torus, Vec3::ZERO, Quat::from_rotation_x(0.5), Vec3::ONE);
        let cube = b.mesh("box", box_mesh(Vec3::new(0.2, 0.3, 0.15)), Some(m));
        for i in 0..12 {
            let a = i as f32 * std::f32::consts::TAU / 12.0;
            let at = Vec3::new(2.2 * a.cos(), 0.4 * (a * 2.0).sin(), 2.2 * a.sin());
            b.instance(&format!("box {i}"), None, cube, at, Quat::from_rotation_y(a), Vec3::ONE);
        }
    }
    b.camera("camera", 0.9, Vec3::new(0.8, 3.0, 7.5), Vec3::ZERO);
    let path = dir.join(if empty { "empty.glb" } else { "boxes.glb" });
    std::fs::write(&path, kinema_scene::export::write_glb(&b.finish())).unwrap();
    path
}

fn render(file: &Path, out: &Path, overlay: &str) {
    let o = Command::new(env!("CARGO_BIN_EXE_kinema"))
        .args(["render", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "--size", &format!("{W}x{H}")])
        .args(["--mode", "normals", "--overlay", overlay])
        .output()
        .expect("run kinema");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// Pixels that differ between two renders.
fn changed(a: &Path, b: &Path) -> HashSet<(i64, i64)> {
    let (a, b) = (image::open(a).unwrap().to_rgb8(), image::open(b).unwrap().to_rgb8());
    a.enumerate_pixels()
        .filter(|(x, y, p)| *p != b.get_pixel(*x, *y))
        .map(|(x, y, _)| (i64::from(x), i64::from(y)))
        .collect()
}

/// The pixels the depth-2 box edges of `world` cover, seen by `cam`.
fn projected(world: &World, cam: &Camera) -> HashSet<(i64, i64)> {
    let mut boxes: Vec<(glam::Affine3A, kinema_bvh::Aabb)> = world
        .tlas()
        .node_boxes(NodeLevel::Depth(2))
        .into_iter()
        .map(|b| (glam::Affine3A::IDENTITY, b.bounds))
        .collect();
    for inst in world.instances() {
        let blas = &world.blases()[inst.blas as usize];
        boxes.extend(blas.node_boxes(NodeLevel::Depth(2)).into_iter().map(|b| (inst.world_from_object, b.bounds)));
    }
    let f = (cam.target - cam.position).normalize();
    let r = f.cross(cam.up).normalize();
    let u = r.cross(f);
    let tan = (cam.vfov * 0.5).tan();
    let aspect = W as f32 / H as f32;
    let mut out = HashSet::new();
    for (m, b) in boxes {
        let corner = |i: usize| {
            let pick = |bit: usize, lo: f32, hi: f32| if i & bit != 0 { hi } else { lo };
            m.transform_point3(Vec3::new(
                pick(1, b.min.x, b.max.x),
                pick(2, b.min.y, b.max.y),
                pick(4, b.min.z, b.max.z),
            ))
        };
        for i in 0..8 {
            for bit in [1, 2, 4] {
                if i & bit != 0 {
                    continue;
                }
                let (a, c) = (corner(i), corner(i | bit));
                for k in 0..=400 {
                    let p = a.lerp(c, k as f32 / 400.0) - cam.position;
                    let z = p.dot(f);
                    let x = ((p.dot(r) / (z * tan * aspect) + 1.0) * 0.5 * W as f32).floor() as i64;
                    let y = ((1.0 - p.dot(u) / (z * tan)) * 0.5 * H as f32).floor() as i64;
                    if (0..i64::from(W)).contains(&x) && (0..i64::from(H)).contains(&y) {
                        out.insert((x, y));
                    }
                }
            }
        }
    }
    out
}

fn near(p: (i64, i64), set: &HashSet<(i64, i64)>) -> bool {
    (-1..=1).any(|dx| (-1..=1).any(|dy| set.contains(&(p.0 + dx, p.1 + dy))))
}

#[test]
fn render_overlay_pixels_are_the_projected_node_boxes() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("overlay_projection_cli");
    std::fs::create_dir_all(&dir).unwrap();
    let file = scene_file(&dir, false);
    let (plain, boxes) = (dir.join("plain.png"), dir.join("boxes.png"));
    render(&file, &plain, "none");
    render(&file, &boxes, "bvh:2,nolegend");
    let drawn = changed(&plain, &boxes);
    // The world kinema render traces, made here from the same file and builder.
    let scene = kinema_scene::import_file(&file, &kinema_scene::ImportOptions::default()).unwrap();
    let world = World::posed(&scene, ClipSelection::One(0), 0.0, &WorldConfig::with_preset(Preset::Balanced)).unwrap();
    let cam = Camera::from_scene(&scene, 0, &scene.rest_world_matrices()).unwrap();
    let expected = projected(&world, &cam);
    assert!(expected.len() > 200, "the boxes are in view: {} pixels", expected.len());
    assert!(world.blases().iter().any(|b| !b.node_boxes(NodeLevel::Depth(2)).is_empty()), "a BLAS box at depth 2");
    assert!(!world.tlas().node_boxes(NodeLevel::Depth(2)).is_empty(), "a TLAS box at depth 2");
    let stray: Vec<_> = drawn.iter().filter(|p| !near(**p, &expected)).collect();
    assert!(
        stray.is_empty(),
        "{} pixels changed off every projected edge, e.g. {:?}",
        stray.len(),
        &stray[..stray.len().min(5)]
    );
    // A line pixel can blend to the very colour beneath it; all but a handful are drawn.
    let missed = expected.iter().filter(|p| !near(**p, &drawn)).count();
    assert!(missed * 100 <= expected.len(), "{missed} of {} projected edge pixels not drawn", expected.len());

    let empty = scene_file(&dir, true);
    let (a, b) = (dir.join("empty_plain.png"), dir.join("empty_boxes.png"));
    render(&empty, &a, "none");
    render(&empty, &b, "bvh:2,skeleton");
    assert!(changed(&a, &b).is_empty(), "a scene without geometry has no boxes to draw");
}
