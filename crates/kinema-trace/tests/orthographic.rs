//! Orthographic glTF cameras: parallel rays over a `2 * ymag` high window, so a sphere's
//! image has the same size from any distance, pixel for pixel as the analytic disc.

use glam::Vec3;
use kinema_scene::import::{import_slice, ImportOptions};
use kinema_scene::model::Projection;
use kinema_scene::procedural::SceneBuilder;
use kinema_scene::{Material, Sphere};
use kinema_trace::{
    render, Camera, CameraProjection, ClipSelection, Environment, Film, RenderMode, RenderSettings, World, WorldConfig,
};

const SIZE: u32 = 48;
const YMAG: f32 = 1.5;

/// A unit sphere at the origin seen by an orthographic camera at `(0, 0, distance)`, the
/// scene written to GLB and imported again (so the camera goes through the glTF path).
fn pipeline(distance: f32) -> (World, Camera) {
    let mut b = SceneBuilder::new("ortho");
    let m = b.material(Material::diffuse("white", Vec3::ONE));
    b.scene.spheres.push(Sphere { center: Vec3::ZERO, radius: 1.0, material: Some(m) });
    b.camera("ortho", 0.5, Vec3::new(0.0, 0.0, distance), Vec3::ZERO);
    let mut scene = b.finish();
    scene.cameras[0].projection = Projection::Orthographic { xmag: YMAG, ymag: YMAG, znear: 0.01, zfar: 100.0 };
    let glb = kinema_scene::export::write_glb(&scene);
    let scene = import_slice(&glb, "ortho.glb", None, &ImportOptions::default()).unwrap();
    let config = WorldConfig { default_light: false, ..Default::default() };
    let cam = Camera::from_scene(&scene, 0, &scene.rest_world_matrices()).unwrap();
    (World::posed(&scene, ClipSelection::One(0), 0.0, &config).unwrap(), cam)
}

/// Which pixels see the sphere.
fn coverage(distance: f32) -> Vec<bool> {
    let (p, cam) = pipeline(distance);
    assert_eq!(cam.projection, CameraProjection::Orthographic { half_height: YMAG });
    let settings = RenderSettings {
        mode: RenderMode::Normals,
        jitter: false,
        environment: Environment::Black,
        ..Default::default()
    };
    let mut film = Film::new(SIZE, SIZE);
    render(&p, &cam, &settings, &mut film);
    (0..SIZE * SIZE).map(|i| film.pixel(i % SIZE, i / SIZE) != Vec3::ZERO).collect()
}

#[test]
fn orthographic_sphere_is_the_analytic_disc_at_any_distance() {
    let near = coverage(3.0);
    let far = coverage(40.0);
    let mut inside = 0;
    for y in 0..SIZE {
        for x in 0..SIZE {
            let sx = (2.0 * (x as f32 + 0.5) / SIZE as f32 - 1.0) * YMAG;
            let sy = (1.0 - 2.0 * (y as f32 + 0.5) / SIZE as f32) * YMAG;
            let r = (sx * sx + sy * sy).sqrt();
            let i = (y * SIZE + x) as usize;
            if (r - 1.0).abs() > 1e-3 {
                assert_eq!(near[i], r < 1.0, "pixel ({x}, {y}) at distance 3");
                assert_eq!(far[i], r < 1.0, "pixel ({x}, {y}) at distance 40");
            }
            inside += usize::from(r < 1.0);
        }
    }
    // Perspective would show the sphere ~13x smaller (by area) from 40 m than from 3 m.
    assert!(inside > 500, "the disc covers {inside} pixels");
}
