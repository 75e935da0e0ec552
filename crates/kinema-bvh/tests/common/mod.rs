//! Shared helpers for the integration tests: deterministic random geometry, meshes, brute force.
#![allow(dead_code)]

use glam::Vec3;
use kinema_bvh::{intersect_triangle, BuildConfig, Builder, Hit, Ray, TriangleTest};

/// PCG's output hash (the benchmark rays use the same one).
fn pcg_hash(x: u32) -> u32 {
    let state = x.wrapping_mul(747_796_405).wrapping_add(2_891_336_453);
    let word = ((state >> ((state >> 28) + 4)) ^ state).wrapping_mul(277_803_737);
    (word >> 22) ^ word
}

/// A small deterministic RNG (PCG hash of a counter).
pub struct Prng(pub u32);

impl Prng {
    pub fn u32(&mut self) -> u32 {
        self.0 = self.0.wrapping_add(1);
        pcg_hash(self.0 ^ 0x9e37_79b9)
    }
    /// Uniform in [0, 1).
    pub fn f(&mut self) -> f32 {
        (self.u32() >> 8) as f32 / (1u32 << 24) as f32
    }
    pub fn range(&mut self, a: f32, b: f32) -> f32 {
        a + (b - a) * self.f()
    }
    pub fn vec(&mut self, a: f32, b: f32) -> Vec3 {
        Vec3::new(self.range(a, b), self.range(a, b), self.range(a, b))
    }
    pub fn unit(&mut self) -> Vec3 {
        loop {
            let v = self.vec(-1.0, 1.0);
            if v.length_squared() > 1e-4 && v.length_squared() <= 1.0 {
                return v.normalize();
            }
        }
    }
}

/// A triangle soup: `n` triangles of size up to `size` inside `[-1, 1]^3`, some degenerate.
pub fn soup(rng: &mut Prng, n: usize, size: f32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let mut pos = Vec::with_capacity(3 * n);
    for i in 0..n {
        let c = rng.vec(-1.0, 1.0);
        let a = c + rng.vec(-size, size);
        let b = c + rng.vec(-size, size);
        let d = match i % 17 {
            0 => a,                 // zero area: repeated vertex
            1 => a + (b - a) * 0.5, // zero area: collinear
            _ => c + rng.vec(-size, size),
        };
        pos.extend([a, b, d]);
    }
    let idx = (0..n as u32).map(|i| [3 * i, 3 * i + 1, 3 * i + 2]).collect();
    (pos, idx)
}

/// Rays from a shell around the unit cube towards random points inside it.
pub fn rays(rng: &mut Prng, n: usize) -> Vec<Ray> {
    (0..n)
        .map(|i| {
            let o = rng.unit() * 3.0;
            let target = rng.vec(-1.0, 1.0);
            let mut r = Ray::new(o, target - o);
            if i % 5 == 0 {
                r.tmax = rng.range(0.5, 1.5);
            }
            if i % 7 == 0 {
                r.tmin = rng.range(0.0, 0.5);
            }
            r
        })
        .collect()
}

/// Closest hit over all triangles with the documented tie rule.
pub fn brute_closest(pos: &[Vec3], idx: &[[u32; 3]], ray: &Ray, test: TriangleTest, inst: u32, hit: &mut Hit) {
    for (p, t) in idx.iter().enumerate() {
        let v = t.map(|i| pos[i as usize]);
        if let Some((tt, u, vv)) = intersect_triangle(ray, v, test) {
            if Hit::closer_than(tt, inst, p as u32, hit) {
                *hit = Hit { t: tt, u, v: vv, prim: p as u32, inst };
            }
        }
    }
}

pub fn brute_any(pos: &[Vec3], idx: &[[u32; 3]], ray: &Ray, test: TriangleTest) -> bool {
    idx.iter().any(|t| intersect_triangle(ray, t.map(|i| pos[i as usize]), test).is_some())
}

/// Every builder with small leaves and large ones, serial and parallel.
pub fn configs() -> Vec<BuildConfig> {
    let mut v = vec![BuildConfig::fast(), BuildConfig::balanced(), BuildConfig::high()];
    v.push(BuildConfig { builder: Builder::BinnedSah { bins: 4 }, max_leaf_size: 1, ..BuildConfig::balanced() });
    v.push(BuildConfig { max_leaf_size: 16, parallel_threshold: 64, ..BuildConfig::balanced() });
    v.push(BuildConfig { parallel_threshold: 64, ..BuildConfig::fast() });
    v
}

/// Icosphere of radius 1 with `sub` subdivisions (shared vertices; closed, consistently wound).
pub fn icosphere(sub: u32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let t = (1.0 + 5f32.sqrt()) / 2.0;
    let mut pos: Vec<Vec3> = [
        (-1.0, t, 0.0),
        (1.0, t, 0.0),
        (-1.0, -t, 0.0),
        (1.0, -t, 0.0),
        (0.0, -1.0, t),
        (0.0, 1.0, t),
        (0.0, -1.0, -t),
        (0.0, 1.0, -t),
        (t, 0.0, -1.0),
        (t, 0.0, 1.0),
        (-t, 0.0, -1.0),
        (-t, 0.0, 1.0),
    ]
    .iter()
    .map(|&(x, y, z)| Vec3::new(x, y, z).normalize())
    .collect();
    let mut idx: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..sub {
        let mut mid = std::collections::HashMap::new();
        let mut next = Vec::new();
        for t in &idx {
            let m: Vec<u32> = (0..3)
                .map(|k| {
                    let (a, b) = (t[k].min(t[(k + 1) % 3]), t[k].max(t[(k + 1) % 3]));
                    *mid.entry((a, b)).or_insert_with(|| {
                        pos.push(((pos[a as usize] + pos[b as usize]) * 0.5).normalize());
                        pos.len() as u32 - 1
                    })
                })
                .collect();
            next.extend([[t[0], m[0], m[2]], [t[1], m[1], m[0]], [t[2], m[2], m[1]], [m[0], m[1], m[2]]]);
        }
        idx = next;
    }
    (pos, idx)
}

/// Closed axis-aligned cube `[-1, 1]^3`, each face an `n x n` grid of quads (shared vertices,
/// wound counter-clockwise seen from outside).
pub fn grid_cube(n: u32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let mut pos = Vec::new();
    let mut map = std::collections::HashMap::new();
    let mut vid = |p: Vec3, pos: &mut Vec<Vec3>| -> u32 {
        let key = (p * n as f32).round().as_ivec3();
        *map.entry((key.x, key.y, key.z)).or_insert_with(|| {
            pos.push(p);
            pos.len() as u32 - 1
        })
    };
    let mut idx = Vec::new();
    for axis in 0..3 {
        for side in [-1.0f32, 1.0] {
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            for i in 0..n {
                for j in 0..n {
                    let corner = |di: u32, dj: u32| {
                        let mut p = Vec3::ZERO;
                        p[axis] = side;
                        p[u] = -1.0 + 2.0 * (i + di) as f32 / n as f32;
                        p[v] = -1.0 + 2.0 * (j + dj) as f32 / n as f32;
                        p
                    };
                    let q = [corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)].map(|p| vid(p, &mut pos));
                    if side > 0.0 {
                        idx.push([q[0], q[1], q[2]]);
                        idx.push([q[0], q[2], q[3]]);
                    } else {
                        idx.push([q[0], q[2], q[1]]);
                        idx.push([q[0], q[3], q[2]]);
                    }
                }
            }
        }
    }
    (pos, idx)
}

pub fn assert_bits_eq(a: &Hit, b: &Hit, what: &str) {
    assert!(
        a.t.to_bits() == b.t.to_bits()
            && a.u.to_bits() == b.u.to_bits()
            && a.v.to_bits() == b.v.to_bits()
            && a.prim == b.prim
            && a.inst == b.inst,
        "{what}: {a:?} != {b:?}"
    );
}

/// The repository's test-data helpers (where `../shared` is, the sphere flake generator).
#[path = "../../../../tests/support/data.rs"]
mod data;

/// Unnormalised geometric normal of triangle `prim`.
pub fn normal(pos: &[Vec3], idx: &[[u32; 3]], prim: u32) -> Vec3 {
    let [a, b, c] = idx[prim as usize].map(|k| pos[k as usize]);
    (b - a).cross(c - a)
}

/// A benchmark mesh of `../shared/bench` by name (`"bunny"`), all primitives concatenated;
/// the sphere flakes are generated. `None` after a `SKIPPED` notice when the file is absent
/// (a failure under CI).
pub fn shared_mesh(name: &str) -> Option<(Vec<Vec3>, Vec<[u32; 3]>)> {
    if let Some(depth) = name.strip_prefix("sphereflake_d").and_then(|d| d.parse().ok()) {
        let pos: Vec<Vec3> = data::sphere_flake_triangles(depth).into_iter().map(Vec3::from).collect();
        let idx = (0..pos.len() as u32 / 3).map(|i| [3 * i, 3 * i + 1, 3 * i + 2]).collect();
        return Some((pos, idx));
    }
    let path = data::shared_bench(&format!("{name}.glb"))?;
    Some(kinema_bench_support::glb_triangles(&path).expect("a benchmark mesh"))
}

/// Each triangle moves as a whole by its own random offset of up to `amount`.
pub fn scatter_triangles(rng: &mut Prng, pos: &[Vec3], idx: &[[u32; 3]], amount: f32) -> Vec<Vec3> {
    let mut out = pos.to_vec();
    for t in idx {
        let d = rng.vec(-amount, amount);
        for &i in t {
            out[i as usize] = pos[i as usize] + d;
        }
    }
    out
}

/// `blas`, a fresh build of `pos`/`idx` with `cfg` and brute force return bit-identical
/// closest hits on every ray, and `blas` agrees with the fresh build on occlusion; `what`
/// names the tree under test in failures.
pub fn same_hits_as_a_rebuild(
    blas: &kinema_bvh::Blas,
    (pos, idx): (&[Vec3], &[[u32; 3]]),
    cfg: &BuildConfig,
    rays: &[Ray],
    what: &str,
) {
    let rebuilt = kinema_bvh::Blas::build(pos, idx, cfg).unwrap();
    for r in rays {
        let (mut a, mut b, mut c) = (Hit::NONE, Hit::NONE, Hit::NONE);
        blas.intersect(r, &mut a, TriangleTest::Watertight);
        rebuilt.intersect(r, &mut b, TriangleTest::Watertight);
        brute_closest(pos, idx, r, TriangleTest::Watertight, 0, &mut c);
        assert_bits_eq(&a, &b, &format!("{what} vs rebuild"));
        assert_bits_eq(&a, &c, &format!("{what} vs brute force"));
        assert_eq!(blas.occluded(r, TriangleTest::Watertight), rebuilt.occluded(r, TriangleTest::Watertight), "{what}");
    }
}
