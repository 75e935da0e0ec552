//! `kinema render --overlay`: node boxes coloured by growth (a refitted exploding clip is
//! red where a rebuilt one is green), side-by-side comparison sizes, bad specs refused.

#[path = "support/cli.rs"]
mod cli;

use cli::scratch;
use std::path::Path;
use std::process::Command;

/// `kinema ARGS...`, which must succeed.
fn kinema(args: &[&str]) -> std::process::Output {
    let o = cli::kinema(args);
    assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
    o
}

fn asset(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets").join(name).display().to_string()
}

/// Pixels that are the ramp's red (refit bloat of 8x and more) and its green (1x).
fn red_and_green(path: &Path) -> (usize, usize) {
    let img = image::open(path).unwrap().to_rgb8();
    let red = img.pixels().filter(|p| p.0[0] > 200 && p.0[1] < 90 && p.0[2] < 90).count();
    let green = img.pixels().filter(|p| p.0[1] > 190 && p.0[0] < 110 && p.0[2] < 130).count();
    (red, green)
}

#[test]
fn refitted_explosion_shows_red_leaves_where_rebuilt_shows_green() {
    let dir = scratch("overlay_cli_explode");
    let mut counts = Vec::new();
    for policy in ["refit", "rebuild"] {
        let out = dir.join(format!("{policy}.png"));
        let o = kinema(&[
            "render",
            &asset("stress_explode.glb"),
            "--out",
            out.to_str().unwrap(),
            "--frames",
            "0..30",
            "--size",
            "160x90",
            "--policy",
            policy,
            "--overlay",
            "blas:leaves,nolegend",
        ]);
        let text = String::from_utf8_lossy(&o.stdout);
        let line = text.lines().find(|l| l.starts_with("overlay blas:leaves")).unwrap_or_else(|| panic!("{text}"));
        let median: f32 = line.split("median ").nth(1).and_then(|s| s.split('x').next()).unwrap().parse().unwrap();
        counts.push((median, red_and_green(&dir.join(format!("{policy}_0029.png")))));
    }
    let [(refit_growth, (refit_red, refit_green)), (rebuilt_growth, (rebuilt_red, rebuilt_green))] = counts[..] else {
        unreachable!()
    };
    assert!(refit_growth > 8.0 && rebuilt_growth == 1.0, "{refit_growth} {rebuilt_growth}");
    assert!(refit_red > 200 && refit_red > 20 * (rebuilt_red + 1), "red: refit {refit_red}, rebuilt {rebuilt_red}");
    assert!(rebuilt_green > 200 && rebuilt_green > 20 * (refit_green + 1), "green: {rebuilt_green} vs {refit_green}");
}

#[test]
fn overlays_change_only_what_they_draw_and_side_by_side_keeps_the_size() {
    let dir = scratch("overlay_cli_default");
    let path = |n: &str| dir.join(n).display().to_string();
    let render = |out: &str, overlay: &str, size: &str| {
        kinema(&["render", "--out", &path(out), "--size", size, "--time", "1.0", "--overlay", overlay])
    };
    render("plain.png", "none", "160x90");
    let o = render("boxes.png", "bvh:2,skeleton", "160x90");
    assert!(String::from_utf8_lossy(&o.stdout).contains("overlay bvh:2,skeleton: "));
    let (plain, boxes) = (image::open(path("plain.png")).unwrap(), image::open(path("boxes.png")).unwrap());
    assert_eq!((boxes.width(), boxes.height()), (160, 90));
    assert_ne!(plain.as_bytes(), boxes.as_bytes(), "the overlay drew nothing");
    render("side.png", "bvh:1,rebuilt:side", "161x90");
    let side = image::open(path("side.png")).unwrap();
    assert_eq!((side.width(), side.height()), (160, 90), "two 80-pixel panels");
    let bad = Command::new(env!("CARGO_BIN_EXE_kinema"))
        .args(["render", "--out", &path("bad.png"), "--overlay", "bvh:x"])
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(
        String::from_utf8_lossy(&bad.stderr).contains("box level \"x\""),
        "{}",
        String::from_utf8_lossy(&bad.stderr)
    );
}
