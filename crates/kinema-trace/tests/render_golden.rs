//! Low-resolution reference images (tests/golden/*.png) of the default scene and the
//! animated samples of tests/data/gltf, compared with a tolerance. Regenerate after an intended change with
//! `KINEMA_BLESS=1 cargo test -p kinema-trace --test render_golden` and look at the images before committing.

mod frames;
use frames::Frames;
#[path = "../../../tests/support/data.rs"]
mod data;

use kinema_scene::{import_file, ImportOptions, Scene};
use kinema_trace::{ClipSelection, Display, Film, RenderMode, RenderSettings, ToneMap, UpdatePolicy, WorldConfig};
use std::path::{Path, PathBuf};

const W: u32 = 64;
const H: u32 = 36;

struct Case {
    name: &'static str,
    asset: Option<&'static str>,
    time: f32,
    mode: RenderMode,
    spp: u32,
}

const CASES: [Case; 7] = [
    Case { name: "default_whitted", asset: None, time: 1.0, mode: RenderMode::Whitted, spp: 1 },
    Case { name: "default_path", asset: None, time: 1.0, mode: RenderMode::Path, spp: 32 },
    Case { name: "default_normals", asset: None, time: 2.5, mode: RenderMode::Normals, spp: 1 },
    Case {
        name: "cesiumman_whitted",
        asset: Some("CesiumMan/CesiumMan.glb"),
        time: 0.7,
        mode: RenderMode::Whitted,
        spp: 1,
    },
    Case { name: "fox_whitted", asset: Some("Fox/Fox.glb"), time: 1.0, mode: RenderMode::Whitted, spp: 1 },
    Case {
        name: "riggedfigure_whitted",
        asset: Some("RiggedFigure/RiggedFigure.glb"),
        time: 0.5,
        mode: RenderMode::Whitted,
        spp: 1,
    },
    Case {
        name: "morphcube_whitted",
        asset: Some("AnimatedMorphCube/AnimatedMorphCube.gltf"),
        time: 1.5,
        mode: RenderMode::Whitted,
        spp: 1,
    },
];

fn scene(asset: Option<&str>) -> Scene {
    match asset {
        None => kinema_scene::procedural::default_scene(),
        Some(rel) => {
            let path = data::gltf_sample(rel);
            import_file(&path, &ImportOptions::default()).unwrap_or_else(|e| panic!("{rel}: {e}"))
        }
    }
}

fn render_case(c: &Case) -> Vec<u8> {
    let mut p = Frames::new(scene(c.asset), ClipSelection::One(0), &WorldConfig::default()).unwrap();
    let mut stats = p.update(c.time, &UpdatePolicy::Refit);
    let camera = p.camera(W as f32 / H as f32);
    // Pixel centres (no jitter) except for path tracing: the references then depend on
    // geometry and shading only, not on the random sequence.
    let jitter = c.mode == RenderMode::Path;
    let settings = RenderSettings { mode: c.mode, spp: c.spp, seed: 1, jitter, ..Default::default() };
    let mut film = Film::new(W, H);
    p.render(&camera, &settings, &mut film, &mut stats);
    let tone_map = if c.mode.is_debug() { ToneMap::Raw } else { ToneMap::Aces };
    film.to_rgba8(&Display { exposure: 0.0, tone_map })
}

fn golden_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden").join(format!("{name}.png"))
}

/// Mean absolute channel difference (0-255) and the fraction of pixels off by more than 32.
fn compare(a: &[u8], b: &[u8]) -> (f64, f64) {
    let mean = a.iter().zip(b).map(|(x, y)| f64::from(x.abs_diff(*y))).sum::<f64>() / a.len() as f64;
    let bad = a.chunks(4).zip(b.chunks(4)).filter(|(p, q)| p.iter().zip(*q).any(|(x, y)| x.abs_diff(*y) > 32)).count();
    (mean, bad as f64 / (a.len() / 4) as f64)
}

#[test]
fn renders_match_the_golden_images() {
    let bless = std::env::var_os("KINEMA_BLESS").is_some();
    let mut failures = Vec::new();
    for c in &CASES {
        let got = render_case(c);
        assert!(got.chunks(4).any(|p| p[..3] != [0, 0, 0]), "{}: black image", c.name);
        let path = golden_path(c.name);
        if bless {
            image::RgbaImage::from_raw(W, H, got).unwrap().save(&path).unwrap();
            continue;
        }
        let want = image::open(&path).unwrap_or_else(|e| panic!("{}: {e} (bless with KINEMA_BLESS=1)", path.display()));
        let want = want.to_rgba8().into_raw();
        let (mean, bad) = compare(&got, &want);
        if mean > 2.0 || bad > 0.02 {
            failures.push(format!("{}: mean diff {mean:.2}, {:.1}% pixels off", c.name, bad * 100.0));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
