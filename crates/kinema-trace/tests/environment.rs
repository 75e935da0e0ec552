//! Image-based lighting: a constant map is a white furnace (a diffuse sphere of albedo a
//! shows a * L, as under the uniform environment), and the importance-sampled path tracer
//! converges to the uniformly sampled one (and to BSDF sampling alone), with less noise.

use glam::{Vec2, Vec3};
use kinema_scene::environment::EquirectImage;
use kinema_scene::procedural::SceneBuilder;
use kinema_scene::{Material, Sphere};
use kinema_trace::envmap::EnvMap;
use kinema_trace::{
    render, Camera, ClipSelection, EnvSampling, Environment, Film, RenderMode, RenderSettings, World, WorldConfig,
};
use std::sync::Arc;

const SIZE: u32 = 24;

fn sphere_world(map: EnvMap) -> World {
    let mut b = SceneBuilder::new("furnace");
    let m = b.material(Material::diffuse("grey", Vec3::splat(0.5)));
    b.scene.spheres.push(Sphere { center: Vec3::ZERO, radius: 1.0, material: Some(m) });
    let config = WorldConfig { default_light: false, ..Default::default() };
    let mut world = World::posed(&b.finish(), ClipSelection::One(0), 0.0, &config).unwrap();
    world.set_environment_map(Some(Arc::new(map)));
    world
}

fn map(w: u32, h: u32, f: impl Fn(u32, u32) -> [f32; 3]) -> EnvMap {
    let texels = (0..h).flat_map(|y| (0..w).map(move |x| (x, y))).map(|(x, y)| f(x, y)).collect();
    EnvMap::new(&EquirectImage { width: w, height: h, texels, replaced: 0 })
}

fn image(world: &World, env: Environment, mode: RenderMode, spp: u32, sampling: EnvSampling) -> Vec<Vec3> {
    let settings = RenderSettings {
        mode,
        spp,
        max_depth: 4,
        environment: env,
        env_sampling: sampling,
        jitter: false,
        seed: 7,
        ..Default::default()
    };
    let mut film = Film::new(SIZE, SIZE);
    render(world, &Camera::look_at(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, 0.6), &settings, &mut film);
    (0..SIZE * SIZE).map(|i| film.pixel(i % SIZE, i / SIZE)).collect()
}

/// The pixels whose centre ray hits the unit sphere (the camera at z = 4, vfov 0.6).
fn on_sphere() -> Vec<usize> {
    let rays = Camera::look_at(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, 0.6).rays(1.0);
    (0..(SIZE * SIZE) as usize)
        .filter(|&i| {
            let ndc = (Vec2::new((i as u32 % SIZE) as f32, (i as u32 / SIZE) as f32) + 0.5) / SIZE as f32;
            let r = rays.ray(ndc, Vec2::ZERO);
            let b = r.origin.dot(r.dir);
            b * b - (r.origin.length_squared() - 1.0) > 0.05
        })
        .collect()
}

#[test]
fn a_constant_map_is_a_white_furnace() {
    let world = sphere_world(map(32, 16, |_, _| [1.0, 1.0, 1.0]));
    let env = Environment::Map { rotation: 0.7, intensity: 2.0 };
    let px = on_sphere();
    assert!(px.len() > 100);
    for sampling in [EnvSampling::Importance, EnvSampling::Uniform, EnvSampling::Bsdf] {
        let img = image(&world, env, RenderMode::Path, 64, sampling);
        let mean = px.iter().map(|&i| img[i]).sum::<Vec3>() / px.len() as f32;
        // Albedo 0.5 under radiance 2: every reflected ray escapes a convex sphere.
        assert!((mean - Vec3::ONE).abs().max_element() < 0.02, "{sampling:?}: {mean}");
    }
    let uniform = image(&world, Environment::Uniform(Vec3::splat(2.0)), RenderMode::Whitted, 1, EnvSampling::default());
    let mapped = image(&world, env, RenderMode::Whitted, 1, EnvSampling::default());
    for (a, b) in uniform.iter().zip(&mapped) {
        assert!((*a - *b).abs().max_element() < 0.02, "Whitted ambient: uniform {a} vs constant map {b}");
    }
}

#[test]
fn importance_sampling_converges_to_uniform_sampling_with_less_noise() {
    // A dim blue sky with a small bright sun up and to the right.
    let world = sphere_world(map(64, 32, |x, y| {
        if (40..42).contains(&x) && (8..10).contains(&y) {
            [400.0, 380.0, 350.0]
        } else {
            [0.2, 0.3, 0.6]
        }
    }));
    let env = Environment::Map { rotation: 0.0, intensity: 1.0 };
    // The reference: directions uniform over the sphere (MIS with the BSDF), many samples.
    let reference = image(&world, env, RenderMode::Path, 4096, EnvSampling::Uniform);
    let px = on_sphere();
    let mean = |img: &[Vec3]| px.iter().map(|&i| img[i]).sum::<Vec3>() / px.len() as f32;
    let rmse = |img: &[Vec3]| {
        (px.iter().map(|&i| (img[i] - reference[i]).length_squared()).sum::<f32>() / px.len() as f32).sqrt()
    };
    let sampled = image(&world, env, RenderMode::Path, 256, EnvSampling::Importance);
    let (m_ref, m_is) = (mean(&reference), mean(&sampled));
    assert!(((m_is - m_ref) / m_ref).abs().max_element() < 0.04, "importance sampled {m_is} vs uniform {m_ref}");
    let bsdf = mean(&image(&world, env, RenderMode::Path, 2048, EnvSampling::Bsdf));
    assert!(((bsdf - m_ref) / m_ref).abs().max_element() < 0.04, "BSDF sampling alone {bsdf} vs uniform {m_ref}");
    let uniform = image(&world, env, RenderMode::Path, 256, EnvSampling::Uniform);
    let plain = image(&world, env, RenderMode::Path, 256, EnvSampling::Bsdf);
    let (e_is, e_uniform, e_bsdf) = (rmse(&sampled), rmse(&uniform), rmse(&plain));
    eprintln!("rmse at 256 spp: importance {e_is}, uniform {e_uniform}, BSDF alone {e_bsdf}");
    // The reference's own noise is in every figure, so the ratios understate the gain.
    assert!(e_is * 1.4 < e_uniform, "importance vs uniform sampling: rmse {e_is} vs {e_uniform}");
    assert!(e_is * 2.0 < e_bsdf, "importance vs BSDF sampling alone: rmse {e_is} vs {e_bsdf}");
}
