//! `kinema render` end to end: single frames, numbered sequences, bad arguments.

#[path = "support/data.rs"]
mod data;

#[path = "support/cli.rs"]
mod cli;

use cli::{kinema, scratch};
use std::path::Path;

fn not_black(path: &Path) -> bool {
    let img = image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).to_rgba8();
    img.pixels().any(|p| p.0[..3] != [0, 0, 0])
}

#[test]
fn renders_the_default_scene_to_png_with_stats() {
    let dir = scratch("render_cli_single");
    let out = dir.join("frame.png");
    let o = kinema(&["render", "--out", out.to_str().unwrap(), "--size", "64x36", "--time", "1.5"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    for stage in ["animate", "deform", "BLAS", "TLAS", "trace", "Mrays/s", "total", "tentacle"] {
        assert!(text.contains(stage), "missing {stage} in:\n{text}");
    }
    let img = image::open(&out).unwrap();
    assert_eq!((img.width(), img.height()), (64, 36));
    assert!(not_black(&out));
}

#[test]
fn renders_a_numbered_sequence_of_an_asset() {
    let dir = scratch("render_cli_seq");
    let out = dir.join("seq.png");
    let asset = data::gltf_sample("RiggedSimple/RiggedSimple.glb");
    let o = kinema(&[
        "render",
        asset.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--size",
        "32x18",
        "--frames",
        "2..=4",
        "--fps",
        "10",
        "--policy",
        "every:2",
        "--mode",
        "depth",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in 2..=4 {
        assert!(not_black(&dir.join(format!("seq_{f:04}.png"))), "frame {f}");
    }
    assert!(!dir.join("seq_0001.png").exists() && !dir.join("seq_0005.png").exists());
    assert!(String::from_utf8_lossy(&o.stdout).contains("frames: 3"));
}

#[test]
fn bad_arguments_fail_with_a_message() {
    let dir = scratch("render_cli_bad");
    let out = dir.join("x.png");
    let out = out.to_str().unwrap();
    for args in [
        vec!["render", "--out", out, "--size", "0x10"],
        vec!["render", "--out", out, "--frames", "5..2"],
        vec!["render", "--out", out, "--policy", "sometimes"],
        vec!["render", "--out", out, "--mode", "cartoon"],
        vec!["render", "--out", out, "--clip", "nope"],
        vec!["render", "/no/such/file.glb", "--out", out],
    ] {
        let o = kinema(&args);
        assert!(!o.status.success(), "{args:?} succeeded");
        assert!(!o.stderr.is_empty(), "{args:?}: no message");
    }
    assert!(!Path::new(out).exists());
}
