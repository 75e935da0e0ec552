//! Times `Tlas::build` (binned SAH) and the LBVH TLAS over N random instances of one small
//! BLAS (for profiling the TLAS build: `perf record` this).
//!
//! `cargo run --release -p kinema-bvh --example tlas_build [-- N [REPEATS] [--grid]]`

use clap::Parser;
use glam::{Affine3A, EulerRot, Quat, Vec3};
use kinema_bench_support::{median, time_ms};
use kinema_bvh::{Aabb, Blas, BuildConfig, Builder, Instance, Tlas};

/// `tlas_build [N [REPEATS]]`.
#[derive(Parser, Debug)]
struct Args {
    /// Instances in the TLAS.
    #[arg(default_value_t = 16_000)]
    n: u32,
    /// Builds timed per builder; the median and minimum are printed.
    #[arg(default_value_t = 50)]
    repeats: usize,
    /// Time only the builders whose name contains this (`SAH`, `LBVH`).
    #[arg(long)]
    only: Option<String>,
    /// Place the instances as a crowd does: on a square grid over a floor (2.5 apart, 0.5 of
    /// jitter, a random turn about +Y, scale 0.8-1.2), not scattered through a 2000^3 cube.
    #[arg(long)]
    grid: bool,
    /// Time only the in-place rebuilds (no new trees, no refit): the steadiest figure.
    #[arg(long)]
    in_place: bool,
}

fn hash(mut x: u32) -> f32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7feb_352d);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846c_a68b);
    x ^= x >> 16;
    x as f32 / u32::MAX as f32
}

fn main() {
    let Args { n, repeats, only, grid, in_place } = Args::parse();
    let side = (n as f32).sqrt().ceil() as u32;
    let positions = vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z];
    let indices = vec![[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]];
    let blases = vec![Blas::build(&positions, &indices, &BuildConfig::balanced()).expect("a tetrahedron")];
    let instances: Vec<Instance> = (0..n)
        .map(|i| {
            let h = |k: u32| hash(i * 8 + k);
            if grid {
                let cell = Vec3::new((i % side) as f32, 0.0, (i / side) as f32) * 2.5;
                let t = cell + Vec3::new(h(3) - 0.5, 0.0, h(4) - 0.5);
                let q = Quat::from_rotation_y(6.3 * h(0));
                return Instance::new(
                    0,
                    Affine3A::from_scale_rotation_translation(Vec3::splat(0.8 + 0.4 * h(6)), q, t),
                );
            }
            let q = Quat::from_euler(EulerRot::XYZ, 6.3 * h(0), 6.3 * h(1), 6.3 * h(2));
            let t = Vec3::new(h(3), h(4), h(5)) * 2000.0;
            Instance::new(0, Affine3A::from_scale_rotation_translation(Vec3::splat(0.5 + h(6)), q, t))
        })
        .collect();
    let builders = [("binned SAH", Builder::BinnedSah { bins: 16 }), ("LBVH", Builder::Lbvh)];
    let blas_boxes: Vec<Aabb> = blases.iter().map(Blas::bounds).collect();
    for (name, builder) in builders.into_iter().filter(|(n, _)| only.as_deref().is_none_or(|o| n.contains(o))) {
        let new_runs = if in_place { 1 } else { repeats.max(1) };
        let mut ms: Vec<f64> =
            (0..new_runs).map(|_| time_ms(|| Tlas::build_with(&instances, &blases, builder)).0).collect();
        let mid = median(&mut ms);
        // In place, as a world rebuilds: the buffers of the last build are reused.
        let mut tlas = Tlas::build_with(&instances, &blases, builder);
        let mut again: Vec<f64> =
            (0..repeats.max(1)).map(|_| time_ms(|| tlas.rebuild(&instances, &blas_boxes, builder)).0).collect();
        let again_mid = median(&mut again);
        println!(
            "{name:>10}: {n} instances, new tree median {mid:.3} ms (min {:.3}), in place median {again_mid:.3} ms \
             (min {:.3}), SAH {:.2}",
            ms[0],
            again[0],
            tlas.sah_cost()
        );
    }
    if in_place {
        return;
    }
    // Refit, as a crowd's frames do: every instance moved a little (1% of the spread) and
    // turned, the tree refitted; SAH against a fresh binned build over the moved instances.
    // As in a world, one instance list is rewritten before each refit (untimed), so the
    // refit reads instances that were just written, not a cold copy per frame.
    let mut tlas = Tlas::build(&instances, &blases);
    let mut moved = instances.clone();
    let mut ms: Vec<f64> = (1..=repeats.max(1) as u32)
        .map(|f| {
            let step = Affine3A::from_translation(Vec3::new(20.0 * (f as f32 * 0.1).sin(), 0.0, 0.0));
            for (m, i) in moved.iter_mut().zip(&instances) {
                *m = Instance::new(i.blas, step * i.world_from_object);
            }
            time_ms(|| assert!(tlas.refit(&moved, &blases))).0
        })
        .collect();
    let mid = median(&mut ms);
    let fresh = Tlas::build(&moved, &blases).sah_cost();
    println!(
        "     refit: {n} instances, median {mid:.3} ms, min {:.3} ms, SAH {:.2} (a rebuild: {fresh:.2})",
        ms[0],
        tlas.sah_cost()
    );
}
