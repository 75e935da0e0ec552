//! `--env`: an equirectangular map lights `kinema render`; bad maps are refused naming the
//! file, and the viewer reports them and keeps running on the default sky.

#[path = "support/cli.rs"]
mod cli;

use cli::{kinema, scratch};
use std::path::Path;

/// A 64x32 Radiance map: red sky above, green ground below.
fn write_hdr(path: &Path) {
    let px: Vec<image::Rgb<f32>> = (0..32)
        .flat_map(|y| (0..64).map(move |_| image::Rgb(if y < 16 { [3.0, 0.1, 0.1] } else { [0.1, 2.0, 0.1] })))
        .collect();
    let mut out = Vec::new();
    image::codecs::hdr::HdrEncoder::new(&mut out).encode(&px, 64, 32).unwrap();
    std::fs::write(path, out).unwrap();
}

fn mean_rgb(path: &Path) -> [f32; 3] {
    let img = image::open(path).unwrap().to_rgb8();
    let n = (img.width() * img.height()) as f32;
    let mut m = [0f32; 3];
    for p in img.pixels() {
        for (m, &c) in m.iter_mut().zip(&p.0) {
            *m += f32::from(c) / n;
        }
    }
    m
}

#[test]
fn a_map_lights_the_render_and_bad_maps_are_named() {
    let dir = scratch("env_cli");
    let hdr = dir.join("red_sky.hdr");
    write_hdr(&hdr);
    let (lit, plain) = (dir.join("lit.png"), dir.join("plain.png"));
    for (out, env) in [(&lit, Some(&hdr)), (&plain, None)] {
        let mut args =
            vec!["render", "--out", out.to_str().unwrap(), "--size", "64x36", "--mode", "path", "--spp", "8"];
        if let Some(e) = env {
            args.extend(["--env", e.to_str().unwrap(), "--env-intensity", "1.5"]);
        }
        let o = kinema(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let (m_lit, m_plain) = (mean_rgb(&lit), mean_rgb(&plain));
    assert!(m_lit[0] > m_lit[2] + 20.0 && m_plain[2] >= m_plain[0], "red sky {m_lit:?} vs default sky {m_plain:?}");
    let bytes = std::fs::read(&hdr).unwrap();
    let truncated = dir.join("cut.hdr");
    std::fs::write(&truncated, &bytes[..bytes.len() / 3]).unwrap();
    let text = dir.join("notes.exr");
    std::fs::write(&text, "not an image").unwrap();
    for (bad, what) in [(&truncated, "cut.hdr"), (&text, "notes.exr"), (&dir.join("missing.hdr"), "missing.hdr")] {
        let o = kinema(&[
            "render",
            "--out",
            dir.join("x.png").to_str().unwrap(),
            "--size",
            "16x9",
            "--env",
            bad.to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && err.contains(what) && err.contains("environment"), "{what}: {err}");
    }
    let o = kinema(&["render", "--out", dir.join("x.png").to_str().unwrap(), "--env-intensity", "-1"]);
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("--env-intensity"));
}
