//! Rough dielectric transmission (GGX BTDF, Walter et al. 2007): the BSDF's sampling agrees
//! with its evaluation, it conserves energy, a rough glass sphere passes the white furnace
//! (with the environment and with emissive walls, light-sampled through the glass), and it
//! approaches smooth glass as roughness goes to zero.

use glam::{Quat, Vec2, Vec3};
use kinema_scene::procedural::SceneBuilder;
use kinema_scene::{Material, Primitive, Scene, Sphere};
use kinema_trace::bsdf::Bsdf;
use kinema_trace::material::Shading;
use kinema_trace::sampling::Rng;
use kinema_trace::{render, Camera, ClipSelection, Environment, Film, RenderMode, RenderSettings, World, WorldConfig};
use std::f32::consts::PI;

const SIZE: u32 = 33;

fn rough_glass(roughness: f32) -> Material {
    Material { roughness, ..Material::glass("rough glass", 1.5, Vec3::ONE, f32::INFINITY) }
}

fn pipeline(scene: Scene) -> World {
    let config = WorldConfig { default_light: false, ..Default::default() };
    World::posed(&scene, ClipSelection::One(0), 0.0, &config).unwrap()
}

fn one_sphere(material: Material) -> World {
    pipeline(Scene {
        name: "one sphere".into(),
        materials: vec![material],
        spheres: vec![Sphere { center: Vec3::ZERO, radius: 1.0, material: Some(0) }],
        ..Default::default()
    })
}

fn camera() -> Camera {
    Camera::look_at(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, 40f32.to_radians())
}

fn path(env: Environment, spp: u32, seed: u64) -> RenderSettings {
    RenderSettings {
        mode: RenderMode::Path,
        spp,
        seed,
        environment: env,
        jitter: false,
        max_depth: 48,
        ..Default::default()
    }
}

/// True when pixel (x, y)'s centre ray hits the unit sphere away from its silhouette.
fn on_sphere(x: u32, y: u32) -> bool {
    let ndc = Vec2::new((x as f32 + 0.5) / SIZE as f32, (y as f32 + 0.5) / SIZE as f32);
    let ray = camera().rays(1.0).ray(ndc, Vec2::ZERO);
    let b = ray.origin.dot(ray.dir);
    b * b - (ray.origin.length_squared() - 1.0) > 0.05
}

fn sphere_pixels() -> Vec<(u32, u32)> {
    (0..SIZE).flat_map(|y| (0..SIZE).map(move |x| (x, y))).filter(|&(x, y)| on_sphere(x, y)).collect()
}

fn shading(roughness: f32) -> Shading {
    Shading {
        base: Vec3::ONE,
        metallic: 0.0,
        roughness,
        emission: Vec3::ZERO,
        transmission: 1.0,
        ior: 1.5,
        thin: false,
        sigma_a: Vec3::ZERO,
    }
}

fn dir(theta_deg: f32) -> Vec3 {
    let t = theta_deg.to_radians();
    Vec3::new(t.sin(), 0.0, t.cos())
}

/// Deterministic quadrature over the sphere of `wi` (midpoint rule in θ and φ):
/// `(∫ f cos above, ∫ f cos below, ∫ pdf)` for the BSDF with normal +z.
fn quadrature(bsdf: &Bsdf, wo: Vec3) -> (f32, f32, f32) {
    let (nt, np) = (900, 720);
    let (dt, dp) = (PI / nt as f32, 2.0 * PI / np as f32);
    let (mut up, mut down, mut pdf) = (0.0f64, 0.0f64, 0.0f64);
    for i in 0..nt {
        let theta = (i as f32 + 0.5) * dt;
        let dw = f64::from(theta.sin() * dt * dp);
        for j in 0..np {
            let phi = (j as f32 + 0.5) * dp;
            let wi = Vec3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos());
            let (f, p) = bsdf.eval(wo, wi);
            if wi.z > 0.0 {
                up += f64::from(f.x) * dw;
            } else {
                down += f64::from(f.x) * dw;
            }
            pdf += f64::from(p) * dw;
        }
    }
    (up as f32, down as f32, pdf as f32)
}

/// Sampling statistics: `(E[weight·1{reflected}], E[weight·1{transmitted}], P(sample))`,
/// checking on the way that every sample's pdf and weight agree with `eval`.
fn sampled(bsdf: &Bsdf, wo: Vec3, n: u32, seed: u64) -> (f32, f32, f32) {
    let mut rng = Rng::for_sample(seed, 0, 0);
    let (mut refl, mut trans, mut got) = (0.0f64, 0.0f64, 0u32);
    for _ in 0..n {
        let Some(s) = bsdf.sample(wo, &mut rng) else { continue };
        let (f, pdf) = bsdf.eval(wo, s.wi);
        assert!(s.pdf > 0.0 && (s.pdf - pdf).abs() <= 1e-4 * pdf, "pdf {} vs eval {pdf}", s.pdf);
        let want = f / pdf;
        assert!((s.weight - want).abs().max_element() <= 1e-4 * want.max_element().max(1e-3), "{s:?} vs {want}");
        assert_eq!(s.transmitted, s.wi.z < 0.0);
        got += 1;
        if s.transmitted {
            trans += f64::from(s.weight.x);
        } else {
            refl += f64::from(s.weight.x);
        }
    }
    let n = f64::from(n);
    ((refl / n) as f32, (trans / n) as f32, (f64::from(got) / n) as f32)
}

/// (b) + (c): for reflection and transmission, from outside and inside, `sample`'s pdf and
/// weight equal `eval`'s; the sampled estimates of ∫ f cos (split by side) and of the chance
/// of a sample match a deterministic quadrature of `eval` (so the pdf is the true density of
/// the samples, Jacobian of the refracted half vector included); and ∫ f cos <= 1.
#[test]
fn sampling_matches_eval_and_conserves_energy() {
    for roughness in [0.3, 0.6] {
        for outside in [true, false] {
            // From inside, 50° and 70° are past the critical angle (41.8°): mostly TIR.
            for theta in [0.0, 30.0, 50.0, 70.0, 85.0] {
                let wo = dir(theta);
                let bsdf = Bsdf::new(&shading(roughness), Vec3::Z, wo, outside);
                let (q_up, q_down, q_pdf) = quadrature(&bsdf, wo);
                let (s_up, s_down, s_got) = sampled(&bsdf, wo, 200_000, (theta as u64) << 1 | u64::from(outside));
                let ctx = format!("roughness {roughness} outside {outside} θ {theta}");
                eprintln!("{ctx}: quadrature {q_up} {q_down} {q_pdf}; sampled {s_up} {s_down} {s_got}");
                // 200k samples: weights are at most 1, so the standard error is below 0.0023.
                assert!((q_up - s_up).abs() < 0.008, "{ctx}: reflection {q_up} vs sampled {s_up}");
                assert!((q_down - s_down).abs() < 0.008, "{ctx}: transmission {q_down} vs sampled {s_down}");
                assert!((q_pdf - s_got).abs() < 0.008, "{ctx}: ∫pdf {q_pdf} vs P(sample) {s_got}");
                assert!(q_up + q_down <= 1.0 + 3e-3, "{ctx}: albedo {}", q_up + q_down);
                if outside || theta < 40.0 {
                    assert!(s_down > 0.3, "{ctx}: transmission {s_down}");
                }
                assert!(s_up > 0.0, "{ctx}");
            }
        }
    }
}

/// (a) White furnace: a clear, rough glass sphere under a uniform white environment. Every
/// sphere pixel must come out at 1 up to GGX single scattering's loss plus noise, and never
/// above 1 by more than noise. The loss is real for a single-scattering microfacet model
/// (light that would need a second bounce on the microsurface is dropped) and it is large
/// from inside: leaving glass (eta 1/1.5) at normal incidence, the microfacets tilted past the
/// critical angle (P(θ_h > 41.8°) = α²/(α² + 0.8), 14% at roughness 0.6) reflect totally,
/// mostly below the macro surface, so one exit keeps only 0.86 there, and a path bounces
/// inside several times near the silhouette. Measured at 256 spp (seed 1):
/// - roughness 0.3: mean 0.954, worst pixel 0.808 (silhouette), max 1.0036;
/// - roughness 0.6: mean 0.673, worst pixel 0.419, max 0.860;
/// - (for reference, same setup: roughness 0.05 mean 0.9996, worst 0.982; 0.1: 0.997,
///   0.951; 0.2: 0.986, 0.859; smooth glass 1.0000, 0.993);
/// - thin-walled (transmission straight through, only the reflection lobe loses): roughness
///   0.3 mean 0.991, worst 0.928; roughness 0.6 mean 0.945, worst 0.868.
///
/// Tolerances sit just above the measurements.
#[test]
fn rough_glass_sphere_passes_the_white_furnace() {
    let cases = [
        (0.3f32, false, 0.20f32, 0.05f32),
        (0.6, false, 0.59, 0.335),
        (0.3, true, 0.08, 0.012),
        (0.6, true, 0.14, 0.06),
    ];
    for (roughness, thin, max_loss, mean_loss) in cases {
        let thickness = if thin { 0.0 } else { 1.0 };
        let p = one_sphere(Material { thickness, ..rough_glass(roughness) });
        let mut film = Film::new(SIZE, SIZE);
        render(&p, &camera(), &path(Environment::Uniform(Vec3::ONE), 256, 1), &mut film);
        let px = sphere_pixels();
        let mut mean = 0.0;
        let (lo, hi) = px.iter().fold((f32::MAX, f32::MIN), |(lo, hi), &(x, y)| {
            let c = film.pixel(x, y);
            (lo.min(c.min_element()), hi.max(c.max_element()))
        });
        let m = px.iter().map(|&(x, y)| film.pixel(x, y).x).sum::<f32>() / px.len() as f32;
        eprintln!("furnace roughness {roughness} thin {thin}: min {lo}, max {hi}, mean {m}");
        for &(x, y) in &px {
            let c = film.pixel(x, y);
            assert!(c.max_element() < 1.0 + 5e-3 && c.min_element() > 1.0 - max_loss, "{roughness} {x},{y}: {c}");
            mean += c.x / px.len() as f32;
        }
        assert!(mean > 1.0 - mean_loss && px.len() > 200, "{roughness}: mean {mean}");
    }
}

/// The furnace again, with the uniform light coming from emissive walls (Le = 1, black)
/// around the sphere instead of the environment: next-event estimation of the emissive
/// triangles, through rough transmission, MIS-weighted against BSDF sampling, must give the
/// same image as the environment (which is only found by BSDF sampling).
#[test]
fn rough_glass_in_an_emissive_box_matches_the_furnace() {
    let roughness = 0.3;
    let mut b = SceneBuilder::new("lit box");
    let glass = b.material(rough_glass(roughness));
    let wall = b.material(Material { emissive: Vec3::ONE, ior: 1.0, ..Material::diffuse("wall", Vec3::ZERO) });
    let m = b.mesh("box", inward_box(6.0), Some(wall));
    b.instance("box", None, m, Vec3::ZERO, Quat::IDENTITY, Vec3::ONE);
    b.scene.spheres.push(Sphere { center: Vec3::ZERO, radius: 1.0, material: Some(glass) });
    let boxed = pipeline(b.finish());
    let furnace = one_sphere(rough_glass(roughness));
    let mut a = Film::new(SIZE, SIZE);
    let mut c = Film::new(SIZE, SIZE);
    render(&boxed, &camera(), &path(Environment::Black, 256, 2), &mut a);
    render(&furnace, &camera(), &path(Environment::Uniform(Vec3::ONE), 256, 3), &mut c);
    let px = sphere_pixels();
    let (mut diff, mut worst) = (0.0f32, 0.0f32);
    for &(x, y) in &px {
        let d = (a.pixel(x, y) - c.pixel(x, y)).x;
        diff += d / px.len() as f32;
        worst = worst.max(d.abs());
    }
    eprintln!("emissive box vs furnace: mean {diff}, worst {worst}");
    // Measured at 256 spp: mean difference -0.0010, worst pixel 0.087 (silhouette noise: at
    // 128 spp it is 0.125, at 1024 spp 0.051, shrinking as noise does).
    assert!(diff.abs() < 3e-3 && worst < 0.1, "mean {diff}, worst {worst}");
}

fn inward_box(h: f32) -> Primitive {
    let c = |x: f32, y: f32, z: f32| Vec3::new(x, y, z) * h;
    let faces = [
        [c(-1., -1., -1.), c(1., -1., -1.), c(1., -1., 1.), c(-1., -1., 1.)],
        [c(-1., 1., -1.), c(-1., 1., 1.), c(1., 1., 1.), c(1., 1., -1.)],
        [c(-1., -1., -1.), c(-1., -1., 1.), c(-1., 1., 1.), c(-1., 1., -1.)],
        [c(1., -1., -1.), c(1., 1., -1.), c(1., 1., 1.), c(1., -1., 1.)],
        [c(-1., -1., -1.), c(-1., 1., -1.), c(1., 1., -1.), c(1., -1., -1.)],
        [c(-1., -1., 1.), c(1., -1., 1.), c(1., 1., 1.), c(-1., 1., 1.)],
    ];
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    for f in faces {
        let base = positions.len() as u32;
        positions.extend_from_slice(&f);
        indices.push([base, base + 1, base + 2]);
        indices.push([base, base + 2, base + 3]);
    }
    Primitive { positions, indices, ..Default::default() }
}

/// Mean absolute difference over the sphere pixels of two renders against `Axes`.
fn sphere_difference(a: &Film, b: &Film) -> f32 {
    let px = sphere_pixels();
    px.iter().map(|&(x, y)| (a.pixel(x, y) - b.pixel(x, y)).abs().max_element()).sum::<f32>() / px.len() as f32
}

/// (d) As roughness goes to zero the rough lobe approaches the smooth (delta) one: through
/// a rough-0.05 sphere the `Axes` background looks as through smooth glass, as close as a
/// second smooth render with another seed (the noise floor), and closer than through rougher
/// glass. Measured mean differences at 512 spp: noise floor 0.0136, rough 0.05 0.0136,
/// 0.2 0.0232, 0.4 0.0853.
#[test]
fn low_roughness_approaches_smooth_glass() {
    let env = Environment::Axes;
    let render_with = |roughness: f32, seed: u64| {
        let mut film = Film::new(SIZE, SIZE);
        render(&one_sphere(rough_glass(roughness)), &camera(), &path(env, 512, seed), &mut film);
        film
    };
    let smooth = render_with(0.0, 4);
    let floor = sphere_difference(&render_with(0.0, 5), &smooth);
    let d: Vec<f32> = [0.05, 0.2, 0.4].iter().map(|&r| sphere_difference(&render_with(r, 5), &smooth)).collect();
    eprintln!("difference to smooth: noise floor {floor}, 0.05 {}, 0.2 {}, 0.4 {}", d[0], d[1], d[2]);
    assert!(d[0] < 1.15 * floor, "0.05: {} vs noise floor {floor}", d[0]);
    assert!(d[0] < d[1] && d[1] < d[2], "{d:?}");
}
