//! Every animated sample, run through the optimisers users run, poses like the original:
//! gltfpack (its default quantisation, `-c`, `-cc`) and glTF-Transform (`quantize`, `meshopt`,
//! `draco`), at four times of every clip, within the quantisation error (a fraction of the
//! bounding diagonal; a missed dequantisation, a dropped influence or a wrongly decoded stream
//! is off by far more).
//!
//! The optimisers come from npm at pinned versions (`tests/tools/install-gltf-tools.sh`, which
//! `.ci/run` runs first); `KINEMA_GLTF_TOOLS=DIR` points at another folder holding `gltfpack`
//! and `gltf-transform`. Without them the test says so and skips, except under CI, where a
//! missing tool fails it.
//!
//! gltfpack runs with `-af 0` (clips kept as they are): its default resampling at 30 Hz moves
//! fast clips between keys by more than quantisation does (`quantized.rs` tests the resampled
//! default separately, with the tolerance that needs).

#[path = "../../../tests/support/data.rs"]
mod data;
#[path = "../../../tests/support/poses.rs"]
mod poses;

use kinema_anim::AnimationSet;
use kinema_scene::{import_file, ImportOptions, Scene};
use poses::{diagonal, directed_hausdorff, world_vertices};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The folder holding the optimisers, or `None` after a skip notice.
fn tools() -> Option<PathBuf> {
    let dir = match std::env::var_os("KINEMA_GLTF_TOOLS") {
        Some(d) if !d.is_empty() => PathBuf::from(d),
        _ => data::repo_root().join("fuzz/.tools/node_modules/.bin"),
    };
    if dir.join("gltfpack").exists() && dir.join("gltf-transform").exists() {
        return Some(dir);
    }
    data::skip(&format!(
        "gltfpack and gltf-transform not in {} (run tests/tools/install-gltf-tools.sh)",
        dir.display()
    ));
    None
}

/// The variants: a name and the command that writes `out` from `input`.
fn variants(tools: &Path, input: &Path, out: &Path) -> Vec<(&'static str, Command)> {
    let pack = |flags: &[&str]| {
        let mut c = Command::new(tools.join("gltfpack"));
        c.arg("-i").arg(input).arg("-o").arg(out).args(["-af", "0"]).args(flags);
        c
    };
    let transform = |op: &str| {
        let mut c = Command::new(tools.join("gltf-transform"));
        c.arg(op).arg(input).arg(out);
        c
    };
    vec![
        ("gltfpack", pack(&[])),
        ("gltfpack -c", pack(&["-c"])),
        ("gltfpack -cc", pack(&["-cc"])),
        ("gltf-transform quantize", transform("quantize")),
        ("gltf-transform meshopt", transform("meshopt")),
        ("gltf-transform draco", transform("draco")),
    ]
}

fn load(path: &Path) -> Scene {
    import_file(path, &ImportOptions::default()).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The largest distance, as a fraction of the original's bounding diagonal, between the two
/// files' posed vertex sets (both ways) at `fractions` of every clip (clips matched by name,
/// else by index; the rest pose for a file without clips).
fn worst_pose_difference(original: &Scene, variant: &Scene, fractions: &[f32]) -> f32 {
    let (a0, a1) = (AnimationSet::new(original).expect("clips"), AnimationSet::new(variant).expect("clips"));
    assert_eq!(a0.clips.len(), a1.clips.len(), "every clip kept");
    let clips: Vec<(usize, usize, f32)> = if a0.clips.is_empty() {
        vec![(0, 0, 0.0)]
    } else {
        let index = |c0: usize, name: &str| a1.clips.iter().position(|k| k.name == name).unwrap_or(c0);
        a0.clips.iter().enumerate().map(|(c0, c)| (c0, index(c0, &c.name), c.duration)).collect()
    };
    let mut worst = 0.0f32;
    for (c0, c1, duration) in clips {
        for &f in fractions {
            let (p0, p1) = (world_vertices(original, c0, f * duration), world_vertices(variant, c1, f * duration));
            assert!(!p0.is_empty() && !p1.is_empty(), "both files have vertices");
            let diag = diagonal(&p0).max(1e-6);
            let d = directed_hausdorff(&p0, &p1).0.max(directed_hausdorff(&p1, &p0).0);
            worst = worst.max(d / diag);
        }
    }
    worst
}

/// Quantisation error allowed, as a fraction of the diagonal: gltfpack's and glTF-Transform's
/// default 14-bit positions are 6e-5 of the mesh's extent, 8-bit skin weights and 16-bit
/// rotations add a little where bones move far (measured worst: see the test's output).
const TOLERANCE: f32 = 2e-3;

/// Variants whose clips a conforming player must play differently between keys, so only the
/// clip's ends are compared: BoxAnimated turns its box by exactly 180 degrees between two
/// rotation keys, (0, 0, 0, -1) and (1, 0, 0, 4.5e-11). The original's dot product is
/// -4.5e-11, so the shortest-path rule (negate when negative, as three.js and the glTF
/// sample viewer do) turns it one way; gltfpack's 16-bit rotations round w to 0, the dot
/// product becomes 0, and the same rule turns it the other way (7 % of the diagonal apart at
/// the halfway time). gltfpack's `-cc` and glTF-Transform keep the sign.
const AMBIGUOUS_TURNS: [(&str, &str); 2] = [("BoxAnimated", "gltfpack"), ("BoxAnimated", "gltfpack -c")];

#[test]
fn optimised_variants_of_every_sample_pose_like_the_original() {
    let Some(tools) = tools() else { return };
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("optimiser_variants");
    std::fs::create_dir_all(&dir).expect("temp dir");
    let samples = std::fs::read_dir(data::repo_root().join("tests/data/gltf")).expect("samples");
    let mut inputs: Vec<PathBuf> = samples
        .flatten()
        .filter(|e| e.path().is_dir())
        .filter_map(|e| {
            let files = std::fs::read_dir(e.path()).ok()?;
            files.flatten().map(|f| f.path()).find(|p| p.extension().is_some_and(|x| x == "glb" || x == "gltf"))
        })
        .collect();
    inputs.sort();
    assert!(inputs.len() >= 10, "the samples of tests/data/gltf: {inputs:?}");
    let mut failures = Vec::new();
    for input in &inputs {
        let original = load(input);
        let stem = input.file_stem().and_then(|s| s.to_str()).unwrap_or("sample");
        // One output path, rewritten by each variant in turn (each is read before the next runs).
        let out = dir.join(format!("{stem}.glb"));
        for (name, mut command) in variants(&tools, input, &out) {
            let _ = std::fs::remove_file(&out);
            let run = command.output().expect("runs the optimiser");
            assert!(run.status.success(), "{name} on {stem}: {}", String::from_utf8_lossy(&run.stderr));
            let variant = load(&out);
            let ambiguous = AMBIGUOUS_TURNS.contains(&(stem, name));
            let fractions: &[f32] = if ambiguous { &[0.0, 1.0] } else { &[0.0, 0.3, 0.65, 1.0] };
            let worst = worst_pose_difference(&original, &variant, fractions);
            let note = if ambiguous { " (clip ends only: an ambiguous 180-degree turn)" } else { "" };
            eprintln!("{stem:<22} {name:<24} worst posed vertex {worst:.2e} of the diagonal{note}");
            if worst >= TOLERANCE {
                failures.push(format!("{stem} through {name}: {worst:.2e} of the diagonal"));
            }
        }
    }
    assert!(failures.is_empty(), "posed off by more than {TOLERANCE}: {failures:#?}");
}
