//! Numerical extremes at the renderer level: far-off coordinates, tiny and huge instance
//! scales, axis-parallel and grazing camera rays, a camera inside a mesh, infinite `tmax`.
//! Every image is tiny (16x16) and must be finite; where geometry is in view, the camera's
//! rays must hit it about as often as they do for the same scene at the origin and unit scale
//! (hit counts are invariant under translating or scaling scene and camera together).

mod frames;
use frames::Frames;

use glam::{Quat, Vec2, Vec3};
use kinema_anim::ClipSelection;
use kinema_scene::procedural::{box_mesh, icosphere, SceneBuilder};
use kinema_scene::{LightKind, Material, Plane, Scene};
use kinema_trace::{Camera, Film, Ray, RenderMode, RenderSettings, UpdatePolicy, WorldConfig};

/// Image edge in pixels.
const SIZE: u32 = 16;

/// A box of half-size `half` centred at `center`, over a floor plane, with a point light.
fn box_at(center: Vec3, half: f32) -> Scene {
    let mut b = SceneBuilder::new("far box");
    let m = b.material(Material::diffuse("grey", Vec3::splat(0.7)));
    let mesh = b.mesh("box", box_mesh(Vec3::splat(half)), Some(m));
    b.instance("box", None, mesh, center, Quat::IDENTITY, Vec3::ONE);
    b.light("sun", LightKind::Directional, Vec3::ONE, 3.0, center + Vec3::new(1.0, 3.0, 2.0) * half, center);
    b.scene.planes.push(Plane { normal: Vec3::Y, offset: center.y - half, material: Some(m) });
    b.finish()
}

/// Frames over `scene`, posed at t = 0.
fn pipeline(scene: Scene) -> Frames {
    let mut p = Frames::new(scene, ClipSelection::All, &WorldConfig::default()).expect("pipeline");
    p.update(0.0, &UpdatePolicy::Refit);
    p
}

/// How many of the camera's 16x16 pixel-centre rays hit an instance (planes ignored when
/// `instances_only`), with `tmax` left at infinity.
fn hits(p: &Frames, camera: &Camera, instances_only: bool) -> usize {
    let rays = camera.rays(1.0);
    let mut n = 0;
    for y in 0..SIZE {
        for x in 0..SIZE {
            let ndc = (Vec2::new(x as f32, y as f32) + 0.5) / SIZE as f32;
            let ray = rays.ray(ndc, Vec2::ZERO);
            assert_eq!(ray.tmax, f32::INFINITY);
            let hit = p.world.intersect(&ray);
            if let Some(h) = hit {
                assert!(h.t.is_finite() && h.t >= 0.0, "hit at t = {}", h.t);
            }
            let counted = hit.filter(|h| !instances_only || matches!(h.target, kinema_trace::Target::Triangle { .. }));
            n += usize::from(counted.is_some());
        }
    }
    n
}

/// Renders in `mode` and returns the pixels, panicking on any non-finite value.
fn render(p: &mut Frames, camera: &Camera, mode: RenderMode) -> Vec<Vec3> {
    let mut film = Film::new(SIZE, SIZE);
    let mut frame = Default::default();
    let settings = RenderSettings { mode, max_depth: 3, ..Default::default() };
    p.render(camera, &settings, &mut film, &mut frame);
    let px: Vec<Vec3> = (0..SIZE * SIZE).map(|i| film.pixel(i % SIZE, i / SIZE)).collect();
    assert!(px.iter().all(|c| c.is_finite()), "{mode:?}: non-finite pixel");
    px
}

/// Mean luminance of `px`.
fn mean(px: &[Vec3]) -> f32 {
    px.iter().map(|c| c.dot(Vec3::splat(1.0 / 3.0))).sum::<f32>() / px.len() as f32
}

/// A camera 4 box sizes away from `center`, a little above, looking at it.
fn camera_for(center: Vec3, half: f32) -> Camera {
    Camera::look_at(center + Vec3::new(1.5, 2.0, 6.0) * half, center, 0.8)
}

#[test]
fn far_from_the_origin_hits_and_shades_like_at_the_origin() {
    let mut base = pipeline(box_at(Vec3::ZERO, 1.0));
    let cam = camera_for(Vec3::ZERO, 1.0);
    let (base_hits, base_mean) = (hits(&base, &cam, true), mean(&render(&mut base, &cam, RenderMode::Whitted)));
    assert!(base_hits > 20, "the box fills part of the view: {base_hits}");
    for (offset, tolerance) in [(1e5f32, 0.05), (1e6, 0.1), (1e7, 0.3)] {
        let center = Vec3::new(offset, -offset * 0.5, offset);
        let mut p = pipeline(box_at(center, 1.0));
        let cam = camera_for(center, 1.0);
        let n = hits(&p, &cam, true);
        let diff = n.abs_diff(base_hits) as f32 / base_hits as f32;
        assert!(diff <= tolerance, "offset {offset}: {n} hits vs {base_hits} at the origin");
        let m = mean(&render(&mut p, &cam, RenderMode::Whitted));
        assert!((m - base_mean).abs() <= base_mean * (tolerance + 0.1), "offset {offset}: mean {m} vs {base_mean}");
        render(&mut p, &cam, RenderMode::Path);
    }
}

#[test]
fn tiny_and_huge_instance_scales_hit_like_unit_scale() {
    let base = pipeline(box_at(Vec3::ZERO, 1.0));
    let base_hits = hits(&base, &camera_for(Vec3::ZERO, 1.0), true);
    for scale in [1e-6f32, 1e6] {
        let mut b = SceneBuilder::new("scaled");
        let m = b.material(Material::diffuse("grey", Vec3::splat(0.7)));
        let mesh = b.mesh("box", box_mesh(Vec3::ONE), Some(m));
        b.instance("box", None, mesh, Vec3::ZERO, Quat::IDENTITY, Vec3::splat(scale));
        let mut p = pipeline(b.finish());
        let cam = camera_for(Vec3::ZERO, scale);
        let n = hits(&p, &cam, true);
        assert!(n.abs_diff(base_hits) * 20 <= base_hits, "scale {scale}: {n} hits vs {base_hits}");
        let lit = render(&mut p, &cam, RenderMode::Whitted).iter().filter(|c| c.max_element() > 1e-3).count();
        assert!(lit >= n / 2, "scale {scale}: {lit} lit pixels for {n} hits");
        // Framed automatically from the world bounds, too.
        let framed = Camera::frame(p.world.bounds(), 0.7, 1.0);
        assert!(hits(&p, &framed, true) > 20, "scale {scale}: framing camera sees the box");
    }
}

#[test]
fn axis_parallel_rays_hit_faces_and_edges() {
    let p = pipeline(box_at(Vec3::ZERO, 1.0));
    for dir in [Vec3::X, Vec3::NEG_X, Vec3::Y, Vec3::NEG_Y, Vec3::Z, Vec3::NEG_Z] {
        // Straight at a face centre, and exactly along an edge and through a corner.
        for offset in [Vec3::ZERO, Vec3::ONE - dir.abs(), (Vec3::ONE - dir.abs()) * 0.999] {
            let ray = Ray::new(-dir * 5.0 + offset, dir);
            let hit = p.world.intersect(&ray);
            let hit = hit.unwrap_or_else(|| panic!("ray along {dir} at {offset} misses"));
            assert!((hit.t - 4.0).abs() < 1e-4, "ray along {dir} at {offset}: t = {}", hit.t);
        }
    }
    // A camera looking straight down its up vector (view and up parallel).
    let mut p = p;
    let cam = Camera { up: Vec3::NEG_Y, ..Camera::look_at(Vec3::new(0.0, 6.0, 0.0), Vec3::ZERO, 0.8) };
    assert!(hits(&p, &cam, true) > 20);
    assert!(mean(&render(&mut p, &cam, RenderMode::Whitted)) > 0.0);
}

#[test]
fn grazing_rays_along_a_floor_and_a_face_stay_finite() {
    let mut p = pipeline(box_at(Vec3::ZERO, 1.0));
    // Eye just above the floor plane and in the plane of the box's top face.
    for eye_y in [-1.0 + 1e-4, -1.0 + 1e-6, 1.0f32, 1.0 - 1e-6, 1.0 + 1e-6] {
        let cam = Camera::look_at(Vec3::new(0.0, eye_y, 8.0), Vec3::new(0.0, eye_y, 0.0), 0.6);
        assert!(hits(&p, &cam, true) > 20, "eye at y = {eye_y} sees the box");
        for mode in [RenderMode::Whitted, RenderMode::Path, RenderMode::Normals] {
            render(&mut p, &cam, mode);
        }
    }
    // A ray skimming the top face: parallel to it, exactly in its plane.
    let ray = Ray::new(Vec3::new(-5.0, 1.0, 0.3), Vec3::X);
    if let Some(h) = p.world.intersect(&ray) {
        assert!(h.t.is_finite());
    }
}

#[test]
fn camera_inside_a_mesh_sees_its_inside() {
    let mut b = SceneBuilder::new("inside");
    let m = b.material(Material::diffuse("grey", Vec3::splat(0.7)));
    let sphere = b.mesh("shell", icosphere(2.0, 2), Some(m));
    b.instance("shell", None, sphere, Vec3::ZERO, Quat::IDENTITY, Vec3::ONE);
    b.light("bulb", LightKind::Point, Vec3::ONE, 10.0, Vec3::new(0.0, 0.5, 0.0), Vec3::ZERO);
    let mut p = pipeline(b.finish());
    let cam = Camera::look_at(Vec3::new(0.1, 0.0, 0.2), Vec3::new(0.0, 0.0, -1.0), 1.2);
    assert_eq!(hits(&p, &cam, true), (SIZE * SIZE) as usize, "every ray hits the shell");
    let px = render(&mut p, &cam, RenderMode::Whitted);
    assert!(px.iter().all(|c| c.max_element() > 0.0), "the bulb lights the whole inside");
    render(&mut p, &cam, RenderMode::Path);
}

#[test]
fn point_light_on_a_surface_and_huge_intensity_stay_finite() {
    let mut b = SceneBuilder::new("hot");
    let m = b.material(Material::diffuse("grey", Vec3::splat(0.7)));
    b.scene.planes.push(Plane { normal: Vec3::Y, offset: 0.0, material: Some(m) });
    b.light("on floor", LightKind::Point, Vec3::ONE, 1.0, Vec3::ZERO, Vec3::NEG_Y);
    b.light("blinding", LightKind::Point, Vec3::ONE, 3e38, Vec3::new(0.0, 1.0, 0.0), Vec3::ZERO);
    let mut p = pipeline(b.finish());
    // An odd image size puts a pixel centre exactly on the light at the origin.
    let cam = Camera::look_at(Vec3::new(0.0, 3.0, 0.0), Vec3::ZERO, 0.8);
    for mode in [RenderMode::Whitted, RenderMode::Path] {
        let mut film = Film::new(17, 17);
        let mut frame = Default::default();
        p.render(&cam, &RenderSettings { mode, ..Default::default() }, &mut film, &mut frame);
        for i in 0..17 * 17 {
            let c = film.pixel(i % 17, i / 17);
            assert!(c.is_finite(), "{mode:?}: pixel {i} is {c}");
        }
    }
}

#[test]
fn tmax_infinity_and_huge_tmin_are_handled() {
    let p = pipeline(box_at(Vec3::ZERO, 1.0));
    let from = Vec3::new(0.0, 0.0, 10.0);
    let hit = p.world.intersect(&Ray::with_range(from, Vec3::NEG_Z, 0.0, f32::INFINITY)).expect("hit");
    assert!((hit.t - 9.0).abs() < 1e-4);
    assert!(p.world.occluded(&Ray::with_range(from, Vec3::NEG_Z, 0.0, f32::INFINITY)));
    assert!(p.world.intersect(&Ray::with_range(from, Vec3::NEG_Z, f32::INFINITY, f32::INFINITY)).is_none());
    assert!(p.world.intersect(&Ray::with_range(from, Vec3::NEG_Z, 1e30, f32::INFINITY)).is_none());
    // A ray away from everything but the floor plane never hits anything with finite t.
    let up = p.world.intersect(&Ray::new(from, Vec3::Y));
    assert!(up.is_none(), "{up:?}");
}

#[test]
fn endless_mirror_bounces_are_bounded_by_the_depth_cap() {
    let mut b = SceneBuilder::new("hall of mirrors");
    let m = b.material(Material::mirror("mirror", Vec3::ONE));
    let mesh = b.mesh("room", box_mesh(Vec3::splat(2.0)), Some(m));
    b.instance("room", None, mesh, Vec3::ZERO, Quat::IDENTITY, Vec3::ONE);
    b.light("bulb", LightKind::Point, Vec3::ONE, 10.0, Vec3::new(0.0, 1.0, 0.0), Vec3::ZERO);
    let mut p = pipeline(b.finish());
    let cam = Camera::look_at(Vec3::new(0.3, 0.1, 0.2), Vec3::new(1.0, 0.2, -1.0), 1.0);
    // A depth no stack could recurse to: the integrators must cap it, not overflow.
    for mode in [RenderMode::Whitted, RenderMode::Path] {
        let mut film = Film::new(4, 4);
        let mut frame = Default::default();
        let settings = RenderSettings { mode, max_depth: u32::MAX, ..Default::default() };
        let r = p.render(&cam, &settings, &mut film, &mut frame);
        assert!(r.secondary_rays <= 16 * u64::from(kinema_trace::MAX_DEPTH) * 2, "{mode:?}: {} rays", r.secondary_rays);
    }
}
