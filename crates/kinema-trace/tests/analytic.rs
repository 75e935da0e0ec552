//! Scenes whose radiance is known in closed form: a white furnace, a mirror sphere and a
//! glass sphere against known backgrounds.

use glam::{Vec2, Vec3};
use kinema_scene::{Material, Scene, Sphere};
use kinema_trace::{render, Camera, ClipSelection, Environment, Film, RenderMode, RenderSettings, World, WorldConfig};

const SIZE: u32 = 33;

fn one_sphere(material: Material) -> World {
    sphere_at(material, Vec3::ZERO)
}

fn sphere_at(material: Material, center: Vec3) -> World {
    let scene = Scene {
        name: "one sphere".into(),
        materials: vec![material],
        spheres: vec![Sphere { center, radius: 1.0, material: Some(0) }],
        ..Default::default()
    };
    let config = WorldConfig { default_light: false, ..Default::default() };
    World::posed(&scene, ClipSelection::One(0), 0.0, &config).unwrap()
}

fn camera() -> Camera {
    Camera::look_at(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, 40f32.to_radians())
}

fn settings(mode: RenderMode, env: Environment, spp: u32) -> RenderSettings {
    RenderSettings { mode, spp, environment: env, jitter: false, max_depth: 12, ambient: 1.0, ..Default::default() }
}

/// The analytic camera ray through the centre of pixel (x, y) and its sphere hit, if any.
fn sphere_hit(x: u32, y: u32) -> Option<(Vec3, Vec3)> {
    let ndc = Vec2::new((x as f32 + 0.5) / SIZE as f32, (y as f32 + 0.5) / SIZE as f32);
    let ray = camera().rays(1.0).ray(ndc, Vec2::ZERO);
    let b = ray.origin.dot(ray.dir);
    let disc = b * b - (ray.origin.length_squared() - 1.0);
    // Keep away from the silhouette, where a pixel's footprint straddles the edge.
    if disc < 0.05 {
        return None;
    }
    let t = -b - disc.sqrt();
    Some((ray.dir, ray.at(t).normalize()))
}

#[test]
fn white_furnace_returns_the_albedo() {
    let albedo = 0.8;
    let mat = Material { ior: 1.0, ..Material::diffuse("white", Vec3::splat(albedo)) };
    for mode in [RenderMode::Path, RenderMode::Whitted] {
        let p = one_sphere(mat.clone());
        let mut film = Film::new(SIZE, SIZE);
        render(&p, &camera(), &settings(mode, Environment::Uniform(Vec3::ONE), 8), &mut film);
        let mut checked = 0;
        for y in 0..SIZE {
            for x in 0..SIZE {
                if sphere_hit(x, y).is_some() {
                    let c = film.pixel(x, y);
                    assert!((c - Vec3::splat(albedo)).abs().max_element() < 0.01 * albedo, "{mode} {x},{y}: {c}");
                    checked += 1;
                }
            }
        }
        assert!(checked > 200, "{checked}");
    }
}

#[test]
fn mirror_sphere_reflects_the_background() {
    let p = one_sphere(Material::mirror("mirror", Vec3::ONE));
    let env = Environment::Axes;
    for mode in [RenderMode::Whitted, RenderMode::Path] {
        let mut film = Film::new(SIZE, SIZE);
        render(&p, &camera(), &settings(mode, env, 1), &mut film);
        for y in 0..SIZE {
            for x in 0..SIZE {
                let want = match sphere_hit(x, y) {
                    Some((d, n)) => env.radiance(d - 2.0 * d.dot(n) * n),
                    None => continue,
                };
                let c = film.pixel(x, y);
                assert!((c - want).abs().max_element() < 2e-3, "{mode} {x},{y}: {c} vs {want}");
            }
        }
    }
}

#[test]
fn glass_sphere_centre_matches_the_fresnel_series() {
    let p = one_sphere(Material::glass("glass", 1.5, Vec3::ONE, f32::INFINITY));
    let env = Environment::Axes;
    let mut film = Film::new(SIZE, SIZE);
    render(&p, &camera(), &settings(RenderMode::Whitted, env, 1), &mut film);
    let (front, back) = (env.radiance(Vec3::Z), env.radiance(Vec3::NEG_Z));
    let r = 0.04f32;
    let t = 1.0 - r;
    // Reflected once, plus everything that leaves after 2k internal reflections (forward)
    // or 2k+1 (back towards the camera).
    let want = r * front + t * t / (1.0 - r * r) * (back + r * front);
    let c = film.pixel(SIZE / 2, SIZE / 2);
    assert!((c - want).abs().max_element() < 4e-3, "{c} vs {want}");
}

#[test]
fn glass_conserves_energy_and_absorbs_by_beer() {
    let clear = one_sphere(Material::glass("glass", 1.5, Vec3::ONE, f32::INFINITY));
    let env = Environment::Uniform(Vec3::ONE);
    let mut film = Film::new(SIZE, SIZE);
    render(&clear, &camera(), &settings(RenderMode::Whitted, env, 1), &mut film);
    for y in 0..SIZE {
        for x in 0..SIZE {
            if sphere_hit(x, y).is_some() {
                let c = film.pixel(x, y);
                assert!(c.min_element() > 0.97 && c.max_element() < 1.0 + 1e-4, "{x},{y}: {c}");
            }
        }
    }
    // Absorbing to 0.5 per metre: the centre ray crosses 2 m inside.
    let tinted = one_sphere(Material::glass("tinted", 1.5, Vec3::new(0.5, 1.0, 1.0), 1.0));
    let mut film = Film::new(SIZE, SIZE);
    render(&tinted, &camera(), &settings(RenderMode::Whitted, env, 1), &mut film);
    let c = film.pixel(SIZE / 2, SIZE / 2);
    let (r, t) = (0.04f32, 0.96f32);
    let want_red = r + t * t * 0.25 / (1.0 - r * r * 0.0625);
    assert!((c.x - want_red).abs() < 0.01 && c.y > 0.99, "{c} vs red {want_red}");
}

#[test]
fn far_from_the_origin_secondary_rays_do_not_self_intersect() {
    // At 10 km every float step is ~1 mm; a fixed epsilon would hit the sphere again.
    let far = Vec3::new(1.0e4, -2.0e3, 5.0e3);
    let p = sphere_at(Material::mirror("mirror", Vec3::ONE), far);
    let env = Environment::Axes;
    let cam = Camera::look_at(far + Vec3::new(0.0, 0.0, 4.0), far, 40f32.to_radians());
    let mut film = Film::new(SIZE, SIZE);
    render(&p, &cam, &settings(RenderMode::Whitted, env, 1), &mut film);
    for y in 0..SIZE {
        for x in 0..SIZE {
            let Some((d, n)) = sphere_hit(x, y) else { continue };
            let want = env.radiance(d - 2.0 * d.dot(n) * n);
            let c = film.pixel(x, y);
            assert!((c - want).abs().max_element() < 0.02, "{x},{y}: {c} vs {want}");
        }
    }
}
