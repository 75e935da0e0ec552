//! obvhs 0.4: CWBVH (its medium build preset), its Möller–Trumbore triangles in BVH order.

use crate::util::{median_of, time_ms, Mesh, Opts, Row, Tracer};
use glam::{Vec3, Vec3A};
use obvhs::cwbvh::builder::build_cwbvh_from_tris;
use obvhs::cwbvh::CwBvh;
use obvhs::ray::{Ray as ORay, RayHit};
use obvhs::triangle::Triangle;
use obvhs::BvhBuildParams;
use std::time::Duration;

struct Obvhs<'a> {
    bvh: CwBvh,
    sorted: Vec<Triangle>,
    mesh: &'a Mesh,
}

#[inline]
fn to(r: &kinema_bvh::Ray) -> ORay {
    ORay::new(Vec3A::from(r.origin), Vec3A::from(r.dir), r.tmin, r.tmax)
}

impl Tracer for Obvhs<'_> {
    #[inline]
    fn closest(&self, r: &kinema_bvh::Ray) -> Option<(f32, Vec3)> {
        let mut hit = RayHit::none();
        self.bvh.ray_traverse(to(r), &mut hit, |ray, id| self.sorted[id].intersect(ray)).then(|| {
            let prim = self.bvh.primitive_indices[hit.primitive_id as usize] as usize;
            (hit.t, self.mesh.normal(prim))
        })
    }
    #[inline]
    fn closest_t(&self, r: &kinema_bvh::Ray) -> Option<f32> {
        let mut hit = RayHit::none();
        self.bvh.ray_traverse(to(r), &mut hit, |ray, id| self.sorted[id].intersect(ray)).then_some(hit.t)
    }
    #[inline]
    fn occluded(&self, r: &kinema_bvh::Ray) -> bool {
        !self.bvh.ray_traverse_miss(to(r), |ray, id| self.sorted[id].intersect(ray))
    }
}

pub fn build<'a>(mesh: &'a Mesh, opts: &Opts) -> (Row, Box<dyn Tracer + 'a>) {
    let tris: Vec<Triangle> = (0..mesh.indices.len())
        .map(|i| {
            let [a, b, c] = mesh.triangle(i);
            Triangle { v0: a.into(), v1: b.into(), v2: c.into() }
        })
        .collect();
    let params = BvhBuildParams::medium_build();
    let build = median_of(opts.runs, || time_ms(|| build_cwbvh_from_tris(&tris, params, &mut Duration::default())).0);
    let bvh = build_cwbvh_from_tris(&tris, params, &mut Duration::default());
    let sorted = bvh.primitive_indices.iter().map(|&i| tris[i as usize]).collect();
    let mut row = Row::new("obvhs 0.4 cwbvh (medium)", build);
    row.nodes = Some(bvh.nodes.len());
    (row, Box::new(Obvhs { bvh, sorted, mesh }))
}
