//! Embree 3 (Debian's libembree-dev through the `embree3` crate): MEDIUM and HIGH scene
//! builds, single rays (`rtcIntersect1` / `rtcOccluded1`), refit via `RTC_BUILD_QUALITY_REFIT`.

use crate::util::{median_of, time_ms, Mesh, Opts, Row, Tracer};
use embree3::{BufferUsage, BuildQuality, Config, Device, Format, GeometryKind, IntersectContext, Ray, RayHit, Scene};
use glam::Vec3;

fn scene(device: &Device, mesh: &Mesh, quality: BuildQuality, refit: bool) -> Scene<'static> {
    let mut scene = device.create_scene().expect("scene");
    scene.set_build_quality(quality);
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

/// Median ms of a refit: write the (same) vertices, mark the buffer updated, commit.
fn refit_ms(device: &Device, mesh: &Mesh, runs: usize) -> f64 {
    let mut rs = scene(device, mesh, BuildQuality::MEDIUM, true);
    let pos: Vec<[f32; 3]> = mesh.positions.iter().map(|p| p.to_array()).collect();
    median_of(runs, || {
        time_ms(|| {
            rs.with_geometry_buffer_mut::<[f32; 3], _>(0, BufferUsage::VERTEX, 0, |v| v.copy_from_slice(&pos))
                .expect("map");
            rs.update_geometry_buffer(0, BufferUsage::VERTEX, 0);
            rs.commit_geometry(0);
            rs.commit();
        })
        .0
    })
}

pub fn build(mesh: &Mesh, opts: &Opts) -> Vec<(Row, Box<dyn Tracer + 'static>)> {
    let device = Device::with_config(Config { threads: opts.threads as u32, ..Config::default() }).expect("device");
    let mut out: Vec<(Row, Box<dyn Tracer>)> = Vec::new();
    for (label, q) in [("embree3 MEDIUM", BuildQuality::MEDIUM), ("embree3 HIGH", BuildQuality::HIGH)] {
        let build = median_of(opts.runs, || time_ms(|| scene(&device, mesh, q, false)).0);
        let mut row = Row::new(label, build);
        if q == BuildQuality::MEDIUM {
            row.refit_ms = Some(refit_ms(&device, mesh, opts.runs));
        }
        out.push((row, Box::new(Embree { scene: scene(&device, mesh, q, false) })));
    }
    out
}
