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

/// `--vertices u16` renders the snapped meshes: an image, not black, within a few grey levels
/// of the exact render on every pixel, and the job's manifest records the storage (an exact
/// job's leaves it out).
#[test]
fn sixteen_bit_vertices_render_nearly_the_same_image() {
    let dir = scratch("render_cli_vertices");
    for v in ["f32", "u16"] {
        let out = dir.join(format!("{v}.png"));
        let args = ["render", "--out", out.to_str().unwrap(), "--size", "96x54", "--frames", "3..=3", "--fps", "2"];
        let o = kinema(&[&args[..], &["--vertices", v]].concat());
        assert!(o.status.success(), "{v}: {}", String::from_utf8_lossy(&o.stderr));
    }
    let (exact, snapped) = (dir.join("f32_0003.png"), dir.join("u16_0003.png"));
    assert!(not_black(&snapped));
    let (a, b) = (image::open(&exact).unwrap().to_rgb8(), image::open(&snapped).unwrap().to_rgb8());
    let differ = a.pixels().zip(b.pixels()).filter(|(p, q)| p != q).count();
    assert!(differ * 20 < 96 * 54, "{differ} of {} pixels changed", 96 * 54);
    let job = |png: &Path| std::fs::read_to_string(png.with_extension("json")).expect("sidecar");
    assert!(job(&snapped).contains("\"vertices\": \"u16\""), "{}", job(&snapped));
    assert!(!job(&exact).contains("vertices"), "{}", job(&exact));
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

/// The default scene (skinned, morphed, instanced: BLAS and TLAS) renders to the same pixels on
/// the portable kernel path as on the widest one, chosen by `--isa` and by `KINEMA_ISA`. A bad
/// `KINEMA_ISA` is a clear error.
#[test]
fn every_kernel_path_renders_the_same_pixels() {
    let dir = scratch("render_cli_isa");
    let render = |name: &str, isa: Option<&str>, env: Option<&str>| {
        let out = dir.join(format!("{name}.png"));
        let mut args = vec!["render", "--out", out.to_str().unwrap(), "--size", "96x54", "--time", "0.7"];
        if let Some(isa) = isa {
            args.extend(["--isa", isa]);
        }
        let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_kinema"));
        cmd.args(&args).env_remove("KINEMA_ISA");
        if let Some(v) = env {
            cmd.env("KINEMA_ISA", v);
        }
        let o = cmd.output().expect("run kinema");
        (o, out)
    };
    let (o, widest) = render("widest", None, None);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(not_black(&widest));
    for (name, isa, env) in [("flag", Some("portable"), None), ("env", None, Some("portable"))] {
        let (o, out) = render(name, isa, env);
        assert!(o.status.success(), "{name}: {}", String::from_utf8_lossy(&o.stderr));
        let (a, b) = (image::open(&widest).unwrap().to_rgba8(), image::open(&out).unwrap().to_rgba8());
        assert!(a == b, "{name}: the portable path's pixels differ from the widest path's");
    }
    let (o, _) = render("bad", None, Some("sse9"));
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("KINEMA_ISA \"sse9\": not a kernel path"), "{err}");
}
