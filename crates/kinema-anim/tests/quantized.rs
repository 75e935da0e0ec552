//! Files as gltfpack writes them by default (KHR_mesh_quantization: integer positions, normals,
//! texture coordinates and weights, with the dequantisation folded into node transforms and
//! inverse bind matrices; animations resampled) pose like the originals they were made from:
//! the posed vertex sets agree to within the quantisation and resampling error, far below what
//! a missed dequantisation (a scale of 2^14) or a dropped influence would give.

#[path = "../../../tests/support/data.rs"]
mod data;
#[path = "../../../tests/support/poses.rs"]
mod poses;

use glam::Vec3;
use kinema_anim::AnimationSet;
use kinema_scene::{import_file, ImportOptions, Scene};
use poses::{diagonal, directed_hausdorff};

fn load(path: &std::path::Path) -> Scene {
    import_file(path, &ImportOptions::default()).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The optimised copy of a sample (tests/data/optimised, made as its README says).
fn optimised(name: &str) -> std::path::PathBuf {
    data::repo_root().join("tests/data/optimised").join(name)
}

/// World-space positions and normals of every deformed vertex of clip `clip` at time `t`.
fn posed(scene: &Scene, clip: usize, t: f32) -> (Vec<Vec3>, Vec<Vec3>) {
    let (_, out) = poses::posed(scene, clip, t);
    let prims = out.meshes.iter().flatten().flat_map(|m| &m.primitives);
    let (mut p, mut n) = (Vec::new(), Vec::new());
    for prim in prims {
        p.extend_from_slice(&prim.positions);
        n.extend_from_slice(&prim.normals);
    }
    (p, n)
}

/// For each vertex of `a`, the smallest angle between its normal and the normal of a vertex of
/// `b` within `radius` (seams hold several vertices at one position with different normals);
/// returns the largest such angle (radians).
fn worst_normal_angle(pa: &[Vec3], na: &[Vec3], pb: &[Vec3], nb: &[Vec3], radius: f32) -> f32 {
    let r2 = radius * radius;
    pa.iter()
        .zip(na)
        .map(|(p, n)| {
            pb.iter()
                .zip(nb)
                .filter(|(q, _)| p.distance_squared(**q) <= r2)
                .map(|(_, m)| n.angle_between(*m))
                .fold(std::f32::consts::PI, f32::min)
        })
        .fold(0.0, f32::max)
}

/// Poses both files over each clip (matched by name, else by index) at `times` (fractions of
/// the clip) and checks the vertex sets agree to `tol` of the bounding diagonal both ways, and
/// that the normals of matching vertices agree to within `normal_tol` radians (`None` for a
/// file without NORMAL, whose computed normals depend on how vertices are shared, which
/// gltfpack changes).
fn poses_match(original: &Scene, packed: &Scene, tol: f32, normal_tol: Option<f32>) -> f32 {
    let a0 = AnimationSet::new(original).expect("clips");
    let a1 = AnimationSet::new(packed).expect("clips");
    assert_eq!(a0.clips.len(), a1.clips.len(), "gltfpack keeps every clip");
    let mut worst = 0.0f32;
    for (c0, clip) in a0.clips.iter().enumerate() {
        let c1 = a1.clips.iter().position(|k| k.name == clip.name).unwrap_or(c0);
        for f in [0.0, 0.3, 0.65, 1.0] {
            let t = f * clip.duration;
            let (p0, n0) = posed(original, c0, t);
            let (p1, n1) = posed(packed, c1, t);
            assert!(!p0.is_empty() && !p1.is_empty(), "both files deform vertices");
            let diag = diagonal(&p0);
            let (d01, i, j) = directed_hausdorff(&p0, &p1);
            let (d10, _, _) = directed_hausdorff(&p1, &p0);
            let rel = d01.max(d10) / diag;
            assert!(rel < tol, "clip {c0} t {t}: posed vertices differ by {rel} of the diagonal (vertex {i} vs {j})");
            if let Some(normal_tol) = normal_tol {
                let angle = worst_normal_angle(&p0, &n0, &p1, &n1, 2.0 * tol * diag);
                assert!(angle < normal_tol, "clip {c0} t {t}: a normal is off by {angle} rad");
            }
            worst = worst.max(rel);
        }
    }
    worst
}

/// Every vertex's base-colour texture coordinate (after the material's KHR_texture_transform,
/// which is how gltfpack dequantises UVs), with its rest position.
fn textured_vertices(scene: &Scene) -> Vec<(Vec3, glam::Vec2)> {
    let mut out = Vec::new();
    for p in scene.meshes.iter().flat_map(|m| &m.primitives) {
        let tex = p.material.and_then(|m| scene.materials[m].base_color_texture.as_ref());
        let Some(tex) = tex else { continue };
        for (pos, uv) in p.positions.iter().zip(&p.uvs) {
            out.push((*pos, tex.transform.map_or(*uv, |t| t.apply(*uv))));
        }
    }
    out
}

/// The quantised UVs, through the texture transform gltfpack adds, land where the original's
/// do: for each original vertex, a packed vertex near its rest position has nearly its UV.
#[test]
fn quantised_texture_coordinates_address_the_same_texels() {
    for (sample, packed) in [("CesiumMan/CesiumMan.glb", "CesiumMan.gltfpack.glb"), ("Fox/Fox.glb", "Fox.gltfpack.glb")]
    {
        let (a, b) = (load(&data::gltf_sample(sample)), load(&optimised(packed)));
        let (ta, tb) = (textured_vertices(&a), textured_vertices(&b));
        assert!(!ta.is_empty() && !tb.is_empty(), "{sample}: textured vertices");
        // Rest positions of the packed file are in its quantised grid; compare in a common
        // frame through the bounding boxes (both cover the same mesh).
        let frame = |v: &[(Vec3, glam::Vec2)]| {
            let (lo, hi) = v.iter().fold((Vec3::MAX, Vec3::MIN), |(lo, hi), (p, _)| (lo.min(*p), hi.max(*p)));
            (lo, (hi - lo).max(Vec3::splat(1e-9)))
        };
        let ((la, sa), (lb, sb)) = (frame(&ta), frame(&tb));
        let mut worst = 0.0f32;
        for (p, uv) in &ta {
            let q = (*p - la) / sa;
            let best = tb
                .iter()
                .filter(|(r, _)| ((*r - lb) / sb).distance(q) < 2e-3)
                .map(|(_, w)| w.distance(*uv))
                .fold(f32::MAX, f32::min);
            worst = worst.max(best);
        }
        assert!(worst < 2e-3, "{sample}: a UV is off by {worst}");
        eprintln!("{sample}: worst UV difference {worst:.2e}");
    }
}

#[test]
fn gltfpack_default_output_imports_without_warnings_about_normals() {
    for name in ["Fox.gltfpack.glb", "CesiumMan.gltfpack.glb", "RiggedFigure.gltfpack.glb"] {
        let scene = load(&optimised(name));
        assert!(scene.warnings.iter().all(|w| !w.contains("normals were not unit")), "{name}: {:?}", scene.warnings);
        for p in scene.meshes.iter().flat_map(|m| &m.primitives) {
            assert!(p.normals.iter().all(|n| (n.length() - 1.0).abs() < 1e-5), "{name}: normals renormalised");
        }
    }
}

/// Fox without resampling (`-af 0`): only quantisation separates it from the original.
#[test]
fn quantised_fox_poses_like_the_original() {
    let original = load(&data::gltf_sample("Fox/Fox.glb"));
    let packed = load(&optimised("Fox.gltfpack-af0.glb"));
    let worst = poses_match(&original, &packed, 2e-3, None);
    eprintln!("Fox (quantised only): worst posed vertex distance {worst:.2e} of the diagonal");
}

/// Draco-compressed (`gltf-transform draco`: positions quantised to 14 bits inside the
/// stream, the clips untouched): poses like the original to within that quantisation.
#[test]
fn draco_compressed_files_pose_like_the_originals() {
    for (sample, packed) in
        [("Fox/Fox.glb", "Fox.draco.glb"), ("RiggedFigure/RiggedFigure.glb", "RiggedFigure-seq.draco.glb")]
    {
        let worst = poses_match(&load(&data::gltf_sample(sample)), &load(&optimised(packed)), 2e-3, None);
        eprintln!("{packed}: worst posed vertex distance {worst:.2e} of the diagonal");
    }
}

/// Fox as gltfpack writes it by default: its clips are also resampled at 30 Hz, which moves
/// the fast Walk and Run poses between keys by up to 1.2 % of the diagonal (measured; the
/// `-af 0` file above, quantised the same way, stays within 0.03 %). A missed dequantisation
/// or a dropped influence would be off by far more.
#[test]
fn quantised_and_resampled_fox_poses_close_to_the_original() {
    let original = load(&data::gltf_sample("Fox/Fox.glb"));
    let packed = load(&optimised("Fox.gltfpack.glb"));
    let worst = poses_match(&original, &packed, 2.5e-2, None);
    eprintln!("Fox (quantised, resampled): worst posed vertex distance {worst:.2e} of the diagonal");
}

/// CesiumMan (i8 normals) and RiggedFigure as gltfpack writes them by default: quantised,
/// clips resampled (their keys are slow enough that it stays within quantisation error).
#[test]
fn quantised_cesium_man_and_rigged_figure_pose_like_the_originals() {
    for (sample, packed) in [
        ("CesiumMan/CesiumMan.glb", "CesiumMan.gltfpack.glb"),
        ("RiggedFigure/RiggedFigure.glb", "RiggedFigure.gltfpack.glb"),
        // Also meshopt-compressed (KHR_meshopt_compression, octahedral normals, quaternion
        // rotations: `gltfpack -cz`).
        ("RiggedFigure/RiggedFigure.glb", "RiggedFigure-cz.meshopt.glb"),
    ] {
        let worst = poses_match(&load(&data::gltf_sample(sample)), &load(&optimised(packed)), 2e-3, Some(0.2));
        eprintln!("{sample}: worst posed vertex distance {worst:.2e} of the diagonal");
    }
}

/// `Scene::rest_bounds` skins skinned meshes by their joints at rest, so a gltfpack file
/// (positions in a 14-bit grid, the dequantisation folded into the inverse bind matrices)
/// reports the original's bounds in scene units, not the grid's.
#[test]
fn rest_bounds_of_a_quantised_skinned_file_are_in_scene_units() {
    for (sample, packed) in
        [("CesiumMan/CesiumMan.glb", "CesiumMan.gltfpack.glb"), ("Fox/Fox.glb", "Fox.gltfpack-af0.glb")]
    {
        let (a, b) = (load(&data::gltf_sample(sample)).rest_bounds(), load(&optimised(packed)).rest_bounds());
        let diag = (a.max - a.min).length();
        let off = (a.min - b.min).abs().max((a.max - b.max).abs()).max_element() / diag;
        assert!(
            off < 2e-3,
            "{sample}: rest bounds {:?}..{:?} vs {:?}..{:?} ({off} of the diagonal)",
            a.min,
            a.max,
            b.min,
            b.max
        );
    }
}
