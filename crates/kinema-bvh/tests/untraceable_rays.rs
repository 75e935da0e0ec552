//! Rays that cannot hit anything meaningfully (NaN or infinite origin or
//! direction, zero direction, NaN or empty interval) report no hit and no
//! occlusion, through a BLAS and through a TLAS. A NaN ray once defeated
//! the slab test's rejection of empty child slots (found by fuzzing).

use glam::{Affine3A, Vec3};
use kinema_bvh::{Blas, BuildConfig, Hit, Instance, Ray, Tlas, TriangleTest};

fn soup() -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let mut p = Vec::new();
    for i in 0..64 {
        let o = Vec3::new((i % 8) as f32, (i / 8) as f32, 0.0);
        p.extend([o, o + Vec3::X, o + Vec3::Y]);
    }
    let idx = (0..64u32).map(|t| [3 * t, 3 * t + 1, 3 * t + 2]).collect();
    (p, idx)
}

#[test]
fn untraceable_rays_hit_nothing() {
    let (p, idx) = soup();
    for config in [BuildConfig::fast(), BuildConfig::balanced(), BuildConfig::high()] {
        let blas = Blas::build(&p, &idx, &config).expect("build");
        let blases = vec![blas];
        let tlas = Tlas::build(&[Instance::new(0, Affine3A::IDENTITY)], &blases);
        let good = Ray::new(Vec3::new(0.2, 0.2, 1.0), Vec3::NEG_Z);
        let mut hit = Hit::NONE;
        assert!(blases[0].intersect(&good, &mut hit, TriangleTest::Watertight), "control ray hits");
        let nan = f32::NAN;
        let bad = [
            Ray { origin: Vec3::new(0.2, nan, 1.0), ..good },
            Ray { dir: Vec3::new(0.0, 0.0, nan), ..good },
            Ray { origin: Vec3::new(f32::INFINITY, 0.2, 1.0), ..good },
            Ray { dir: Vec3::ZERO, ..good },
            Ray { tmin: nan, ..good },
            Ray { tmax: nan, ..good },
            Ray { tmin: 2.0, tmax: 1.0, ..good },
        ];
        for ray in bad {
            for test in [TriangleTest::Watertight, TriangleTest::MollerTrumbore] {
                let mut hit = Hit::NONE;
                assert!(!blases[0].intersect(&ray, &mut hit, test), "{ray:?}");
                assert!(!blases[0].occluded(&ray, test), "{ray:?}");
                assert!(!tlas.intersect(&blases, &ray, !0, test, &mut hit), "{ray:?}");
                assert!(!tlas.occluded(&blases, &ray, !0, test), "{ray:?}");
                assert_eq!(hit, Hit::NONE);
            }
        }
    }
}
