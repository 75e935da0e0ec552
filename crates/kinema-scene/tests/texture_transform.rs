//! KHR_texture_transform: the extension's own example, import from a file (with the
//! `texCoord` override and `normalTexture.scale`), and malformed values dropped with a warning.

use glam::{Vec2, Vec3};
use kinema_scene::export::write_glb;
use kinema_scene::{
    import_slice, ImportOptions, Material, Mesh, Node, Primitive, Scene, Texture, TextureRef, UvTransform, Wrap,
};
use serde_json::{json, Value};

#[test]
fn the_extensions_example_picks_the_lower_left_quadrant() {
    // "This example utilizes only the lower left quadrant of the source image, rotated
    // clockwise 90°": offset [0, 1], rotation pi/2, scale [0.5, 0.5].
    let t = UvTransform { offset: Vec2::new(0.0, 1.0), rotation: std::f32::consts::FRAC_PI_2, scale: Vec2::splat(0.5) };
    let close = |a: Vec2, b: Vec2| (a - b).length() < 1e-6;
    assert!(close(t.apply(Vec2::ZERO), Vec2::new(0.0, 1.0)));
    assert!(close(t.apply(Vec2::new(1.0, 0.0)), Vec2::new(0.0, 0.5)));
    assert!(close(t.apply(Vec2::new(0.0, 1.0)), Vec2::new(0.5, 1.0)));
    assert!(close(t.apply(Vec2::ONE), Vec2::new(0.5, 0.5)));
    assert_eq!(TextureRef::new(3).uv(Vec2::new(0.3, 0.7)), Vec2::new(0.3, 0.7), "no transform: identity");
}

/// A GLB with one textured material, its JSON passed through `edit`.
fn glb_with(edit: impl FnOnce(&mut Value)) -> Vec<u8> {
    let mut s = Scene::default();
    s.textures.push(Texture {
        name: None,
        width: 1,
        height: 1,
        rgba8: vec![255; 4].into(),
        wrap_s: Wrap::Repeat,
        wrap_t: Wrap::Repeat,
    });
    let tex = Some(TextureRef::new(0));
    s.materials.push(Material { base_color_texture: tex, normal_texture: tex, ..Material::diffuse("m", Vec3::ONE) });
    let glb = write_glb(&s);
    let json_len = u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
    let mut doc: Value = serde_json::from_slice(&glb[20..20 + json_len]).unwrap();
    edit(&mut doc);
    let mut js = serde_json::to_vec(&doc).unwrap();
    while !js.len().is_multiple_of(4) {
        js.push(b' ');
    }
    let rest = &glb[20 + json_len..];
    let mut out = b"glTF".to_vec();
    out.extend(2u32.to_le_bytes());
    out.extend(((12 + 8 + js.len() + rest.len()) as u32).to_le_bytes());
    out.extend((js.len() as u32).to_le_bytes());
    out.extend(b"JSON");
    out.extend(js);
    out.extend(rest);
    out
}

#[test]
fn import_reads_the_transform_the_override_and_the_normal_scale() {
    let glb = glb_with(|d| {
        let m = &mut d["materials"][0];
        m["pbrMetallicRoughness"]["baseColorTexture"]["extensions"] = json!({
            "KHR_texture_transform": {"offset": [0.5, 0.25], "rotation": 0.3, "scale": [2.0, 3.0], "texCoord": 1}
        });
        m["normalTexture"]["scale"] = json!(0.4);
        m["normalTexture"]["extensions"] = json!({"KHR_texture_transform": {"scale": [4.0, 4.0]}});
        d["extensionsUsed"] = json!(["KHR_texture_transform"]);
        d["extensionsRequired"] = json!(["KHR_texture_transform"]);
    });
    let s = import_slice(&glb, "t.glb", None, &ImportOptions::default()).unwrap();
    let m = &s.materials[0];
    let base = m.base_color_texture.unwrap();
    assert_eq!(base.tex_coord, 1, "the extension's texCoord overrides the textureInfo's");
    assert_eq!(
        base.transform,
        Some(UvTransform { offset: Vec2::new(0.5, 0.25), rotation: 0.3, scale: Vec2::new(2.0, 3.0) })
    );
    let normal = m.normal_texture.unwrap();
    assert_eq!(normal.scale, 0.4);
    assert_eq!(normal.transform, Some(UvTransform { offset: Vec2::ZERO, rotation: 0.0, scale: Vec2::splat(4.0) }));
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
}

#[test]
fn malformed_transforms_are_dropped_with_a_warning() {
    for bad in [json!({"offset": [1.0]}), json!({"rotation": "a lot"}), json!({"scale": [1.0, null]}), json!(7)] {
        let glb = glb_with(|d| {
            d["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["extensions"] =
                json!({ "KHR_texture_transform": bad.clone() });
        });
        let s = import_slice(&glb, "bad.glb", None, &ImportOptions::default()).unwrap();
        assert_eq!(s.materials[0].base_color_texture.unwrap().transform, None, "{bad}");
        let w = s.warnings.join("\n");
        assert!(w.contains("materials[0].baseColorTexture.extensions.KHR_texture_transform"), "{bad}: {w}");
    }
}

/// One triangle in the plane z = 0.
fn triangle() -> Primitive {
    Primitive {
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
        normals: vec![Vec3::Z; 3],
        indices: vec![[0, 1, 2]],
        ..Default::default()
    }
}

/// A scene whose one root node shows `prim`.
fn one_triangle(prim: Primitive) -> Scene {
    let mut s = Scene::default();
    s.meshes.push(Mesh { name: None, primitives: vec![prim], weights: Vec::new() });
    let mut node = Node::new("tri");
    node.mesh = Some(0);
    s.nodes.push(node);
    s.roots.push(0);
    s
}

#[test]
fn bad_tangents_and_normal_scales_are_dropped_with_a_warning() {
    let s = one_triangle(Primitive {
        tangents: vec![glam::Vec4::new(1.0, 0.0, 0.0, 1.0), glam::Vec4::ZERO, glam::Vec4::new(0.0, 1.0, 0.0, 0.0)],
        ..triangle()
    });
    let glb = write_glb(&s);
    let back = import_slice(&glb, "tangents.glb", None, &ImportOptions::default()).unwrap();
    assert!(back.meshes[0].primitives[0].tangents.is_empty());
    assert!(back.warnings.iter().any(|w| w.contains("2 TANGENT values are degenerate")), "{:?}", back.warnings);

    let glb = glb_with(|d| d["materials"][0]["normalTexture"]["scale"] = json!(1e39));
    let back = import_slice(&glb, "scale.glb", None, &ImportOptions::default()).unwrap();
    assert_eq!(back.materials[0].normal_texture.unwrap().scale, 1.0);
    assert!(back.warnings.iter().any(|w| w.contains("normalTexture.scale")), "{:?}", back.warnings);
}

#[test]
fn vertex_colours_outside_the_unit_range_are_clamped_with_a_warning() {
    let s = one_triangle(Primitive {
        colors: vec![glam::Vec4::new(1.5, 0.5, -0.25, 1.0), glam::Vec4::ONE, glam::Vec4::splat(0.5)],
        ..triangle()
    });
    let back = import_slice(&write_glb(&s), "colours.glb", None, &ImportOptions::default()).unwrap();
    assert_eq!(back.meshes[0].primitives[0].colors[0], glam::Vec4::new(1.0, 0.5, 0.0, 1.0));
    assert!(back.warnings.iter().any(|w| w.contains("1 COLOR_0 values outside [0, 1]")), "{:?}", back.warnings);
}
