//! The same seed gives the same image on one thread and on two.

use kinema_scene::procedural::default_scene;
use kinema_trace::{render, Camera, ClipSelection, Film, RenderMode, RenderSettings, World, WorldConfig};

fn image(threads: usize, mode: RenderMode) -> Vec<u8> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| {
        let scene = default_scene();
        let w = World::posed(&scene, ClipSelection::One(0), 1.3, &WorldConfig::default()).unwrap();
        let camera = Camera::first_or_framing(&scene, &scene.rest_world_matrices(), w.bounds(), 48.0 / 27.0);
        let mut film = Film::new(48, 27);
        let settings = RenderSettings { mode, spp: 2, seed: 42, max_depth: 4, ..Default::default() };
        render(&w, &camera, &settings, &mut film);
        render(&w, &camera, &settings, &mut film);
        (0..27).flat_map(|y| (0..48).map(move |x| (x, y))).flat_map(|(x, y)| bytes(film.pixel(x, y))).collect()
    })
}

fn bytes(v: glam::Vec3) -> [u8; 12] {
    let mut out = [0; 12];
    for (i, c) in v.to_array().iter().enumerate() {
        out[i * 4..i * 4 + 4].copy_from_slice(&c.to_le_bytes());
    }
    out
}

#[test]
fn same_seed_same_image_on_one_and_two_threads() {
    for mode in [RenderMode::Path, RenderMode::Whitted] {
        let a = image(1, mode);
        let b = image(2, mode);
        assert!(a == b, "{mode}: images differ between 1 and 2 threads");
        assert!(a.iter().any(|&x| x != 0));
    }
}
