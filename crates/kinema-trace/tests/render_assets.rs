//! Every animated sample (tests/data/gltf), and the project's material showcase, renders in every mode: finite,
//! not black, on a few frames of its clip.

mod frames;
use frames::Frames;
#[path = "../../../tests/support/data.rs"]
mod data;

use kinema_scene::{import_file, ImportOptions};
use kinema_trace::{ClipSelection, Film, RenderMode, RenderSettings, UpdatePolicy, WorldConfig};

const ASSETS: [&str; 11] = [
    "AnimatedMorphCube/AnimatedMorphCube.gltf",
    "AnimatedTriangle/AnimatedTriangle.gltf",
    "BoxAnimated/BoxAnimated.gltf",
    "CesiumMan/CesiumMan.glb",
    "Fox/Fox.glb",
    "MorphPrimitivesTest/MorphPrimitivesTest.gltf",
    "RiggedFigure/RiggedFigure.glb",
    "RiggedSimple/RiggedSimple.glb",
    "SimpleMorph/SimpleMorph.gltf",
    "SimpleSkin/SimpleSkin.gltf",
    "greenman/greenman.glb",
];

#[test]
fn every_shared_asset_renders_in_every_mode() {
    let shared = ASSETS.map(data::gltf_sample);
    // Normal maps, texture transforms, alpha MASK and BLEND, tangents.
    let showcase = data::repo_root().join("assets/materials.glb");
    for path in shared.iter().chain([&showcase]) {
        let rel = path.display();
        let scene = import_file(path, &ImportOptions::default()).unwrap_or_else(|e| panic!("{rel}: {e}"));
        let mut p = Frames::new(scene, ClipSelection::One(0), &WorldConfig::default()).unwrap();
        let duration = p.duration();
        for (i, mode) in RenderMode::ALL.into_iter().enumerate() {
            let t = duration * i as f32 / RenderMode::ALL.len() as f32;
            let mut stats = p.update(t, &UpdatePolicy::Auto);
            let camera = p.camera(2.0);
            let mut film = Film::new(24, 12);
            let settings = RenderSettings { mode, spp: 2, ..Default::default() };
            p.render(&camera, &settings, &mut film, &mut stats);
            let px: Vec<_> =
                (0..12).flat_map(|y| (0..24).map(move |x| (x, y))).map(|(x, y)| film.pixel(x, y)).collect();
            assert!(px.iter().all(|c| c.is_finite() && c.min_element() >= 0.0), "{rel} {mode}: bad pixel");
            assert!(px.iter().any(|c| c.max_element() > 0.0), "{rel} {mode}: black");
            assert_eq!(stats.render.primary_rays, 24 * 12 * 2, "{rel} {mode}: one camera ray per pixel sample");
        }
    }
}
