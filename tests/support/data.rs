//! Where test data lives (std only, so every test crate of the workspace can include this file
//! with `#[path]`):
//!
//! - `tests/data/gltf/`: the animated glTF samples, copied into the repository with their
//!   licences (always present): [`gltf_sample`].
//! - `tests/data/bench/MANIFEST.md`: the standard rays and the reference checksums of the
//!   benchmark meshes: [`bench_manifest`].
//! - the sphere flakes of the benchmark set, generated on demand: [`bench_mesh`].
//! - the other, large benchmark meshes of `../shared/bench` (optional): [`shared_bench`]. When
//!   absent they are skipped with a `SKIPPED` line on stderr, except under CI (`CI=true`),
//!   where a missing file fails the test. `KINEMA_SHARED=DIR` moves the shared root (to try the
//!   suite as a clone without `../shared`: `KINEMA_SHARED=/nonexistent cargo test --workspace`).
#![allow(dead_code)]

use std::io::Write;
use std::path::{Path, PathBuf};

/// The repository root: the first folder above this crate that holds `tests/data/gltf`.
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .ancestors()
        .find(|d| d.join("tests/data/gltf").is_dir())
        .expect("tests/data/gltf in the repository")
        .to_path_buf()
}

/// An animated sample of `tests/data/gltf` (`rel` like `"Fox/Fox.glb"`).
pub fn gltf_sample(rel: &str) -> PathBuf {
    let path = repo_root().join("tests/data/gltf").join(rel);
    assert!(path.exists(), "test sample missing from the repository: {}", path.display());
    path
}

/// `tests/data/bench/MANIFEST.md`: a copy of `../shared/bench/MANIFEST.md`.
pub fn bench_manifest() -> PathBuf {
    repo_root().join("tests/data/bench/MANIFEST.md")
}

/// The optional developer data: `$KINEMA_SHARED`, else `../shared` beside the repository.
pub fn shared_root() -> PathBuf {
    match std::env::var_os("KINEMA_SHARED") {
        Some(dir) if !dir.is_empty() => PathBuf::from(dir),
        _ => repo_root().join("../shared"),
    }
}

/// Whether this runs under CI (`CI=true`, as CI services set it; `.ci/run` sets it too).
pub fn in_ci() -> bool {
    std::env::var("CI").is_ok_and(|v| v.eq_ignore_ascii_case("true") || v == "1")
}

/// `crate::test_name`, for skip notices (libtest names each test's thread after the test).
fn test_name() -> String {
    let thread = std::thread::current();
    format!("{}::{}", env!("CARGO_CRATE_NAME"), thread.name().unwrap_or("?"))
}

/// Announces a skipped test on stderr, past libtest's capture (so it shows even when the
/// test passes); under CI it fails the test instead.
#[track_caller]
pub fn skip(reason: &str) {
    let test = test_name();
    assert!(!in_ci(), "{test}: {reason}, and under CI (CI=true) that is a failure, not a skip");
    let _ = writeln!(std::io::stderr(), "SKIPPED {test}: {reason}");
}

/// `../shared/bench/REL` when present; else `None` after a `SKIPPED` notice (a failure under CI).
#[track_caller]
pub fn shared_bench(rel: &str) -> Option<PathBuf> {
    shared_file(&format!("bench/{rel}"))
}

/// `../shared/REL` when present; else `None` after a `SKIPPED` notice (a failure under CI).
#[track_caller]
pub fn shared_file(rel: &str) -> Option<PathBuf> {
    let path = shared_root().join(rel);
    if path.exists() {
        return Some(path);
    }
    skip(&format!("{} absent (optional data from ../shared, see README, \"Test data\")", path.display()));
    None
}

/// A benchmark mesh by file name: the sphere flakes generated (always there), the others from
/// [`shared_bench`].
#[track_caller]
pub fn bench_mesh(file: &str) -> Option<PathBuf> {
    match file {
        "sphereflake_d3.glb" => Some(generated_sphere_flake(3)),
        "sphereflake_d4.glb" => Some(generated_sphere_flake(4)),
        _ => shared_bench(file),
    }
}

/// The triangles of the benchmark sphere flake of `depth` (`sphereflake_dN.glb` of
/// `../shared/bench`, tinybvh's `sphere_flake` layout): each sphere is a cube of 6 faces of
/// 7x7 quads pushed onto the sphere (588 triangles), with six children of half its radius
/// (at 1.55 radii along +x, 1.5 radii along the others); the root has radius 1.5 at the
/// origin. Depth 3 has 259 spheres (152,292 triangles), depth 4 1555 (914,340). Non-indexed:
/// triangle i is vertices 3i..3i+2.
pub fn sphere_flake_triangles(depth: u32) -> Vec<[f32; 3]> {
    let mut unit = Vec::with_capacity(384);
    for f in 0..6 {
        for u in 0..8 {
            for v in 0..8 {
                let (u, v) = (u as f32, v as f32);
                let p = [[u, v, 0.0], [u, 0.0, v], [0.0, u, v], [u, v, 7.0], [u, 7.0, v], [7.0, u, v]][f];
                let q = p.map(|c| c - 3.5);
                let len = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2]).sqrt();
                unit.push(q.map(|c| c / len));
            }
        }
    }
    let mut out = Vec::new();
    flake(&mut out, &unit, [0.0; 3], 1.5, 0, depth);
    out
}

fn flake(out: &mut Vec<[f32; 3]>, unit: &[[f32; 3]], c: [f32; 3], s: f32, d: u32, depth: u32) {
    let p = |i: usize| [unit[i][0] * s + c[0], unit[i][1] * s + c[1], unit[i][2] * s + c[2]];
    for face in 0..6 {
        for u in 0..7 {
            for v in 0..7 {
                let i = face * 64 + u * 8 + v;
                out.extend([p(i), p(i + 8), p(i + 1), p(i + 1), p(i + 9), p(i + 8)]);
            }
        }
    }
    if d < depth {
        let [x, y, z] = c;
        for child in [
            [x + s * 1.55, y, z],
            [x - s * 1.5, y, z],
            [x, y + s * 1.5, z],
            [x, y - s * 1.5, z],
            [x, y, z + s * 1.5],
            [x, y, z - s * 1.5],
        ] {
            flake(out, unit, child, s * 0.5, d + 1, depth);
        }
    }
}

/// A GLB of one non-indexed mesh with POSITION only (the layout of the benchmark meshes).
pub fn positions_glb(name: &str, positions: &[[f32; 3]]) -> Vec<u8> {
    let mut min = [f32::INFINITY; 3];
    let mut max = [f32::NEG_INFINITY; 3];
    for p in positions {
        for a in 0..3 {
            min[a] = min[a].min(p[a]);
            max[a] = max[a].max(p[a]);
        }
    }
    let bin: Vec<u8> = positions.iter().flatten().flat_map(|c| c.to_le_bytes()).collect();
    let mut json = format!(
        concat!(
            r#"{{"asset":{{"version":"2.0","generator":"kinema tests/support/data.rs"}},"scene":0,"#,
            r#""scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0,"name":"{name}"}}],"#,
            r#""meshes":[{{"name":"{name}","primitives":[{{"attributes":{{"POSITION":0}},"mode":4}}]}}],"#,
            r#""buffers":[{{"byteLength":{len}}}],"#,
            r#""bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":{len},"target":34962}}],"#,
            r#""accessors":[{{"bufferView":0,"componentType":5126,"count":{count},"type":"VEC3","#,
            r#""min":[{min0},{min1},{min2}],"max":[{max0},{max1},{max2}]}}]}}"#
        ),
        name = name,
        len = bin.len(),
        count = positions.len(),
        min0 = min[0],
        min1 = min[1],
        min2 = min[2],
        max0 = max[0],
        max1 = max[1],
        max2 = max[2],
    )
    .into_bytes();
    json.resize(json.len().next_multiple_of(4), b' ');
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut glb = Vec::with_capacity(total);
    glb.extend(b"glTF");
    glb.extend(2u32.to_le_bytes());
    glb.extend((total as u32).to_le_bytes());
    glb.extend((json.len() as u32).to_le_bytes());
    glb.extend(b"JSON");
    glb.extend(json);
    glb.extend((bin.len() as u32).to_le_bytes());
    glb.extend(b"BIN\0");
    glb.extend(bin);
    glb
}

/// `sphereflake_d{depth}.glb`, generated once into the target folder (written under a
/// temporary name and renamed, so tests running at once never read half a file).
pub fn generated_sphere_flake(depth: u32) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("generated");
    std::fs::create_dir_all(&dir).expect("create the generated-data folder");
    let name = format!("sphereflake_d{depth}");
    let path = dir.join(format!("{name}.glb"));
    let glb = positions_glb(&name, &sphere_flake_triangles(depth));
    if std::fs::read(&path).is_ok_and(|old| old == glb) {
        return path;
    }
    let tmp = dir.join(format!(".{name}.{}.{:?}.tmp", std::process::id(), std::thread::current().id()));
    std::fs::write(&tmp, &glb).expect("write the generated sphere flake");
    std::fs::rename(&tmp, &path).expect("move the generated sphere flake in place");
    path
}
