//! `--clip A,B --clip-offset B=S`: clips mixed, each at its own time cursor. In Fox.glb Run
//! (clip 2) drives every joint Walk (clip 1) does and comes later, so Walk+Run with Run
//! shifted by 0.3 s at 0.2 s is Run alone at 0.5 s, pixel for pixel; a mixed clip loops over
//! its own duration.

#[path = "support/data.rs"]
mod data;

use std::path::Path;
use std::process::Command;

fn render(out: &Path, extra: &[&str]) -> std::process::Output {
    let fox = data::gltf_sample("Fox/Fox.glb");
    let mut args = vec!["render".to_string(), fox.display().to_string(), "--out".into(), out.display().to_string()];
    args.extend(["--size", "96x54"].iter().chain(extra).map(|s| (*s).to_string()));
    Command::new(env!("CARGO_BIN_EXE_kinema")).args(&args).output().expect("run kinema")
}

#[test]
fn mixed_clips_play_at_their_own_cursors() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("clip_mix_cli");
    std::fs::create_dir_all(&dir).unwrap();
    let runs = [
        ("mix.png", vec!["--clip", "Walk,2", "--clip-offset", "Run=0.3", "--time", "0.2"]),
        ("run.png", vec!["--clip", "2", "--time", "0.5"]),
        ("unshifted.png", vec!["--clip", "1,2", "--time", "0.2"]),
        // Run lasts 1.1583 s: in a mix, 0.5 + 1.1583 wraps around to 0.5.
        ("wrapped.png", vec!["--clip", "1,2", "--clip-offset", "2=1.15833333", "--time", "0.5"]),
    ];
    for (name, extra) in &runs {
        let o = render(&dir.join(name), extra);
        assert!(o.status.success(), "{extra:?}: {}", String::from_utf8_lossy(&o.stderr));
    }
    let px = |n: &str| image::open(dir.join(n)).unwrap().to_rgb8().into_raw();
    assert_eq!(px("mix.png"), px("run.png"), "the shifted Run must win over Walk everywhere");
    assert_ne!(px("mix.png"), px("unshifted.png"), "the offset must move Run's cursor");
    let (a, b) = (px("wrapped.png"), px("run.png"));
    let differ = a.iter().zip(&b).filter(|(x, y)| x.abs_diff(**y) > 8).count();
    assert!(differ * 200 < a.len(), "a mixed clip loops: {differ} of {} channels differ", a.len());
    for (extra, says) in [
        (vec!["--clip", "1,nosuch"], "no clip \"nosuch\""),
        (vec!["--clip-offset", "9=1"], "no clip \"9\""),
        (vec!["--clip-offset", "1=soon"], "not a finite number of seconds"),
        (vec!["--clip-offset", "1"], "expected CLIP=SECONDS"),
    ] {
        let o = render(&dir.join("bad.png"), &extra);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && err.contains(says), "{extra:?}: {err}");
    }
}
