//! `--morph NODE=W,...`: hand-set weights replace the file's; the file's own weights set by
//! hand give the file's image, pixel for pixel; bad values are refused naming the node.

#[path = "support/data.rs"]
mod data;

use std::path::Path;
use std::process::Command;

fn render(out: &Path, morph: &[&str]) -> std::process::Output {
    let file = data::gltf_sample("MorphPrimitivesTest/MorphPrimitivesTest.gltf");
    let mut args = vec![
        "render".to_string(),
        file.display().to_string(),
        "--out".into(),
        out.display().to_string(),
        "--size".into(),
        "96x54".into(),
    ];
    for m in morph {
        args.extend(["--morph".to_string(), (*m).to_string()]);
    }
    Command::new(env!("CARGO_BIN_EXE_kinema")).args(&args).output().expect("run kinema")
}

#[test]
fn hand_set_weights_change_the_mesh_and_the_files_weights_change_nothing() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("morph_cli");
    std::fs::create_dir_all(&dir).unwrap();
    let png = |n: &str| dir.join(n);
    let pixels = |n: &str| image::open(png(n)).unwrap().to_rgb8().into_raw();
    for (name, morph) in [("file.png", vec![]), ("same.png", vec!["1=0.5"]), ("full.png", vec!["mesh=1"])] {
        let o = render(&png(name), &morph);
        assert!(o.status.success(), "{morph:?}: {}", String::from_utf8_lossy(&o.stderr));
    }
    // The mesh's own weight (0.5) set by hand: the same triangles, the same image.
    assert_eq!(pixels("file.png"), pixels("same.png"));
    assert_ne!(pixels("file.png"), pixels("full.png"), "weight 1 must move the morphed vertices");
    for (bad, says) in [
        ("0=1", "node 0 has no mesh with morph targets"),
        ("1=x", "\"x\" is not a finite weight"),
        ("1=1,1", "has 1 morph targets, 2 weights"),
        ("nosuch=1", "no node is named \"nosuch\""),
        ("7=1", "no node 7"),
        ("1", "expected NODE=W0,W1"),
    ] {
        let o = render(&png("bad.png"), &[bad]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && err.contains(says), "--morph {bad}: {err}");
    }
}
