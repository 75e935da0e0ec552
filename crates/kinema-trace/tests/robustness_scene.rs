//! Odd but importable scene data runs through the whole frame loop without a panic:
//! import -> AnimationSet -> MotionPlan -> evaluate/deform -> World::new/update -> a 16x16
//! render, at ordinary and hostile clip times. Each test builds one oddity, either in memory
//! (`SceneBuilder`) or as glTF JSON edited from the one-triangle file of `tests/support`.

mod frames;
use frames::Frames;

#[path = "../../../tests/support/gltf_doc.rs"]
mod support;

use glam::{Mat4, Quat, Vec3};
use kinema_anim::{ClipSelection, Player, Repeat};
use kinema_scene::procedural::{box_mesh, SceneBuilder};
use kinema_scene::{import_slice, ImportOptions, Interpolation, Keyframes, Material, Scene, Texture, TextureRef, Wrap};
use kinema_trace::{Film, RenderMode, RenderSettings, UpdatePolicy, WorldConfig};
use serde_json::{json, Value};
use support::*;

/// Clip times every scene is posed at: start, middle, end, before, after, and non-finite.
const TIMES: [f32; 7] = [0.0, 0.5, 1.0, -3.0, 1e9, f32::NAN, f32::INFINITY];

/// Runs `scene` through the frame loop at every time in [`TIMES`] and renders a 16x16 frame
/// per time in Whitted and normals mode; panics on a non-finite pixel. Returns the number of
/// pixels in the last normals frame that differ from the first one's background corner
/// (so callers can check that geometry is in view).
fn run_scene(scene: Scene) -> usize {
    let mut p = Frames::new(scene, ClipSelection::All, &WorldConfig::default()).expect("pipeline");
    let mut lit = 0;
    for &t in &TIMES {
        let mut frame = p.update(t, &UpdatePolicy::Refit);
        let camera = p.camera(1.0);
        for mode in [RenderMode::Whitted, RenderMode::Normals] {
            let mut film = Film::new(16, 16);
            let settings = RenderSettings { mode, max_depth: 3, ..Default::default() };
            p.render(&camera, &settings, &mut film, &mut frame);
            lit = assert_finite(&film, t);
        }
    }
    lit
}

/// Panics unless every pixel of `film` is finite; returns how many differ from pixel (0, 0).
fn assert_finite(film: &Film, t: f32) -> usize {
    let corner = film.pixel(0, 0);
    let mut differ = 0;
    for y in 0..film.height() {
        for x in 0..film.width() {
            let c = film.pixel(x, y);
            assert!(c.is_finite(), "pixel ({x}, {y}) is {c} at t = {t}");
            differ += usize::from((c - corner).abs().max_element() > 1e-4);
        }
    }
    differ
}

/// Imports a JSON glTF document (errors are allowed: they must be clean), then runs it.
fn run_doc(doc: &Value) -> Result<usize, String> {
    let bytes = serde_json::to_vec(doc).expect("serialise");
    let scene = import_slice(&bytes, "test.gltf", None, &ImportOptions::default()).map_err(|e| e.to_string())?;
    Ok(run_scene(scene))
}

/// A unit box at the origin with a diffuse material, plus a camera looking at it.
fn box_scene(scale: Vec3) -> SceneBuilder {
    let mut b = SceneBuilder::new("box");
    let m = b.material(Material::diffuse("grey", Vec3::splat(0.7)));
    let mesh = b.mesh("box", box_mesh(Vec3::splat(0.5)), Some(m));
    b.instance("box", None, mesh, Vec3::ZERO, Quat::IDENTITY, scale);
    b
}

#[test]
fn zero_scale_nodes_render() {
    run_scene(box_scene(Vec3::ZERO).finish());
    run_scene(box_scene(Vec3::new(1.0, 0.0, 1.0)).finish());
    // A zero-scale parent over a normal child, and a clip that grows the box from zero.
    let mut b = box_scene(Vec3::ONE);
    let parent = b.node("squash", None, Vec3::ZERO, Quat::IDENTITY, Vec3::ZERO);
    let mesh = 0;
    b.instance("child", Some(parent), mesh, Vec3::X, Quat::IDENTITY, Vec3::ONE);
    let keys = Keyframes::Scale(vec![Vec3::ZERO, Vec3::ONE]);
    b.clip("grow", vec![(0, Interpolation::Linear, vec![0.0, 1.0], keys)]);
    assert!(run_scene(b.finish()) > 0, "the grown box is visible at the end");
}

#[test]
fn singular_inverse_bind_and_collapsed_joints_render() {
    let mut doc = triangle_gltf();
    // A singular (all-zero) inverse bind matrix, and a clip scaling the joint to zero.
    let mut buf = triangle_buffer();
    let ibm_at = buf.len();
    buf.extend(f32_bytes(&[0.0; 16]));
    let scale_at = buf.len();
    buf.extend(f32_bytes(&[1.0, 1.0, 1.0, 0.0, 0.0, 0.0]));
    set_buffer(&mut doc, &buf);
    let views = doc["bufferViews"].as_array_mut().expect("views");
    views.push(json!({"buffer": 0, "byteOffset": ibm_at, "byteLength": 64}));
    views.push(json!({"buffer": 0, "byteOffset": scale_at, "byteLength": 24}));
    let accessors = doc["accessors"].as_array_mut().expect("accessors");
    accessors.push(json!({"bufferView": 6, "componentType": 5126, "count": 1, "type": "MAT4"}));
    accessors.push(json!({"bufferView": 7, "componentType": 5126, "count": 2, "type": "VEC3"}));
    doc["skins"][0]["inverseBindMatrices"] = json!(6);
    doc["animations"][0]["samplers"].as_array_mut().expect("samplers").push(json!({"input": 2, "output": 7}));
    doc["animations"][0]["channels"]
        .as_array_mut()
        .expect("channels")
        .push(json!({"sampler": 1, "target": {"node": 1, "path": "scale"}}));
    run_doc(&doc).expect("imports");
}

/// The triangle file with a camera on a new root node, with `perspective` as its projection.
fn camera_doc(camera: Value, node: Value) -> Value {
    let mut doc = triangle_gltf();
    doc["cameras"] = json!([camera]);
    let mut node = node;
    node["camera"] = json!(0);
    doc["nodes"].as_array_mut().expect("nodes").push(node);
    doc["scenes"][0]["nodes"] = json!([0, 1, 2]);
    doc
}

#[test]
fn degenerate_cameras_render() {
    let at = json!({"translation": [0.3, 0.3, 3.0]});
    let cases = [
        (json!({"type": "perspective", "perspective": {"yfov": 0.0, "znear": 0.0}}), at.clone()),
        (json!({"type": "perspective", "perspective": {"yfov": 1e-30, "znear": 1e-30, "zfar": 1e30}}), at.clone()),
        (json!({"type": "perspective", "perspective": {"yfov": std::f64::consts::PI, "znear": 0.1}}), at.clone()),
        (json!({"type": "perspective", "perspective": {"yfov": -1.0, "znear": -1.0}}), at.clone()),
        (json!({"type": "orthographic", "orthographic": {"xmag": 0.0, "ymag": 0.0, "znear": 0.0, "zfar": 0.0}}), at),
        // Zero-scale camera node: no view direction at all.
        (json!({"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1}}), json!({"scale": [0.0, 0.0, 0.0]})),
    ];
    for (camera, node) in cases {
        run_doc(&camera_doc(camera.clone(), node)).unwrap_or_else(|e| panic!("{camera} is importable: {e}"));
    }
}

/// A box whose material samples `tex`, seen by a framing camera.
fn textured_box(tex: Texture) -> Scene {
    let mut b = box_scene(Vec3::ONE);
    b.scene.textures.push(tex);
    let r = Some(TextureRef::new(0));
    let m = &mut b.scene.materials[0];
    (m.base_color_texture, m.metallic_roughness_texture, m.emissive_texture) = (r, r, r);
    m.emissive = Vec3::splat(0.2);
    b.finish()
}

#[test]
fn tiny_huge_aspect_and_empty_textures_render() {
    let tex = |width: u32, height: u32, wrap: Wrap| Texture {
        name: None,
        width,
        height,
        rgba8: vec![200; width as usize * height as usize * 4].into(),
        wrap_s: wrap,
        wrap_t: wrap,
    };
    for wrap in [Wrap::Repeat, Wrap::MirroredRepeat, Wrap::ClampToEdge] {
        assert!(run_scene(textured_box(tex(1, 1, wrap))) > 0);
        run_scene(textured_box(tex(65_536, 1, wrap)));
        run_scene(textured_box(tex(1, 65_536, wrap)));
    }
    run_scene(textured_box(tex(0, 0, Wrap::Repeat)));
    // Texels shorter than width x height claim: reads as white, never out of bounds.
    run_scene(textured_box(Texture { rgba8: vec![1, 2, 3].into(), ..tex(4, 4, Wrap::Repeat) }));
}

#[test]
fn material_and_texture_indices_out_of_range_render() {
    let mut b = box_scene(Vec3::ONE);
    b.scene.meshes[0].primitives[0].material = Some(99);
    let missing = Some(TextureRef { tex_coord: 3, ..TextureRef::new(7) });
    let m = b.material(Material { base_color_texture: missing, normal_texture: missing, ..Material::default() });
    let mesh = b.mesh("other", box_mesh(Vec3::splat(0.2)), Some(m));
    b.instance("other", None, mesh, Vec3::X, Quat::IDENTITY, Vec3::ONE);
    assert!(run_scene(b.finish()) > 0);
    // In a file, an out-of-range material is refused at import with the element named.
    let mut doc = triangle_gltf();
    doc["meshes"][0]["primitives"][0]["material"] = json!(5);
    let err = run_doc(&doc).expect_err("material 5 does not exist");
    assert!(err.starts_with("test.gltf: "), "{err}");
}

#[test]
fn skinned_node_without_joint_attributes_renders() {
    let mut doc = triangle_gltf();
    let attrs = doc["meshes"][0]["primitives"][0]["attributes"].as_object_mut().expect("attributes");
    attrs.remove("JOINTS_0");
    attrs.remove("WEIGHTS_0");
    assert!(run_doc(&doc).expect("imports") > 0);
    // Joints without weights, too.
    let mut doc = triangle_gltf();
    doc["meshes"][0]["primitives"][0]["attributes"].as_object_mut().expect("attributes").remove("WEIGHTS_0");
    assert!(run_doc(&doc).expect("imports") > 0);
}

/// A box with two morph targets, node weights `node_weights`, and a weights clip with
/// `per_key` values per key.
fn morph_scene(node_weights: Option<Vec<f32>>, per_key: usize) -> Scene {
    let mut b = box_scene(Vec3::ONE);
    let prim = &mut b.scene.meshes[0].primitives[0];
    let n = prim.positions.len();
    for d in [Vec3::X, Vec3::Y] {
        prim.targets.push(kinema_scene::MorphTarget { positions: vec![d * 0.3; n], normals: Vec::new() });
    }
    b.scene.meshes[0].weights = vec![0.5];
    b.scene.nodes[0].weights = node_weights;
    let values = (0..2 * per_key).map(|i| i as f32 * 0.25).collect();
    let keys = Keyframes::Weights { count: per_key, values };
    b.clip("morph", vec![(0, Interpolation::Linear, vec![0.0, 1.0], keys)]);
    b.finish()
}

#[test]
fn morph_weight_counts_that_disagree_with_targets_render() {
    for node_weights in [None, Some(vec![]), Some(vec![1.0]), Some(vec![0.5; 9])] {
        for per_key in [1, 2, 5] {
            assert!(run_scene(morph_scene(node_weights.clone(), per_key)) > 0);
        }
    }
    // Weights on a node whose mesh has no targets, and on a node without a mesh.
    let mut b = box_scene(Vec3::ONE);
    b.scene.nodes[0].weights = Some(vec![1.0, 2.0, 3.0]);
    let empty = b.node("empty", None, Vec3::ZERO, Quat::IDENTITY, Vec3::ONE);
    b.scene.nodes[empty].weights = Some(vec![1.0]);
    let keys = Keyframes::Weights { count: 3, values: vec![1.0; 6] };
    b.clip(
        "w",
        vec![
            (empty, Interpolation::Step, vec![0.0, 1.0], keys.clone()),
            (0, Interpolation::Linear, vec![0.0, 1.0], keys),
        ],
    );
    assert!(run_scene(b.finish()) > 0);
}

#[test]
fn single_key_clips_at_zero_render() {
    for interpolation in [Interpolation::Step, Interpolation::Linear, Interpolation::CubicSpline] {
        let mut b = box_scene(Vec3::ONE);
        let values = match interpolation {
            Interpolation::CubicSpline => vec![Vec3::ZERO, Vec3::new(0.2, 0.0, 0.0), Vec3::ZERO],
            _ => vec![Vec3::new(0.2, 0.0, 0.0)],
        };
        b.clip("one key", vec![(0, interpolation, vec![0.0], Keyframes::Translation(values))]);
        assert!(run_scene(b.finish()) > 0, "{interpolation:?}");
    }
}

#[test]
fn zero_duration_clips_in_the_player_stay_at_zero() {
    for repeat in [Repeat::Loop, Repeat::Clamp, Repeat::PingPong] {
        for duration in [0.0, -1.0, f32::NAN, f32::INFINITY, f32::MIN_POSITIVE] {
            let mut player = Player { repeat, ..Player::new(ClipSelection::One(0)) };
            for dt in [0.016, 1e30, f32::NAN, -5.0] {
                player.advance(dt, duration);
                let t = player.local_time(duration);
                assert!(t.is_finite(), "{repeat:?} duration {duration} dt {dt}: local time {t}");
                assert!(player.time.is_finite(), "{repeat:?} duration {duration} dt {dt}: time {}", player.time);
            }
        }
    }
    // And a zero-duration clip (single key at 0) through the frame loop via the player's time.
    let mut b = box_scene(Vec3::ONE);
    b.clip("still", vec![(0, Interpolation::Linear, vec![0.0], Keyframes::Scale(vec![Vec3::splat(0.5)]))]);
    let mut p = Frames::new(b.finish(), ClipSelection::One(0), &WorldConfig::default()).expect("pipeline");
    assert_eq!(p.duration(), 0.0);
    let mut player = Player { repeat: Repeat::PingPong, ..Player::new(ClipSelection::One(0)) };
    player.advance(0.5, p.duration());
    let mut frame = p.update(player.local_time(p.duration()), &UpdatePolicy::Rebuild);
    let mut film = Film::new(16, 16);
    let camera = p.camera(1.0);
    p.render(&camera, &RenderSettings::default(), &mut film, &mut frame);
    assert!(assert_finite(&film, 0.0) > 0);
}

#[test]
fn rotation_keys_of_zero_length_render() {
    let mut b = box_scene(Vec3::ONE);
    let keys = Keyframes::Rotation(vec![Quat::from_xyzw(0.0, 0.0, 0.0, 0.0), Quat::IDENTITY]);
    b.clip("zero quat", vec![(0, Interpolation::Linear, vec![0.0, 1.0], keys)]);
    let cubic = Keyframes::Rotation(vec![Quat::from_xyzw(0.0, 0.0, 0.0, 0.0); 6]);
    b.clip("zero cubic", vec![(0, Interpolation::CubicSpline, vec![0.0, 1.0], cubic)]);
    run_scene(b.finish());
}

#[test]
fn skins_with_degenerate_weights_and_matrices_render() {
    let mut b = box_scene(Vec3::ONE);
    let joint = b.node("joint", None, Vec3::ZERO, Quat::IDENTITY, Vec3::ONE);
    let skin = b.skin("skin", vec![joint, joint], vec![Mat4::ZERO, Mat4::from_scale(Vec3::new(1.0, 0.0, 1.0))]);
    b.scene.nodes[0].skin = Some(skin);
    let prim = &mut b.scene.meshes[0].primitives[0];
    let n = prim.positions.len();
    prim.joints = vec![[0, 1, 0, 1]; n];
    prim.weights = (0..n).map(|i| if i % 2 == 0 { [0.5, 0.5, 0.0, 0.0] } else { [0.0; 4] }).collect();
    let keys = Keyframes::Scale(vec![Vec3::ONE, Vec3::ZERO]);
    b.clip("collapse", vec![(joint, Interpolation::Linear, vec![0.0, 1.0], keys)]);
    run_scene(b.finish());
}

#[test]
fn analytic_planes_from_file_extras_get_unit_normals() {
    let extras = json!({"kinema": {
        "planes": [
            {"normal": [0.0, 2.0, 0.0], "offset": -2.0, "material": 0},
            {"normal": [0.0, 1e20, 0.0], "offset": 0.0},
            {"normal": [0.0, 1e-30, 0.0], "offset": 1e-30},
            {"normal": [0.0, 0.0, 0.0], "offset": 0.0}
        ],
        "spheres": [
            {"center": [0.0, 0.0, 0.0], "radius": 0.5, "material": 42},
            {"center": [0.0, 0.0, 0.0], "radius": 0.0},
            {"center": [0.0, 0.0, 0.0], "radius": -1.0}
        ]
    }});
    let (spheres, planes) = kinema_scene::export::read_kinema_extras(&extras);
    assert_eq!(spheres.len(), 1, "only the positive radius is kept");
    assert_eq!(planes.len(), 3, "only the zero normal is dropped: {planes:?}");
    for p in &planes {
        assert!((p.normal.length() - 1.0).abs() < 1e-6, "plane normal {} must be unit", p.normal);
    }
    // The plane 2y = -2 is y = -1: the same plane, with its unit normal.
    assert!((planes[0].offset + 1.0).abs() < 1e-6, "offset {} is rescaled with the normal", planes[0].offset);
    let mut b = box_scene(Vec3::ONE);
    b.scene.spheres = spheres;
    b.scene.planes = planes;
    assert!(run_scene(b.finish()) > 0);
}

#[test]
fn huge_and_far_spheres_render() {
    for (center, radius) in [(Vec3::ZERO, 1e30f32), (Vec3::new(0.0, -1e30, 0.0), 1e30 - 1.0), (Vec3::ZERO, 3e38)] {
        let mut b = box_scene(Vec3::ONE);
        b.scene.spheres.push(kinema_scene::Sphere { center, radius, material: Some(0) });
        run_scene(b.finish());
    }
}

#[test]
fn meshes_with_vertices_near_f32_max_render_or_are_refused() {
    for (at, s) in [(0.0f32, 3e38f32), (3e38, 1.0), (1e30, 1e30)] {
        let mut b = box_scene(Vec3::ONE);
        let mesh = b.mesh("huge", box_mesh(Vec3::splat(s)), Some(0));
        b.instance("huge", None, mesh, Vec3::new(at, 0.0, 0.0), Quat::IDENTITY, Vec3::ONE);
        match Frames::new(b.finish(), ClipSelection::All, &WorldConfig::default()) {
            Ok(p) => drop(run_scene(p.animator.scene().clone())),
            Err(e) => {
                // A refusal must say which mesh and why (the BVH's reason rides as the source).
                let mut chain = e.to_string();
                let mut source = std::error::Error::source(&e);
                while let Some(cause) = source {
                    chain = format!("{chain}: {cause}");
                    source = cause.source();
                }
                assert!(chain.contains("huge") && chain.contains("not finite"), "at {at}, size {s}: {chain}");
            }
        }
    }
}

/// Bakes `scene` at every time in [`TIMES`], writes GLB and imports it back.
fn bake_round_trip(scene: &Scene) -> Result<(), String> {
    let anims = kinema_anim::AnimationSet::new(scene).map_err(|e| e.to_string())?;
    for &t in &TIMES {
        let posed = kinema_anim::bake(scene, &anims, ClipSelection::All, t);
        let glb = kinema_scene::export::write_glb(&posed);
        import_slice(&glb, "baked.glb", None, &ImportOptions::default()).map_err(|e| format!("t = {t}: {e}"))?;
    }
    Ok(())
}

#[test]
fn baked_degenerate_scenes_import_again() {
    bake_round_trip(&box_scene(Vec3::ZERO).finish()).expect("zero scale");
    bake_round_trip(&morph_scene(Some(vec![0.5; 9]), 5)).expect("odd morph weights");
    let mut b = box_scene(Vec3::ONE);
    let keys = Keyframes::Scale(vec![Vec3::ONE, Vec3::ZERO]);
    b.clip("vanish", vec![(0, Interpolation::CubicSpline, vec![0.0, 1.0], Keyframes::Scale(vec![Vec3::ZERO; 6]))]);
    b.clip("vanish linear", vec![(0, Interpolation::Linear, vec![0.0, 1.0], keys)]);
    bake_round_trip(&b.finish()).expect("animated to zero");
}

#[test]
fn baking_past_f32_range_is_an_import_error_not_a_panic() {
    let mut b = box_scene(Vec3::splat(3e38));
    b.scene.nodes[0].local = kinema_scene::LocalTransform::Trs(kinema_scene::Trs {
        translation: Vec3::splat(3e38),
        rotation: Quat::IDENTITY,
        scale: Vec3::splat(3e38),
    });
    let e = bake_round_trip(&b.finish()).expect_err("positions overflow to infinity");
    assert!(e.contains("baked.glb: "), "{e}");
}
