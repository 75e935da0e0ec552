//! Mesh loading, timing and table printing for the BVH peer benchmark.

use glam::Vec3;
use kinema_bench_support::standard_rays::{self as sr, Checksum, StandardView};
use kinema_bvh::Ray;

/// The repository's test-data helpers (the sphere flake generator).
#[path = "../../../../tests/support/data.rs"]
mod data;

/// Command-line options (`cargo bench` adds `--bench`).
#[derive(clap::Parser, Debug)]
struct Args {
    /// Rounds per trace timing; the median is reported.
    #[arg(long, default_value_t = 5)]
    runs: usize,
    /// Build threads of every library (traversal is single-threaded).
    #[arg(long, default_value_t = 1)]
    threads: usize,
    /// Add sphereflake_d4 to the default meshes.
    #[arg(long)]
    all: bool,
    /// Passed by `cargo bench` to every bench; ignored.
    #[arg(long, hide = true)]
    bench: bool,
    /// Meshes of `../shared/bench` by name (`.glb` optional); the standard set when none.
    meshes: Vec<String>,
}

/// The options the benchmark runs with.
pub struct Opts {
    pub runs: usize,
    pub threads: usize,
    pub meshes: Vec<String>,
}

impl Opts {
    /// The options of this process's command line; exits with clap's message on a bad one.
    pub fn parse() -> Self {
        let a = <Args as clap::Parser>::parse();
        let mut meshes: Vec<String> = a.meshes.iter().map(|m| m.trim_end_matches(".glb").to_string()).collect();
        if meshes.is_empty() {
            meshes =
                ["suzanne", "legocar", "head", "bunny", "bunny_indexed", "sphereflake_d3"].map(String::from).to_vec();
            if a.all {
                meshes.push("sphereflake_d4".into());
            }
        }
        Opts { runs: a.runs, threads: a.threads, meshes }
    }
}

/// A triangle mesh loaded from `../shared/bench/NAME.glb` (the sphere flakes are generated
/// when that folder is absent).
pub struct Mesh {
    pub positions: Vec<Vec3>,
    pub indices: Vec<[u32; 3]>,
}

fn bench_dir() -> std::path::PathBuf {
    if let Ok(d) = std::env::var("KINEMA_BENCH_DIR") {
        return d.into();
    }
    data::shared_root().join("bench")
}

impl Mesh {
    /// `None` (with a notice) when the file is absent and cannot be generated.
    pub fn load(name: &str) -> Option<Mesh> {
        let path = bench_dir().join(format!("{name}.glb"));
        if !path.exists() {
            if let Some(depth) = name.strip_prefix("sphereflake_d").and_then(|d| d.parse().ok()) {
                let positions: Vec<Vec3> = data::sphere_flake_triangles(depth).into_iter().map(Vec3::from).collect();
                let indices = (0..positions.len() as u32 / 3).map(|i| [3 * i, 3 * i + 1, 3 * i + 2]).collect();
                return Some(Mesh { positions, indices });
            }
            println!("(skipped {name}: {} absent; the optional ../shared/bench, see README)\n", path.display());
            return None;
        }
        let (positions, indices) = kinema_bench_support::glb_triangles(&path).unwrap_or_else(|e| panic!("{e}"));
        Some(Mesh { positions, indices })
    }

    /// Geometric normal of triangle `i` (unnormalised).
    pub fn normal(&self, i: usize) -> Vec3 {
        let [a, b, c] = self.indices[i].map(|k| self.positions[k as usize]);
        (b - a).cross(c - a)
    }

    pub fn triangle(&self, i: usize) -> [Vec3; 3] {
        self.indices[i].map(|k| self.positions[k as usize])
    }
}

pub use kinema_bench_support::{median, median_of, time_ms};

/// A library's traced structure: closest hit `(t, geometric normal)` and occlusion.
pub trait Tracer {
    fn closest(&self, r: &Ray) -> Option<(f32, Vec3)>;
    /// The closest hit's `t` alone: what the timed closest-hit batches measure. A library whose
    /// normal would come from the harness's own copy of the mesh (a random read per hit that
    /// Embree, returning its own `Ng`, does not make) overrides this to skip it.
    fn closest_t(&self, r: &Ray) -> Option<f32> {
        self.closest(r).map(|h| h.0)
    }
    fn occluded(&self, r: &Ray) -> bool;
    /// Closest-hit batch (static dispatch inside; one dynamic call per batch).
    fn closest_batch(&self, rays: &[Ray]) -> Checksum {
        sr::trace_closest(rays, |r| self.closest_t(r))
    }
    fn occluded_batch(&self, rays: &[Ray]) -> Checksum {
        sr::trace_occlusion(rays, |r| self.occluded(r))
    }
    fn primary_hits(&self, rays: &[Ray]) -> (Checksum, Vec<sr::PrimaryHit>) {
        sr::trace_primary(rays, |r| self.closest(r))
    }
}

/// One library/configuration on one mesh.
pub struct Row {
    pub label: String,
    pub build_ms: f64,
    pub sah: Option<f32>,
    pub nodes: Option<usize>,
    pub refit_ms: Option<f64>,
    /// Primary rays: nodes visited and primitives tested per ray.
    pub per_ray: Option<(f64, f64)>,
    pub primary: Option<(f64, Checksum)>,
    pub shadow: Option<(f64, Checksum)>,
    pub diffuse: Option<(f64, Checksum)>,
}

impl Row {
    pub fn new(label: &str, build_ms: f64) -> Self {
        Row {
            label: label.into(),
            build_ms,
            sah: None,
            nodes: None,
            refit_ms: None,
            per_ray: None,
            primary: None,
            shadow: None,
            diffuse: None,
        }
    }
}

/// Traces primary, shadow and diffuse rays with every library, one library after the other
/// within each round; fills each row with the median time per kind and the checksums.
pub fn trace_interleaved(entries: &mut [(Row, Box<dyn Tracer + '_>)], mesh: &Mesh, opts: &Opts) {
    let view = StandardView::of_points(&mesh.positions);
    let primary = view.small_batch();
    let sets: Vec<(Vec<Ray>, Vec<Ray>)> = entries
        .iter()
        .map(|(_, t)| {
            let (_, hits) = t.primary_hits(&primary);
            (sr::shadow_rays(&view, &primary, &hits), sr::diffuse_rays(&view, &primary, &hits))
        })
        .collect();
    let mut times = vec![[Vec::new(), Vec::new(), Vec::new()]; entries.len()];
    let mut sums = vec![[Checksum::default(); 3]; entries.len()];
    for _ in 0..opts.runs.max(1) {
        for (i, (_, t)) in entries.iter().enumerate() {
            let (shadow, diffuse) = &sets[i];
            let (ms, c) = time_ms(|| t.closest_batch(&primary));
            times[i][0].push(ms);
            sums[i][0] = c;
            let (ms, c) = time_ms(|| t.occluded_batch(shadow));
            times[i][1].push(ms);
            sums[i][1] = c;
            let (ms, c) = time_ms(|| t.closest_batch(diffuse));
            times[i][2].push(ms);
            sums[i][2] = c;
        }
    }
    for (i, (row, _)) in entries.iter_mut().enumerate() {
        row.primary = Some((median(&mut times[i][0]), sums[i][0]));
        row.shadow = Some((median(&mut times[i][1]), sums[i][1]));
        row.diffuse = Some((median(&mut times[i][2]), sums[i][2]));
    }
}

fn mrays(x: Option<(f64, Checksum)>) -> String {
    x.map_or("-".into(), |(ms, c)| format!("{:.2}", c.rays as f64 / ms / 1e3))
}

fn sums(x: Option<(f64, Checksum)>, with_t: bool) -> String {
    x.map_or("-".into(), |(_, c)| if with_t { format!("{} / {:.6e}", c.hits, c.sum_t) } else { format!("{}", c.hits) })
}

fn opt<T: std::fmt::Display>(x: Option<T>) -> String {
    x.map_or("-".into(), |v| v.to_string())
}

pub fn print_rows(rows: &[Row]) {
    println!("| library | build ms | SAH | nodes | refit ms | nodes/prims per primary ray | primary Mrays/s | shadow Mrays/s | diffuse Mrays/s | primary hits / sum t | shadow occluded | diffuse hits |");
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for r in rows {
        println!(
            "| {} | {:.2} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.label,
            r.build_ms,
            r.sah.map_or("-".into(), |s| format!("{s:.2}")),
            opt(r.nodes),
            r.refit_ms.map_or("-".into(), |s| format!("{s:.3}")),
            r.per_ray.map_or("-".into(), |(n, p)| format!("{n:.1} / {p:.1}")),
            mrays(r.primary),
            mrays(r.shadow),
            mrays(r.diffuse),
            sums(r.primary, true),
            sums(r.shadow, false),
            sums(r.diffuse, false),
        );
    }
    // Ratios of the balanced Kinema tree against every peer (above 1: Kinema is faster).
    let Some(k) = rows.iter().find(|r| r.label.contains("balanced")) else { return };
    for p in rows.iter().filter(|r| !r.label.starts_with("kinema")) {
        print_ratio("kinema balanced", k, p);
    }
    // The like-for-like pairs: the same triangle test on both sides.
    let find = |label: &str| rows.iter().find(|r| r.label.starts_with(label));
    println!("\nLike for like (the same kind of triangle test):");
    for (ours, theirs, what) in [
        ("kinema balanced (binned 32)", "embree3 MEDIUM robust", "watertight"),
        ("kinema balanced, Möller-Trumbore", "embree3 MEDIUM", "Möller-Trumbore"),
    ] {
        if let (Some(k), Some(p)) = (find(ours), rows.iter().find(|r| r.label == theirs)) {
            print_ratio(&format!("{what}: {}", k.label), k, p);
        }
    }
    println!();
}

/// One line of Kinema row `k`'s speed over peer `p`'s (above 1: Kinema is faster).
fn print_ratio(name: &str, k: &Row, p: &Row) {
    let ratio = |a: Option<(f64, Checksum)>, b: Option<(f64, Checksum)>| match (a, b) {
        (Some(a), Some(b)) => format!("{:.2}x", b.0 / a.0),
        _ => "-".into(),
    };
    let refit = match (k.refit_ms, p.refit_ms) {
        (Some(k), Some(p)) => format!(", refit {:.2}x", p / k),
        _ => String::new(),
    };
    println!(
        "\n{name} vs {}: primary {}, shadow {}, diffuse {}, build {:.2}x{refit}",
        p.label,
        ratio(k.primary, p.primary),
        ratio(k.shadow, p.shadow),
        ratio(k.diffuse, p.diffuse),
        p.build_ms / k.build_ms
    );
}

/// `KINEMA_LEAF`, `KINEMA_CT`, `KINEMA_CI` override the leaf size and SAH costs (for tuning).
pub fn env_overrides(mut c: kinema_bvh::BuildConfig) -> kinema_bvh::BuildConfig {
    let get = |k: &str| std::env::var(k).ok().and_then(|v| v.parse::<f32>().ok());
    if let Some(v) = get("KINEMA_LEAF") {
        c.max_leaf_size = v as u32;
    }
    if let Some(v) = get("KINEMA_CT") {
        c.traversal_cost = v;
    }
    if let Some(v) = get("KINEMA_CI") {
        c.intersection_cost = v;
    }
    c
}
