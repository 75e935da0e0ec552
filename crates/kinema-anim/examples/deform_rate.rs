//! Skinning throughput per core, measured in process CPU time (so it stays
//! meaningful on a shared, loaded machine), on one rayon thread.
//!
//! `cargo run --release -p kinema-anim --example deform_rate`

use kinema_anim::{deform, evaluate, AnimationSet, ClipSelection, Deformed, MotionPlan, Pose};
use std::path::PathBuf;
use std::time::Instant;

/// User + system CPU seconds of this process (Linux /proc), if readable.
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let after = stat.rsplit_once(')')?.1;
    let f: Vec<&str> = after.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

fn main() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/gltf");
    let mut scenes = Vec::new();
    for rel in ["CesiumMan/CesiumMan.glb", "Fox/Fox.glb"] {
        if let Ok(s) = kinema_scene::import_file(&dir.join(rel), &Default::default()) {
            scenes.push((rel.to_string(), s));
        }
    }
    scenes.push(("tube100k".into(), kinema_scene::procedural::generated::skinned_tube(128, 1249, 80)));
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("pool");
    for (name, scene) in scenes {
        let anims = AnimationSet::new(&scene).expect("clips");
        let clip = ClipSelection::One(0);
        let plan = MotionPlan::new(&scene, &anims, clip);
        let mut pose = Pose::rest(&scene);
        let mut out = Deformed::new(&scene, &plan);
        let verts = out.vertex_count();
        let frames = (300_000_000 / verts.max(1)).max(100);
        pool.install(|| {
            let (c0, w0) = (cpu_seconds(), Instant::now());
            for f in 0..frames {
                evaluate(&scene, &anims, clip, f as f32 / 60.0 % 2.0, &mut pose);
                deform(&scene, &pose, &plan, &mut out);
            }
            let wall = w0.elapsed().as_secs_f64();
            let cpu = cpu_seconds().zip(c0).map_or(wall, |(a, b)| a - b);
            let total = (verts * frames) as f64;
            println!(
                "{name:<28} {verts:>7} vertices  {:>7.1} M vertices/s per core (CPU time)  {:>7.1} M/s wall",
                total / cpu / 1e6,
                total / wall / 1e6
            );
        });
    }
}
