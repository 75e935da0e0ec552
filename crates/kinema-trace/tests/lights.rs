//! Light transport truths: an emissive ceiling over a diffuse floor (next-event estimation of
//! emissive triangles with MIS), and punctual lights against the inverse-square law.

use glam::{Quat, Vec3};
use kinema_scene::procedural::SceneBuilder;
use kinema_scene::{LightKind, Material, Plane, Primitive};
use kinema_trace::{render, Camera, ClipSelection, Environment, Film, RenderMode, RenderSettings, World, WorldConfig};

fn quad(half: f32, y: f32) -> Primitive {
    let positions = vec![
        Vec3::new(-half, y, -half),
        Vec3::new(half, y, -half),
        Vec3::new(half, y, half),
        Vec3::new(-half, y, half),
    ];
    Primitive { normals: vec![Vec3::NEG_Y; 4], positions, indices: vec![[0, 1, 2], [0, 2, 3]], ..Default::default() }
}

fn pipeline(b: SceneBuilder) -> World {
    let config = WorldConfig { default_light: false, ..Default::default() };
    World::posed(&b.finish(), ClipSelection::One(0), 0.0, &config).unwrap()
}

fn floor_camera() -> Camera {
    Camera::look_at(Vec3::new(0.0, 0.5, 0.0), Vec3::new(0.0, 0.0, -0.01), 30f32.to_radians())
}

#[test]
fn emissive_ceiling_lights_a_diffuse_floor() {
    let mut b = SceneBuilder::new("ceiling");
    let floor = b.material(Material { ior: 1.0, ..Material::diffuse("floor", Vec3::splat(0.5)) });
    let lamp = b.material(Material { emissive: Vec3::splat(2.0), ..Material::diffuse("lamp", Vec3::ZERO) });
    b.scene.planes.push(Plane { normal: Vec3::Y, offset: 0.0, material: Some(floor) });
    let m = b.mesh("ceiling", quad(2000.0, 1.0), Some(lamp));
    b.instance("ceiling", None, m, Vec3::ZERO, Quat::IDENTITY, Vec3::ONE);
    let p = pipeline(b);
    let settings = RenderSettings {
        mode: RenderMode::Path,
        spp: 64,
        max_depth: 1,
        environment: Environment::Black,
        ..Default::default()
    };
    let mut film = Film::new(8, 8);
    render(&p, &floor_camera(), &settings, &mut film);
    // The ceiling covers almost all the hemisphere: L = albedo * Le.
    let mut mean = Vec3::ZERO;
    for y in 0..8 {
        for x in 0..8 {
            mean += film.pixel(x, y) / 64.0;
        }
    }
    assert!((mean.x - 1.0).abs() < 0.03, "{mean}");
}

#[test]
fn point_light_follows_the_inverse_square_law() {
    for (mode, spp) in [(RenderMode::Whitted, 1), (RenderMode::Path, 4)] {
        let mut b = SceneBuilder::new("lamp");
        let floor = b.material(Material { ior: 1.0, ..Material::diffuse("floor", Vec3::ONE) });
        b.scene.planes.push(Plane { normal: Vec3::Y, offset: 0.0, material: Some(floor) });
        b.light("bulb", LightKind::Point, Vec3::ONE, 4.0, Vec3::new(0.0, 2.0, 0.0), Vec3::ZERO);
        let p = pipeline(b);
        let settings = RenderSettings {
            mode,
            spp,
            max_depth: 1,
            environment: Environment::Black,
            jitter: false,
            ..Default::default()
        };
        let mut film = Film::new(9, 9);
        render(&p, &floor_camera(), &settings, &mut film);
        // Directly below: E = 4 / 2² = 1 lux; L = E / pi for albedo 1.
        let c = film.pixel(4, 4);
        assert!((c.x - 1.0 / std::f32::consts::PI).abs() < 0.01, "{mode}: {c}");
    }
}

#[test]
fn spot_light_is_dark_outside_its_cone() {
    let mut b = SceneBuilder::new("spot");
    let floor = b.material(Material::diffuse("floor", Vec3::ONE));
    b.scene.planes.push(Plane { normal: Vec3::Y, offset: 0.0, material: Some(floor) });
    let spot = LightKind::Spot { inner_cone: 0.1, outer_cone: 0.2 };
    b.light("spot", spot, Vec3::ONE, 10.0, Vec3::new(0.0, 2.0, 0.0), Vec3::ZERO);
    let p = pipeline(b);
    let settings =
        RenderSettings { environment: Environment::Black, ambient: 0.0, jitter: false, ..Default::default() };
    let cam = Camera::look_at(Vec3::new(0.0, 3.0, 0.01), Vec3::ZERO, 90f32.to_radians());
    let mut film = Film::new(21, 21);
    render(&p, &cam, &settings, &mut film);
    assert!(film.pixel(10, 10).x > 0.5, "lit under the spot");
    assert_eq!(film.pixel(1, 10), Vec3::ZERO, "dark outside the cone");
}
