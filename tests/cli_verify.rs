//! `kinema verify`: refitted and rebuilt BVHs return bit-identical hits over a clip, on the
//! embedded default scene, two skinned samples (tests/data/gltf) and a generated skinned tube.

#[path = "support/data.rs"]
mod data;

use std::path::Path;

/// Runs the `kinema` binary with `args`.
fn kinema(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_kinema")).args(args).output().expect("run kinema")
}

/// Runs `kinema verify` small and returns (success, stdout).
fn verify(file: Option<&Path>, extra: &[&str]) -> (bool, String) {
    let mut args = vec!["verify", "--frames", "3", "--size", "48x27"];
    let f;
    if let Some(p) = file {
        f = p.to_str().expect("utf-8 path").to_owned();
        args.push(&f);
    }
    args.extend_from_slice(extra);
    let out = kinema(&args);
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(out.stderr.is_empty() || out.status.success(), "stderr: {}", String::from_utf8_lossy(&out.stderr));
    (out.status.success(), text)
}

/// The numbers of the last line, which must read exactly `frames: N rays: M mismatches: K`.
fn last_line(text: &str) -> (u64, u64, u64) {
    let line = text.lines().last().expect("some output");
    let w: Vec<&str> = line.split(' ').collect();
    assert_eq!((w.len(), w[0], w[2], w[4]), (6, "frames:", "rays:", "mismatches:"), "last line: {line:?}");
    let n = |i: usize| w[i].parse::<u64>().unwrap_or_else(|_| panic!("number in {line:?}"));
    (n(1), n(3), n(5))
}

fn assert_agrees(file: Option<&Path>) {
    let (ok, text) = verify(file, &[]);
    let (frames, rays, mismatches) = last_line(&text);
    assert_eq!((frames, mismatches), (3, 0), "{text}");
    assert!(rays > 3 * 48 * 27, "primary plus follow-up rays for every preset: {text}");
    assert!(ok, "exit status 0 without mismatches: {text}");
    assert_eq!(text.matches(" 0 mismatches").count(), 18, "one line per builder preset and policy: {text}");
    for p in ["refit", "rotate", "tsah:8", "async", "partial:0.1", "auto"] {
        assert_eq!(text.matches(&format!("policy {p}: ")).count(), 3, "{p} checked for every preset: {text}");
    }
}

#[test]
fn default_scene_refit_matches_rebuild() {
    assert_agrees(None);
}

#[test]
fn cesium_man_refit_matches_rebuild() {
    assert_agrees(Some(&data::gltf_sample("CesiumMan/CesiumMan.glb")));
}

#[test]
fn fox_refit_matches_rebuild() {
    assert_agrees(Some(&data::gltf_sample("Fox/Fox.glb")));
}

#[test]
fn generated_skinned_tube_refit_matches_rebuild() {
    let tube = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/many_joints.glb");
    let (ok, text) = verify(Some(&tube), &["--builders", "balanced"]);
    assert_eq!(last_line(&text).2, 0, "{text}");
    assert!(ok);
}

/// The worst SAH ratio a `verify` report line gives for `policy`.
fn worst_sah(text: &str, policy: &str) -> f64 {
    let line = text.lines().find(|l| l.contains(&format!("policy {policy}: "))).expect("a line for the policy");
    line.rsplit(' ').next().and_then(|n| n.parse().ok()).unwrap_or_else(|| panic!("a ratio ends {line:?}"))
}

/// The generated stress clips: rotations and partial rebuilds return a rebuild's hits, and on
/// every clip they leave the tree less degraded than a plain refit does (over nine frames of
/// each clip).
#[test]
fn stress_clips_rotations_match_rebuild_and_degrade_less() {
    for kind in ["explode", "crumple", "fold"] {
        let spec = format!("{kind}:3000");
        // Rotations act a little every frame: nine frames, so they have steps to act on.
        let out = kinema(&["verify", "--stress", &spec, "--frames", "9", "--size", "48x27", "--builders", "balanced"]);
        let text = String::from_utf8_lossy(&out.stdout).into_owned();
        assert!(out.status.success() && last_line(&text).2 == 0, "{text}");
        let (refit, rotate) = (worst_sah(&text, "refit"), worst_sah(&text, "rotate"));
        assert!(refit > 1.1 && rotate < refit, "{kind}: rotate {rotate} vs refit {refit}: {text}");
        let partial = worst_sah(&text, "partial:0.1");
        assert!(partial < refit, "{kind}: partial {partial} vs refit {refit}: {text}");
    }
    let out = kinema(&["verify", "--stress", "melt"]);
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("unknown stress clip"));
    let out = kinema(&["verify", "--stress", "fold:12"]);
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("100 to 20000000"));
}

#[test]
fn every_exact_policy_can_be_checked_and_lossy_ones_are_refused() {
    let (ok, text) = verify(None, &["--builders", "fast", "--policies", "every:2,sah:1.1,auto"]);
    assert!(ok && last_line(&text).2 == 0, "{text}");
    assert_eq!(text.matches(" 0 mismatches").count(), 3, "{text}");
    let out = kinema(&["verify", "--frames", "2", "--policies", "refit,stale:2"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("stale:2 is lossy"), "{err}");
}

#[test]
fn bad_arguments_fail_cleanly() {
    let out = kinema(&["verify", "--size", "0x4"]);
    assert!(!out.status.success());
    let out = kinema(&["verify", "--builders", "quick"]);
    assert!(!out.status.success() && !out.stderr.is_empty());
}

/// A crowd of 100 (the acceptance case): every member's refitted BLAS returns the
/// rebuilt one's hits, on the default scene's tentacles and on a Fox crowd sharing 8 phases.
#[test]
fn crowds_refit_match_rebuild() {
    for (file, extra) in [
        (None, vec!["--crowd", "100"]),
        (Some(data::gltf_sample("Fox/Fox.glb")), vec!["--crowd", "30", "--crowd-phases", "8", "--seed", "4"]),
    ] {
        let mut args = extra.clone();
        args.extend(["--builders", "fast"]);
        let (ok, text) = verify(file.as_deref(), &args);
        let (frames, rays, mismatches) = last_line(&text);
        assert_eq!((frames, mismatches), (3, 0), "{text}");
        assert!(ok && rays > 3 * 48 * 27, "{text}");
    }
    // A crowd needs something that moves: a clear error, not a panic.
    let out = kinema(&["verify", "--crowd", "0"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("crowd") && err.contains("not 0") && !err.contains("panicked"), "{err}");
}
