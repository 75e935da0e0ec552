//! Refitted and rebuilt BLASes give bit-identical renders over a whole clip, for every
//! skinned (and morphed) sample of tests/data/gltf and for the embedded default scene.

#[path = "../../../tests/support/data.rs"]
mod data;

mod frames;
use frames::Frames;

use kinema_scene::{import_file, ImportOptions, Scene};
use kinema_trace::{ClipSelection, Film, RenderMode, RenderSettings, UpdatePolicy, WorldConfig};

const ASSETS: [&str; 8] = [
    "CesiumMan/CesiumMan.glb",
    "RiggedSimple/RiggedSimple.glb",
    "RiggedFigure/RiggedFigure.glb",
    "Fox/Fox.glb",
    "greenman/greenman.glb",
    "SimpleSkin/SimpleSkin.gltf",
    "AnimatedMorphCube/AnimatedMorphCube.gltf",
    "SimpleMorph/SimpleMorph.gltf",
];
const FRAMES: u32 = 10;

fn load(rel: &str) -> Scene {
    let path = data::gltf_sample(rel);
    import_file(&path, &ImportOptions::default()).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

/// Linear pixels (as bits) of every frame of the clip under `policy`.
fn clip_frames(scene: &Scene, policy: UpdatePolicy, mode: RenderMode) -> Vec<Vec<u32>> {
    let mut p = Frames::new(scene.clone(), ClipSelection::One(0), &WorldConfig::default()).unwrap();
    let duration = p.duration();
    let settings = RenderSettings { mode, spp: 1, seed: 9, max_depth: 3, ..Default::default() };
    let mut camera = None;
    (0..FRAMES)
        .map(|i| {
            let t = duration * i as f32 / (FRAMES - 1) as f32;
            let mut stats = p.update(t, &policy);
            let cam = *camera.get_or_insert_with(|| p.camera(48.0 / 27.0));
            let mut film = Film::new(48, 27);
            p.render(&cam, &settings, &mut film, &mut stats);
            (0..27)
                .flat_map(|y| (0..48).map(move |x| (x, y)))
                .flat_map(|(x, y)| film.pixel(x, y).to_array())
                .map(f32::to_bits)
                .collect()
        })
        .collect()
}

fn assert_identical(name: &str, scene: &Scene, mode: RenderMode) {
    let refit = clip_frames(scene, UpdatePolicy::Refit, mode);
    let rebuild = clip_frames(scene, UpdatePolicy::Rebuild, mode);
    for (i, (a, b)) in refit.iter().zip(&rebuild).enumerate() {
        let diff = a.iter().zip(b).filter(|(x, y)| x != y).count();
        assert_eq!(diff, 0, "{name} {mode}: frame {i} differs in {diff} channel values");
    }
    assert!(refit.iter().flatten().any(|&v| v != 0), "{name}: all black");
}

#[test]
fn refit_and_rebuild_render_identically_on_shared_assets() {
    for rel in ASSETS {
        assert_identical(rel, &load(rel), RenderMode::Whitted);
    }
}

#[test]
fn refit_and_rebuild_render_identically_on_the_default_scene() {
    let scene = kinema_scene::procedural::default_scene();
    assert_identical("default", &scene, RenderMode::Whitted);
    assert_identical("default", &scene, RenderMode::Path);
}

#[test]
fn refit_accumulates_and_rebuild_resets_quality_records() {
    let mut p = Frames::new(load(ASSETS[0]), ClipSelection::One(0), &WorldConfig::default()).unwrap();
    let first = p.update(0.0, &UpdatePolicy::Refit);
    assert_eq!((first.rebuilds(), first.refits()), (1, 0), "the first update rebuilds");
    let mut last = first;
    for i in 1..6 {
        last = p.update(i as f32 * 0.2, &UpdatePolicy::Refit);
        assert_eq!((last.refits(), last.rebuilds()), (1, 0));
    }
    let rec = &last.update.blas[0];
    assert_eq!(rec.refits_since, 5);
    assert!(rec.sah_ratio() >= 0.999, "SAH ratio after 5 refits on this clip: {}", rec.sah_ratio());
    assert!(rec.ms > 0.0 && rec.ms.is_finite(), "the refit was timed: {} ms", rec.ms);
    let again = p.update(1.2, &UpdatePolicy::RefitRebuildEvery(1));
    assert_eq!(again.rebuilds(), 1);
    assert_eq!(again.update.blas[0].refits_since, 0);
    assert_eq!(again.update.blas[0].sah, again.update.blas[0].sah_at_rebuild);
}
