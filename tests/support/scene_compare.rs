//! Compares two imported scenes: everything decoding could change, exactly or to within a
//! tolerance per number (std and kinema-scene only, so test crates include it with `#[path]`).
#![allow(dead_code)]

use kinema_scene::{import_file, ImportOptions, Scene};
use std::path::PathBuf;

/// A file of `tests/data/optimised` (made as its README says).
pub fn optimised(name: &str) -> PathBuf {
    super::data::repo_root().join("tests/data/optimised").join(name)
}

/// Imports a file of `tests/data/optimised`, panicking with the error.
pub fn load(name: &str) -> Scene {
    let path = optimised(name);
    import_file(&path, &ImportOptions::default()).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Everything the scene holds that decoding could change, as text (`{:?}` prints each f32
/// exactly, so equal text means equal bits). Textures by size only (images are not
/// compressed by the extension, and their pixels would make the text huge).
///
/// Node transforms are compared apart, to 1e-6 ([`same_transforms`]): glTF-Transform writes
/// a node's matrix as translation, rotation and scale.
pub fn fingerprint(s: &Scene) -> Vec<(String, String)> {
    let textures: Vec<_> = s.textures.iter().map(|t| (t.width, t.height)).collect();
    let mut nodes = s.nodes.clone();
    for n in &mut nodes {
        n.local = kinema_scene::LocalTransform::Matrix(glam::Mat4::IDENTITY);
    }
    vec![
        ("nodes".into(), format!("{nodes:?}")),
        ("roots".into(), format!("{:?}", s.roots)),
        ("meshes".into(), format!("{:?}", s.meshes)),
        ("skins".into(), format!("{:?}", s.skins)),
        ("clips".into(), format!("{:?}", s.clips)),
        ("materials".into(), format!("{:?}", s.materials)),
        ("textures".into(), format!("{textures:?}")),
    ]
}

pub fn same_transforms(a: &Scene, b: &Scene) -> bool {
    a.nodes.len() == b.nodes.len()
        && a.nodes.iter().zip(&b.nodes).all(|(x, y)| x.local.matrix().abs_diff_eq(y.local.matrix(), 1e-6))
}

/// Runs of number characters, and every other character on its own.
pub fn tokens(s: &str) -> Vec<&str> {
    let num = |c: char| c.is_ascii_digit() || matches!(c, '.' | '-' | '+' | 'e' | 'E');
    let mut out = Vec::new();
    let mut start = 0;
    for (i, c) in s.char_indices() {
        if !num(c) {
            if start < i {
                out.push(&s[start..i]);
            }
            out.push(&s[i..i + c.len_utf8()]);
            start = i + c.len_utf8();
        }
    }
    if start < s.len() {
        out.push(&s[start..]);
    }
    out
}

/// Compares two fingerprints token by token: text exactly, numbers to within `tol`.
/// Returns how many numbers differed, and by how much at most.
pub fn compare(what: &str, x: &str, y: &str, tol: f64) -> (usize, f64) {
    let (a, b) = (tokens(x), tokens(y));
    assert_eq!(a.len(), b.len(), "{what}: different shapes");
    let (mut n, mut worst) = (0, 0.0f64);
    for (i, (p, q)) in a.iter().zip(&b).enumerate() {
        if p == q {
            continue;
        }
        let (Ok(u), Ok(v)) = (p.parse::<f64>(), q.parse::<f64>()) else {
            panic!("{what}: token {i} differs: {p:?} vs {q:?} (...{}...)", a[i.saturating_sub(20)..i + 1].concat());
        };
        let d = (u - v).abs();
        assert!(
            d <= tol,
            "{what}: token {i} is {u} vs {v} (off by {d}, over {tol}): ...{}",
            a[i.saturating_sub(30)..i + 1].concat()
        );
        n += 1;
        worst = worst.max(d);
    }
    (n, worst)
}

/// The compressed file imports to the reference's scene: exactly where `tol` is 0 (lossless
/// streams), else every number within `tol` (the filters are specified to one unit in the
/// last place of their integer output: 1/127 for 8-bit octahedral normals, 1/32767 for
/// quaternions; meshoptimizer's SIMD C++ and its JavaScript decoder differ by that much).
pub fn assert_same_scene(compressed: &str, reference: &str, tol: f64) {
    let (a, b) = (load(compressed), load(reference));
    assert!(same_transforms(&a, &b), "{compressed} vs {reference}: node transforms differ");
    assert!(a.meshes.iter().flat_map(|m| &m.primitives).any(|p| !p.positions.is_empty()), "{compressed}: has geometry");
    for ((what, x), (_, y)) in fingerprint(&a).into_iter().zip(fingerprint(&b)) {
        let (n, worst) = compare(&format!("{compressed} vs {reference}: {what}"), &x, &y, tol);
        if n > 0 {
            eprintln!("{compressed}: {what}: {n} numbers differ from the reference, by at most {worst:.3e}");
        }
    }
    let about_compression = a.warnings.iter().filter(|w| w.contains("compression")).collect::<Vec<_>>();
    assert!(about_compression.is_empty(), "{compressed}: {about_compression:?}");
}

/// One unit in the last place of an 8-bit normalised integer, and a little for the
/// renormalisation of normals after it.
pub const ULP8: f64 = 1.05 / 127.0;
