//! Embree 3 (Debian's libembree-dev through the `embree3` crate): MEDIUM and HIGH scene
//! builds, MEDIUM with `RTC_SCENE_FLAG_ROBUST` (its watertight configuration), single rays (`rtcIntersect1` / `rtcOccluded1`), and the configuration in which
//! Embree 3 refits: a LOW-quality scene with `RTC_SCENE_FLAG_DYNAMIC` holding a geometry of
//! `RTC_BUILD_QUALITY_REFIT`. In any other configuration a commit after a vertex update is a
//! full rebuild, so only that row carries a refit time (and it is checked to be one).

use crate::util::{median_of, time_ms, Mesh, Opts, Row, Tracer};
use embree3::{
    BufferUsage, BuildQuality, Config, Device, Format, GeometryKind, IntersectContext, Ray, RayHit, Scene, SceneFlags,
};
use glam::Vec3;
use kinema_bench_support::standard_rays::StandardView;

/// How a scene is configured.
#[derive(Clone, Copy, PartialEq)]
enum Kind {
    /// Embree's defaults at a build quality: Möller-Trumbore triangles, fast traversal.
    Static(BuildQuality),
    /// `RTC_SCENE_FLAG_ROBUST` at a build quality: Embree's watertight configuration (robust
    /// node tests, Plücker triangles over `Triangle4v`), the like of Kinema's watertight test.
    Robust(BuildQuality),
    /// The dynamic configuration: LOW scene quality, `DYNAMIC` flag, geometry quality `REFIT`.
    Refit,
}

/// A one-geometry scene of `mesh` configured as `kind`.
fn scene(device: &Device, mesh: &Mesh, kind: Kind) -> Scene<'static> {
    let mut scene = device.create_scene().expect("scene");
    let refit = kind == Kind::Refit;
    match kind {
        Kind::Static(q) => scene.set_build_quality(q),
        Kind::Robust(q) => {
            scene.set_flags(SceneFlags::ROBUST);
            scene.set_build_quality(q);
        }
        Kind::Refit => {
            scene.set_flags(SceneFlags::DYNAMIC);
            scene.set_build_quality(BuildQuality::LOW);
        }
    }
    let mut g = device.create_geometry(GeometryKind::TRIANGLE).expect("geometry");
    let nv = mesh.positions.len();
    g.set_new_buffer::<[f32; 3]>(BufferUsage::VERTEX, 0, Format::FLOAT3, 12, nv)
        .expect("vertices")
        .copy_from_slice(&mesh.positions.iter().map(|p| p.to_array()).collect::<Vec<_>>());
    g.set_new_buffer::<[u32; 3]>(BufferUsage::INDEX, 0, Format::UINT3, 12, mesh.indices.len())
        .expect("indices")
        .copy_from_slice(&mesh.indices);
    if refit {
        g.set_build_quality(BuildQuality::REFIT);
    }
    let g = g.commit();
    scene.attach_geometry(&g);
    scene.commit();
    scene
}

struct Embree {
    scene: Scene<'static>,
}

#[inline]
fn ray(r: &kinema_bvh::Ray) -> Ray {
    Ray::segment(r.origin.to_array(), r.dir.to_array(), r.tmin, r.tmax)
}

impl Tracer for Embree {
    #[inline]
    fn closest(&self, r: &kinema_bvh::Ray) -> Option<(f32, Vec3)> {
        let mut ctx = IntersectContext::incoherent();
        let mut rh = RayHit::from(ray(r));
        self.scene.intersect(&mut ctx, &mut rh);
        rh.hit.is_valid().then(|| (rh.ray.tfar, Vec3::from(rh.hit.normal())))
    }
    #[inline]
    fn occluded(&self, r: &kinema_bvh::Ray) -> bool {
        let mut ctx = IntersectContext::incoherent();
        let mut rr = ray(r);
        self.scene.occluded(&mut ctx, &mut rr)
    }
}

/// Writes `pos` into the scene's vertex buffer, marks it updated and commits: a refit in the
/// dynamic configuration.
fn update(scene: &mut Scene<'static>, pos: &[[f32; 3]]) {
    scene.with_geometry_buffer_mut::<[f32; 3], _>(0, BufferUsage::VERTEX, 0, |v| v.copy_from_slice(pos)).expect("map");
    scene.update_geometry_buffer(0, BufferUsage::VERTEX, 0);
    scene.commit_geometry(0);
    scene.commit();
}

/// Median ms of a refit of the dynamic scene `rs` to the mesh's own vertices (Kinema's refit
/// is timed the same way), taken after one refit to a different pose so that every timed
/// commit starts from moved boxes.
fn refit_ms(rs: &mut Scene<'static>, mesh: &Mesh, runs: usize) -> f64 {
    let pos: Vec<[f32; 3]> = mesh.positions.iter().map(|p| p.to_array()).collect();
    let moved: Vec<[f32; 3]> = mesh.positions.iter().map(|p| (*p * 1.01 + Vec3::splat(0.01)).to_array()).collect();
    median_of(runs, || {
        update(rs, &moved);
        time_ms(|| update(rs, &pos)).0
    })
}

/// Checks that the dynamic configuration refits rather than rebuilds: a refit keeps the tree's
/// topology, so after a refit to a pose whose triangles are shuffled across the mesh the tree
/// traces much slower than a fresh build of that pose, while a rebuild would trace alike.
/// Returns (refitted, rebuilt) ms for the rays of `probe` (a few hundred: the refitted tree
/// can be a thousand times slower).
fn refit_probe(device: &Device, mesh: &Mesh, probe: &[kinema_bvh::Ray]) -> (f64, f64) {
    // Shuffle whole triangles: triangle i takes the vertices of triangle (i * 7919) mod n.
    let n = mesh.indices.len();
    let mut shuffled = mesh.positions.clone();
    for (i, tri) in mesh.indices.iter().enumerate() {
        let src = mesh.indices[(i * 7919) % n];
        for k in 0..3 {
            shuffled[tri[k] as usize] = mesh.positions[src[k] as usize];
        }
    }
    let shuffled_mesh = Mesh { positions: shuffled, indices: mesh.indices.clone() };
    let mut rs = scene(device, mesh, Kind::Refit);
    update(&mut rs, &shuffled_mesh.positions.iter().map(|p| p.to_array()).collect::<Vec<_>>());
    let fresh = scene(device, &shuffled_mesh, Kind::Refit);
    let trace = |scene: Scene<'static>| {
        let e = Embree { scene };
        time_ms(|| probe.iter().filter(|r| e.closest(r).is_some()).count()).0
    };
    (trace(rs), trace(fresh))
}

pub fn build(mesh: &Mesh, opts: &Opts) -> Vec<(Row, Box<dyn Tracer + 'static>)> {
    let device = Device::with_config(Config { threads: opts.threads as u32, ..Config::default() }).expect("device");
    let mut out: Vec<(Row, Box<dyn Tracer>)> = Vec::new();
    for (label, kind) in [
        ("embree3 MEDIUM", Kind::Static(BuildQuality::MEDIUM)),
        ("embree3 MEDIUM robust", Kind::Robust(BuildQuality::MEDIUM)),
        ("embree3 HIGH", Kind::Static(BuildQuality::HIGH)),
    ] {
        let build = median_of(opts.runs, || time_ms(|| scene(&device, mesh, kind)).0);
        out.push((Row::new(label, build), Box::new(Embree { scene: scene(&device, mesh, kind) })));
    }
    let label = "embree3 LOW dynamic (refit)";
    let build = median_of(opts.runs, || time_ms(|| scene(&device, mesh, Kind::Refit)).0);
    let mut rs = scene(&device, mesh, Kind::Refit);
    let mut row = Row::new(label, build);
    row.refit_ms = Some(refit_ms(&mut rs, mesh, opts.runs));
    let all = StandardView::of_points(&mesh.positions).small_batch();
    let probe: Vec<kinema_bvh::Ray> = all.iter().step_by((all.len() / 512).max(1)).copied().collect();
    let (refitted, rebuilt) = refit_probe(&device, mesh, &probe);
    println!(
        "{label}: refit {:.3} ms vs its build {build:.2} ms; after a refit to shuffled triangles the tree traces \
         {:.1}x slower than a fresh build of them ({refitted:.1} vs {rebuilt:.1} ms): {}\n",
        row.refit_ms.unwrap_or(f64::NAN),
        refitted / rebuilt,
        if refitted > 2.0 * rebuilt { "a refit (topology kept)" } else { "NOT a refit: check the configuration" }
    );
    out.push((row, Box::new(Embree { scene: rs })));
    out
}
