//! Emissive triangles are chosen for next-event estimation in proportion to their power
//! (area × luminance), not their area: a diffuse floor under a small bright quad and a large
//! dim one converges to the closed-form irradiance of the two rectangles, and with less
//! variance than the former area sampling (reproduced here by an independent estimator).

use glam::{Quat, Vec2, Vec3};
use kinema_scene::procedural::SceneBuilder;
use kinema_scene::{Material, Plane, Primitive};
use kinema_trace::sampling::{cosine_hemisphere, Rng};
use kinema_trace::{render, Camera, ClipSelection, Environment, Film, RenderMode, RenderSettings, World, WorldConfig};
use std::f32::consts::PI;

const SIZE: u32 = 12;

/// A rectangular emitter facing down: centre, half extents in x and z, radiance.
#[derive(Clone, Copy)]
struct Lamp {
    centre: Vec3,
    half: Vec2,
    le: f32,
}

impl Lamp {
    fn corners(&self) -> [Vec3; 4] {
        let (c, h) = (self.centre, self.half);
        [
            c + Vec3::new(-h.x, 0.0, -h.y),
            c + Vec3::new(h.x, 0.0, -h.y),
            c + Vec3::new(h.x, 0.0, h.y),
            c + Vec3::new(-h.x, 0.0, h.y),
        ]
    }

    fn area(&self) -> f32 {
        4.0 * self.half.x * self.half.y
    }

    /// Irradiance at `x` (normal +y) from unit radiance over the rectangle, by Lambert's
    /// polygon formula: E = ½ Σ_k θ_k n·unit(r_k × r_{k+1}).
    fn unit_irradiance(&self, x: Vec3) -> f32 {
        let c = self.corners();
        let mut e = 0.0;
        for k in 0..4 {
            let (a, b) = ((c[k] - x).normalize(), (c[(k + 1) % 4] - x).normalize());
            let cross = a.cross(b);
            let theta = cross.length().atan2(a.dot(b));
            e += 0.5 * theta * cross.normalize().dot(Vec3::Y);
        }
        e.abs()
    }

    /// Distance along `d` from `o` to the rectangle, if the ray hits it.
    fn hit(&self, o: Vec3, d: Vec3) -> Option<f32> {
        let t = (self.centre.y - o.y) / d.y;
        let p = o + d * t;
        let q = (p - self.centre).abs();
        (t > 0.0 && q.x <= self.half.x && q.z <= self.half.y).then_some(t)
    }
}

/// Small and bright (power 0.01 m² × 300 = 3) beside large and dim (4 m² × 0.25 = 1): area
/// sampling picks the bright one 0.25% of the time, power sampling 75%.
const LAMPS: [Lamp; 2] = [
    Lamp { centre: Vec3::new(-1.0, 1.0, 0.2), half: Vec2::new(0.05, 0.05), le: 300.0 },
    Lamp { centre: Vec3::new(0.6, 1.5, 0.0), half: Vec2::new(1.0, 1.0), le: 0.25 },
];

const ALBEDO: f32 = 0.75;

fn scene() -> World {
    let mut b = SceneBuilder::new("two lamps");
    let floor = b.material(Material { ior: 1.0, ..Material::diffuse("floor", Vec3::splat(ALBEDO)) });
    b.scene.planes.push(Plane { normal: Vec3::Y, offset: 0.0, material: Some(floor) });
    for (i, lamp) in LAMPS.iter().enumerate() {
        let m =
            b.material(Material { emissive: Vec3::splat(lamp.le), ior: 1.0, ..Material::diffuse("lamp", Vec3::ZERO) });
        let positions = lamp.corners().to_vec();
        let prim = Primitive {
            normals: vec![Vec3::NEG_Y; 4],
            positions,
            indices: vec![[0, 2, 1], [0, 3, 2]],
            ..Default::default()
        };
        let mesh = b.mesh(&format!("lamp {i}"), prim, Some(m));
        b.instance(&format!("lamp {i}"), None, mesh, Vec3::ZERO, Quat::IDENTITY, Vec3::ONE);
    }
    let config = WorldConfig { default_light: false, ..Default::default() };
    World::posed(&b.finish(), ClipSelection::One(0), 0.0, &config).unwrap()
}

fn camera() -> Camera {
    Camera::look_at(Vec3::new(0.0, 0.6, 0.0), Vec3::new(0.0, 0.0, -0.01), 60f32.to_radians())
}

fn settings(spp: u32, seed: u64) -> RenderSettings {
    RenderSettings {
        mode: RenderMode::Path,
        spp,
        seed,
        max_depth: 1,
        environment: Environment::Black,
        jitter: false,
        ..Default::default()
    }
}

/// The floor point seen through the centre of pixel (x, y).
fn floor_point(x: u32, y: u32) -> Vec3 {
    let ndc = Vec2::new((x as f32 + 0.5) / SIZE as f32, (y as f32 + 0.5) / SIZE as f32);
    let ray = camera().rays(1.0).ray(ndc, Vec2::ZERO);
    ray.at(-ray.origin.y / ray.dir.y)
}

/// Exact radiance of the Lambert floor at `x`: albedo / π × Σ Le E_unit.
fn analytic(x: Vec3) -> f32 {
    ALBEDO / PI * LAMPS.iter().map(|l| l.le * l.unit_irradiance(x)).sum::<f32>()
}

fn power_heuristic(a: f32, b: f32) -> f32 {
    a * a / (a * a + b * b)
}

/// One sample of the path tracer's direct-lighting estimator at floor point `x`, written
/// out independently: one light sample (lamp `i` chosen with probability `pick[i]`, a point
/// uniform on it) and one cosine-weighted BSDF sample, MIS-combined by the power heuristic.
/// `pick = area share` is the former area sampling, `pick = power share` the new one.
fn reference_sample(x: Vec3, pick: [f32; 2], rng: &mut Rng) -> f32 {
    let f = ALBEDO / PI;
    let pdf_area = |i: usize| pick[i] / LAMPS[i].area();
    let mut l = 0.0;
    let i = usize::from(rng.next_f32() >= pick[0]);
    let u = rng.next_vec2();
    let lamp = LAMPS[i];
    let y = lamp.centre + Vec3::new((2.0 * u.x - 1.0) * lamp.half.x, 0.0, (2.0 * u.y - 1.0) * lamp.half.y);
    let to = y - x;
    let (d2, wi) = (to.length_squared(), to.normalize());
    let (cos_x, cos_l) = (wi.y, wi.y);
    let light_pdf = pdf_area(i) * d2 / cos_l;
    l += f * lamp.le * cos_x * power_heuristic(light_pdf, cos_x / PI) / light_pdf;
    let wi = cosine_hemisphere(rng.next_vec2());
    let wi = Vec3::new(wi.x, wi.z, wi.y);
    let hit = LAMPS
        .iter()
        .enumerate()
        .filter_map(|(k, lamp)| lamp.hit(x, wi).map(|t| (t, k)))
        .min_by(|a, b| a.0.total_cmp(&b.0));
    if let Some((t, k)) = hit {
        let light_pdf = pdf_area(k) * t * t / wi.y;
        l += ALBEDO * LAMPS[k].le * power_heuristic(wi.y / PI, light_pdf);
    }
    l
}

fn shares(weight: impl Fn(&Lamp) -> f32) -> [f32; 2] {
    let (a, b) = (weight(&LAMPS[0]), weight(&LAMPS[1]));
    [a / (a + b), b / (a + b)]
}

/// Mean and variance of `n` values.
fn moments(v: &[f32]) -> (f64, f64) {
    let n = v.len() as f64;
    let mean = v.iter().map(|&x| f64::from(x)).sum::<f64>() / n;
    let var = v.iter().map(|&x| (f64::from(x) - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, var)
}

#[test]
fn the_polygon_formula_is_right() {
    // A huge rectangle covers the hemisphere: E = π.
    let big = Lamp { centre: Vec3::new(0.0, 1.0, 0.0), half: Vec2::splat(1e3), le: 1.0 };
    let e = big.unit_irradiance(Vec3::ZERO);
    assert!((e - PI).abs() < 1e-3, "{e}");
    // A small one far away: E ≈ A cos² / d².
    let small = Lamp { centre: Vec3::new(0.0, 5.0, 0.0), half: Vec2::splat(0.05), le: 1.0 };
    let want = small.area() / 25.0;
    let e = small.unit_irradiance(Vec3::ZERO);
    assert!((e - want).abs() < 1e-3 * want, "{e} vs {want}");
}

/// Power sampling keeps the image unbiased: each pixel converges to the closed form, and so
/// does the independent area-sampling reference (the old image, in expectation).
#[test]
fn power_sampling_converges_to_the_analytic_irradiance() {
    let p = scene();
    let mut film = Film::new(SIZE, SIZE);
    render(&p, &camera(), &settings(1024, 7), &mut film);
    let area = shares(Lamp::area);
    let mut rng = Rng::for_sample(99, 0, 0);
    let (mut worst, mut mean_ref, mut mean_err) = (0.0f32, 0.0f32, 0.0f32);
    for y in 0..SIZE {
        for x in 0..SIZE {
            let want = analytic(floor_point(x, y));
            let got = film.pixel(x, y);
            assert!((got.x - got.y).abs() < 1e-6 && (got.x - got.z).abs() < 1e-6, "{got}");
            let rel = (got.x - want) / want;
            worst = worst.max(rel.abs());
            mean_err += rel / (SIZE * SIZE) as f32;
            let samples: Vec<f32> = (0..20_000).map(|_| reference_sample(floor_point(x, y), area, &mut rng)).collect();
            mean_ref += ((moments(&samples).0 as f32) - want) / want / (SIZE * SIZE) as f32;
        }
    }
    eprintln!("power sampling: worst pixel {worst}, mean relative error {mean_err}; area reference mean {mean_ref}");
    // Measured: worst pixel 3.4% (relative standard error per pixel at 1024 spp is 1.2%),
    // mean over the pixels -0.035%; the area-sampling reference (20k samples a pixel, far
    // noisier: 9% relative standard error per pixel) is off by -1.2% on average.
    assert!(worst < 0.045 && mean_err.abs() < 0.003, "worst {worst}, mean {mean_err}");
    assert!(mean_ref.abs() < 0.03, "area reference {mean_ref}");
}

/// For the bright-small / dim-large pair the per-sample variance of the rendered pixels is
/// well below that of area sampling, and matches the independent power-sampling estimator.
#[test]
fn power_sampling_has_lower_variance_than_area_sampling() {
    let p = scene();
    let renders = 96;
    let mut values = vec![Vec::with_capacity(renders); (SIZE * SIZE) as usize];
    let mut film = Film::new(SIZE, SIZE);
    for seed in 0..renders as u64 {
        film.clear();
        render(&p, &camera(), &settings(1, 1000 + seed), &mut film);
        for y in 0..SIZE {
            for x in 0..SIZE {
                values[(y * SIZE + x) as usize].push(film.pixel(x, y).x);
            }
        }
    }
    let (area, power) = (shares(Lamp::area), shares(|l| l.area() * l.le));
    let mut rng = Rng::for_sample(5, 0, 0);
    let (mut v_render, mut v_area, mut v_power) = (0.0f64, 0.0f64, 0.0f64);
    for y in 0..SIZE {
        for x in 0..SIZE {
            let xp = floor_point(x, y);
            let want = f64::from(analytic(xp));
            let rel = |v: f64| v / (want * want);
            v_render += rel(moments(&values[(y * SIZE + x) as usize]).1);
            let a: Vec<f32> = (0..20_000).map(|_| reference_sample(xp, area, &mut rng)).collect();
            let b: Vec<f32> = (0..4_000).map(|_| reference_sample(xp, power, &mut rng)).collect();
            v_area += rel(moments(&a).1);
            v_power += rel(moments(&b).1);
        }
    }
    let n = f64::from(SIZE * SIZE);
    let (v_render, v_area, v_power) = (v_render / n, v_area / n, v_power / n);
    eprintln!("relative variance per sample: render {v_render}, power reference {v_power}, area reference {v_area}");
    // Measured (relative variance per sample, averaged over the pixels): render 0.157, power
    // reference 0.156, area reference 178: power sampling is about 1100× less noisy here.
    assert!((v_render / v_power - 1.0).abs() < 0.3, "render {v_render} vs power reference {v_power}");
    assert!(v_render * 10.0 < v_area, "render {v_render} vs area {v_area}");
}
