//! The same seed gives the same image on one thread and on two.

use kinema_scene::procedural::default_scene;
use kinema_trace::{ClipSelection, Film, Pipeline, RenderMode, RenderSettings, UpdatePolicy, WorldConfig};

fn image(threads: usize, mode: RenderMode) -> Vec<u8> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| {
        let mut p = Pipeline::new(default_scene(), ClipSelection::One(0), &WorldConfig::default()).unwrap();
        let mut frame = p.update(1.3, &UpdatePolicy::Refit);
        let camera = p.default_camera(48.0 / 27.0);
        let mut film = Film::new(48, 27);
        let settings = RenderSettings { mode, spp: 2, seed: 42, max_depth: 4, ..Default::default() };
        p.render(&camera, &settings, &mut film, &mut frame);
        p.render(&camera, &settings, &mut film, &mut frame);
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
