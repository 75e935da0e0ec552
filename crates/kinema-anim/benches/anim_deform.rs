//! evaluate + deform per frame (morph, then skin positions and normals) on
//! CesiumMan, Fox and a generated 100k-vertex skinned tube, on 1 and 2
//! rayon threads. Throughput is deformed vertices per second. The `top-k influences` group
//! skins the same scenes with each vertex's k largest influences only (the lossy knob of
//! `kinema bench --trade`), on one thread.
//!
//! `cargo bench -p kinema-anim --bench anim_deform`

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use kinema_anim::{deform, evaluate, AnimationSet, ClipSelection, Deformed, MotionPlan, Pose};
use kinema_scene::Scene;
use std::hint::black_box;
use std::path::PathBuf;

fn sample(rel: &str) -> Option<Scene> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/gltf").join(rel);
    kinema_scene::import_file(&path, &Default::default()).ok()
}

fn scenes() -> Vec<(&'static str, Scene)> {
    let mut v = Vec::new();
    if let Some(s) = sample("CesiumMan/CesiumMan.glb") {
        v.push(("CesiumMan", s));
    }
    if let Some(s) = sample("Fox/Fox.glb") {
        v.push(("Fox", s));
    }
    v.push(("tube100k", kinema_scene::procedural::generated::skinned_tube(128, 1249, 80)));
    v
}

/// One frame's work: pose at `t`, deform every deforming instance.
struct Frame {
    scene: Scene,
    anims: AnimationSet,
    plan: MotionPlan,
    pose: Pose,
    out: Deformed,
}

impl Frame {
    fn new(scene: Scene) -> Self {
        let anims = AnimationSet::new(&scene).expect("clips convert");
        let plan = MotionPlan::new(&scene, &anims, ClipSelection::One(0));
        let pose = Pose::rest(&scene);
        let out = Deformed::new(&scene, &plan);
        Frame { scene, anims, plan, pose, out }
    }

    fn run(&mut self, t: f32) {
        evaluate(&self.scene, &self.anims, ClipSelection::One(0), t, &mut self.pose);
        deform(&self.scene, &self.pose, &self.plan, &mut self.out);
        black_box(&self.out);
    }
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("evaluate+deform");
    for (name, scene) in scenes() {
        let mut frame = Frame::new(scene);
        let vertices = frame.out.vertex_count() as u64;
        group.throughput(Throughput::Elements(vertices));
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("thread pool");
            let id = BenchmarkId::new(format!("{name} ({vertices} vertices)"), format!("{threads} threads"));
            let mut t = 0.0f32;
            group.bench_function(id, |b| {
                b.iter(|| {
                    t = (t + 1.0 / 60.0) % 2.0;
                    pool.install(|| frame.run(t));
                });
            });
        }
    }
    group.finish();
}

fn bench_influences(c: &mut Criterion) {
    let mut group = c.benchmark_group("top-k influences");
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("thread pool");
    for (name, scene) in scenes() {
        for k in [0usize, 2, 1] {
            let mut limited = scene.clone();
            if k > 0 {
                kinema_anim::influences::limit_influences(&mut limited, k);
            }
            let mut frame = Frame::new(limited);
            group.throughput(Throughput::Elements(frame.out.vertex_count() as u64));
            let label = if k == 0 { "all".to_string() } else { format!("top {k}") };
            let mut t = 0.0f32;
            group.bench_function(BenchmarkId::new(name, label), |b| {
                b.iter(|| {
                    t = (t + 1.0 / 60.0) % 2.0;
                    pool.install(|| frame.run(t));
                });
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench, bench_influences);
criterion_main!(benches);
