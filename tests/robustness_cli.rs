//! Every subcommand given bad arguments or bad files exits non-zero with one line on stderr
//! (`error: ...`; clap's own usage errors add their usage hint) and never panics.

mod support;

use std::path::{Path, PathBuf};
use support::*;

/// Runs `kinema args`, expecting failure; returns stderr after checking it is a clean error.
fn fails(args: &[&str]) -> String {
    let out = kinema(args);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!out.status.success(), "kinema {args:?} must fail; stdout: {}", String::from_utf8_lossy(&out.stdout));
    assert!(out.status.code().is_some(), "kinema {args:?} was killed by a signal: {stderr}");
    assert!(!stderr.contains("panicked"), "kinema {args:?} panicked: {stderr}");
    let first = stderr.lines().next().unwrap_or_default();
    assert!(first.starts_with("error: "), "kinema {args:?}: first line must be the error: {stderr}");
    stderr
}

/// [`fails`], and the message is exactly one line containing `needle`.
fn fails_one_line(args: &[&str], needle: &str) {
    let stderr = fails(args);
    assert_eq!(stderr.trim_end().lines().count(), 1, "kinema {args:?}: one line expected: {stderr}");
    assert!(stderr.contains(needle), "kinema {args:?}: {needle:?} expected in: {stderr}");
}

/// The bad files every file-taking subcommand is tried on: missing, a directory, a GLB cut
/// short, PNG bytes, and glTF files with a NaN position and an infinite translation (whose
/// errors name the element). Returns `(path, what stderr must contain)`.
fn bad_files(dir: &Path) -> Vec<(PathBuf, &'static str)> {
    let mut nan = triangle_buffer();
    nan[12..16].copy_from_slice(&f32::NAN.to_le_bytes());
    let mut doc = triangle_gltf();
    set_buffer(&mut doc, &nan);
    let nan_position = write_doc(dir, "nan-position.gltf", &doc);
    let mut doc = triangle_gltf();
    doc["nodes"][1]["translation"] = serde_json::json!([1e39, 0.0, 0.0]);
    let inf_translation = write_doc(dir, "inf-translation.gltf", &doc);
    let glb = kinema_scene::export::write_glb(&kinema_scene::procedural::default_scene());
    let truncated = dir.join("truncated.glb");
    std::fs::write(&truncated, &glb[..glb.len() / 2]).expect("write");
    let png = dir.join("image.gltf");
    std::fs::write(&png, b"\x89PNG\r\n\x1a\n0000").expect("write");
    vec![
        (dir.join("missing.glb"), "cannot read file"),
        (dir.to_path_buf(), "cannot read file"),
        (truncated, "truncated GLB"),
        (png, "not a glTF file"),
        (nan_position, "accessors[0]"),
        (inf_translation, "nodes[1]"),
    ]
}

#[test]
fn bad_files_are_one_line_errors_in_every_subcommand() {
    let dir = scratch("robustness_cli_files");
    let out = dir.join("out.png");
    let out = out.to_str().expect("utf-8");
    for (file, needle) in bad_files(&dir) {
        let f = file.to_str().expect("utf-8");
        fails_one_line(&["info", f], needle);
        fails_one_line(&["info", "--json", f], needle);
        fails_one_line(&["render", f, "--out", out, "--size", "8x8"], needle);
        fails_one_line(&["bake", f, "--out", out], needle);
        fails_one_line(&["raybench", f, "--runs", "1"], needle);
    }
    assert!(!Path::new(out).exists(), "no output is written for a bad file");
}

#[test]
fn render_refuses_bad_times_sizes_and_samples() {
    let dir = scratch("robustness_cli_render");
    let out = dir.join("out.png");
    let out = out.to_str().expect("utf-8");
    let render = |extra: &[&str], needle: &str| {
        let mut args = vec!["render", "--out", out];
        if !extra.iter().any(|a| a.starts_with("--size")) {
            args.extend(["--size", "8x8"]);
        }
        args.extend_from_slice(extra);
        fails_one_line(&args, needle);
    };
    for t in ["--time=NaN", "--time=inf", "--time=-inf"] {
        render(&[t], "--time");
    }
    render(&["--size", "0x0"], "size");
    render(&["--size", "0x10"], "size");
    render(&["--size", "100000x100000"], "size");
    render(&["--size", "16384x16384"], "size");
    render(&["--size", "64"], "size");
    render(&["--size", "axb"], "size");
    render(&["--size=-1x5"], "size");
    render(&["--spp", "0"], "--spp");
    render(&["--exposure", "NaN"], "--exposure");
    render(&["--max-depth", "1000000"], "--max-depth");
    render(&["--fps", "0", "--frames", "0..2"], "--fps");
    render(&["--frames", "3..1"], "frame range");
    render(&["--frames", "0..4000000000"], "over the cap");
    render(&["--clip", "no such clip"], "no clip");
    render(&["--camera", "99"], "camera 99");
    assert!(!Path::new(out).exists(), "nothing is written");
}

#[test]
fn unknown_modes_policies_and_builders_are_refused_by_the_parser() {
    let dir = scratch("robustness_cli_parse");
    let out = dir.join("out.png");
    let out = out.to_str().expect("utf-8");
    for (flag, value) in [
        ("--mode", "fancy"),
        ("--policy", "sometimes"),
        ("--policy", "every:-1"),
        ("--policy", "sah:nan"),
        ("--builder", "x"),
    ] {
        let stderr = fails(&["render", "--out", out, "--size", "8x8", flag, value]);
        assert!(stderr.contains(value), "{flag} {value}: {stderr}");
    }
    fails(&["render", "--size", "8x8"]);
    fails(&["frobnicate"]);
    fails(&["info", "--no-such-flag"]);
    fails(&["raybench", "--builder", "x"]);
}

#[test]
fn bake_info_and_raybench_refuse_bad_arguments() {
    let dir = scratch("robustness_cli_bake");
    let out = dir.join("posed.glb");
    let out = out.to_str().expect("utf-8");
    for t in ["NaN", "inf"] {
        fails_one_line(&["bake", "--time", t, "--out", out], "--time");
    }
    fails_one_line(&["bake", "--clip", "nope", "--out", out], "no clip");
    fails_one_line(&["info", "--clip", "nope"], "no clip");
    fails_one_line(&["bake", "--out", dir.to_str().expect("utf-8")], "cannot write");
    fails_one_line(
        &["render", "--out", dir.join("no/such/dir/x.png").to_str().expect("utf-8"), "--size", "4x4"],
        "cannot write",
    );
    // A pose past f32's range would write a file no importer reads back.
    let mut b = kinema_scene::procedural::SceneBuilder::new("overflow");
    let mesh = b.mesh("box", kinema_scene::procedural::box_mesh(glam::Vec3::ONE), None);
    let huge = glam::Vec3::splat(3e38);
    b.instance("box", None, mesh, huge, glam::Quat::IDENTITY, huge);
    let file = dir.join("overflow.glb");
    std::fs::write(&file, kinema_scene::export::write_glb(&b.finish())).expect("write");
    fails_one_line(&["bake", file.to_str().expect("utf-8"), "--out", out], "beyond the f32 range");
    fails_one_line(&["raybench", "--threads", "0"], "--threads");
    fails_one_line(&["raybench", "--threads", "100000"], "--threads");
    assert!(!Path::new(out).exists(), "nothing is written");
}

#[test]
fn viewer_bench_and_verify_refuse_bad_input_before_opening_anything() {
    for size in ["0x0", "100000x100000", "12x8", "wide"] {
        fails_one_line(&["view", "--size", size], "--size");
    }
    // Without a display the viewer says so in one line, whatever the file.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_kinema"))
        .args(["view", "/nonexistent/scene.glb"])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .expect("run kinema");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && stderr.starts_with("error: no display"), "{stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    for cmd in ["bench", "verify"] {
        fails_one_line(&[cmd, "/nonexistent/scene.glb"], "cannot read file");
    }
}

#[test]
fn fixable_oddities_are_the_warnings_of_info_json() {
    let dir = scratch("robustness_cli_oddities");
    let mut doc = triangle_gltf();
    doc["nodes"][1]["rotation"] = serde_json::json!([0.0, 0.0, 0.0, 2.0]);
    let path = write_doc(&dir, "oddities.gltf", &doc);
    let scene = kinema_scene::import_file(&path, &Default::default()).expect("oddities are fixed");
    assert!(
        scene.warnings.iter().any(|w| w.contains("nodes[1]: rotation quaternion had length 2")),
        "{:?}",
        scene.warnings
    );
    let json = info_json(&path);
    let shown: Vec<&str> =
        json["warnings"].as_array().expect("warnings array").iter().filter_map(|w| w.as_str()).collect();
    assert_eq!(shown, scene.warnings.iter().map(String::as_str).collect::<Vec<_>>());
}
