//! Checks on the parsed JSON that must run before the `gltf` crate's wrapper API is used:
//! each guards a place where that crate (1.4.1) unwraps or indexes on data the file controls
//! and that its own validation does not check. docs/robustness.md lists them.

use super::Source;
use crate::error::{Problem, Res};
use gltf::json::validation::Checked;
use gltf::json::Root;

/// The extension that gives a texture a WebP image in place of (or besides) `source`.
pub(crate) const TEXTURE_WEBP: &str = "EXT_texture_webp";

/// Extensions that give a texture an image in a format Kinema does not decode (KTX2 with
/// Basis Universal, AVIF, DDS). A texture whose only image comes from one of them is valid
/// glTF (no `source`); it is read as absent, with a warning.
pub(crate) const UNDECODED_TEXTURE_SOURCES: [&str; 3] = ["KHR_texture_basisu", "EXT_texture_avif", "MSFT_texture_dds"];

/// The image a texture shows: its `EXT_texture_webp` source when it has one (Kinema decodes
/// WebP), else `source`; `None` when its only images are in formats Kinema does not decode
/// ([`UNDECODED_TEXTURE_SOURCES`]). Only for roots that passed [`check_root`].
pub(crate) fn texture_image(root: &Root, texture: usize) -> Option<usize> {
    let t = root.textures.get(texture)?;
    let webp = t.extensions.as_ref().and_then(|e| e.others.get(TEXTURE_WEBP));
    match webp.and_then(|w| w.get("source")).and_then(serde_json::Value::as_u64) {
        Some(index) => Some(index as usize),
        None => Some(t.source.value()).filter(|&s| s != u32::MAX as usize),
    }
}

/// The first extension of texture `t` that names an image Kinema does not decode.
pub(crate) fn undecoded_source(root: &Root, texture: usize) -> Option<&'static str> {
    let others = &root.textures.get(texture)?.extensions.as_ref()?.others;
    UNDECODED_TEXTURE_SOURCES.into_iter().find(|e| others.contains_key(*e))
}

/// Whether a validation error at `path` is the "missing `source`" of a texture whose image
/// comes from `EXT_texture_webp` (valid glTF: the extension gives the image).
pub(crate) fn is_webp_only_source(path: &str) -> bool {
    path.strip_prefix("textures[")
        .and_then(|rest| rest.strip_suffix("].source"))
        .is_some_and(|n| n.bytes().all(|b| b.is_ascii_digit()))
}

/// Whether a validation error at `path` is about `accessors[N].bufferView` (an accessor that
/// has none is valid glTF: its data are zeros).
pub(crate) fn is_viewless_accessor(path: &str) -> bool {
    path.strip_prefix("accessors[")
        .and_then(|rest| rest.strip_suffix("].bufferView"))
        .is_some_and(|n| n.bytes().all(|b| b.is_ascii_digit()))
}

/// Runs every check, in the file's order: meshes, animations, images, textures, cameras.
pub(crate) fn check_root(src: &Source, root: &Root) -> Res<()> {
    check_position_indices(src, root)?;
    check_channels(src, root)?;
    check_images(src, root)?;
    check_texture_sources(src, root)?;
    check_cameras(src, root)
}

/// A camera's `type` must come with its object: gltf-json only checks that one of the two is
/// there, and `gltf::Camera::projection` unwraps the one `type` names (camera.rs:82 and :86).
fn check_cameras(src: &Source, root: &Root) -> Res<()> {
    use gltf::json::camera::Type;
    for (i, camera) in root.cameras.iter().enumerate() {
        let missing = match camera.type_ {
            Checked::Valid(Type::Perspective) if camera.perspective.is_none() => "perspective",
            Checked::Valid(Type::Orthographic) if camera.orthographic.is_none() => "orthographic",
            _ => continue,
        };
        let msg = format!("type is \"{missing}\" but the {missing} object is missing");
        return Err(src.err(&format!("cameras[{i}].{missing}"), Problem::Invalid(msg)));
    }
    Ok(())
}

/// gltf-json's validator indexes `accessors` with the POSITION attribute
/// unchecked (found by fuzzing): check those indices first.
fn check_position_indices(src: &Source, root: &Root) -> Res<()> {
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, prim) in mesh.primitives.iter().enumerate() {
            if let Some(acc) = prim.attributes.get(&Checked::Valid(gltf::Semantic::Positions)) {
                if acc.value() >= root.accessors.len() {
                    return Err(src.err(
                        &format!("meshes[{m}].primitives[{p}].attributes.POSITION"),
                        Problem::InvalidReference(format!("accessors[{}] does not exist", acc.value())),
                    ));
                }
            }
        }
    }
    Ok(())
}

/// gltf-json does not validate animation channels (found by fuzzing): an
/// unknown target path or node index would panic later. Check them here.
fn check_channels(src: &Source, root: &Root) -> Res<()> {
    for (a, anim) in root.animations.iter().enumerate() {
        for (c, ch) in anim.channels.iter().enumerate() {
            let element = format!("animations[{a}].channels[{c}].target");
            if matches!(ch.target.path, Checked::Invalid) {
                return Err(src.err(&element, Problem::Invalid("unknown target path".into())));
            }
            if ch.target.node.value() >= root.nodes.len() {
                let msg = format!("node {} does not exist ({} nodes)", ch.target.node.value(), root.nodes.len());
                return Err(src.err(&element, Problem::InvalidReference(msg)));
            }
        }
    }
    Ok(())
}

/// An image must have exactly one of `uri` and `bufferView`, and `mimeType` with a
/// `bufferView` (glTF 2.0 §5.17). `gltf::Image::source` unwraps both (image.rs:125 and :128).
/// The view index is range-checked here too, before anything resolves it.
fn check_images(src: &Source, root: &Root) -> Res<()> {
    for (i, image) in root.images.iter().enumerate() {
        let element = format!("images[{i}]");
        match (&image.uri, &image.buffer_view) {
            (None, None) => {
                return Err(src.err(&element, Problem::Invalid("has neither uri nor bufferView".into())));
            }
            (Some(_), Some(_)) => {
                return Err(src.err(&element, Problem::Invalid("has both uri and bufferView".into())));
            }
            (None, Some(view)) => {
                if view.value() >= root.buffer_views.len() {
                    let msg =
                        format!("bufferViews[{}] does not exist ({} views)", view.value(), root.buffer_views.len());
                    return Err(src.err(&format!("{element}.bufferView"), Problem::InvalidReference(msg)));
                }
                if image.mime_type.is_none() {
                    return Err(src.err(&element, Problem::Invalid("bufferView without mimeType".into())));
                }
            }
            (Some(_), None) => {}
        }
    }
    Ok(())
}

/// `textures[i].source` and `textures[i].extensions.EXT_texture_webp.source` name existing
/// images (the `gltf` crate resolves `source` with an unwrap; the extension it does not read
/// at all). A malformed extension object is refused too.
fn check_texture_sources(src: &Source, root: &Root) -> Res<()> {
    let images = root.images.len();
    let missing = |index: u64| Problem::InvalidReference(format!("images[{index}] does not exist ({images} images)"));
    for (t, texture) in root.textures.iter().enumerate() {
        let source = texture.source.value();
        if source != u32::MAX as usize && source >= images {
            return Err(src.err(&format!("textures[{t}].source"), missing(source as u64)));
        }
        let others = texture.extensions.as_ref().map(|e| &e.others);
        let named: Vec<&str> = std::iter::once(TEXTURE_WEBP)
            .chain(UNDECODED_TEXTURE_SOURCES)
            .filter(|e| others.is_some_and(|o| o.contains_key(*e)))
            .collect();
        if named.is_empty() && source == u32::MAX as usize {
            let msg =
                format!("has no source (and no extension naming an image: {TEXTURE_WEBP}, KHR_texture_basisu, ...)");
            return Err(src.err(&format!("textures[{t}]"), Problem::Invalid(msg)));
        }
        for ext in named {
            let element = format!("textures[{t}].extensions.{ext}.source");
            match others.and_then(|o| o.get(ext)).and_then(|e| e.get("source")).map(serde_json::Value::as_u64) {
                Some(Some(index)) if index < images as u64 => {}
                Some(Some(index)) => return Err(src.err(&element, missing(index))),
                Some(None) => return Err(src.err(&element, Problem::Invalid("not an image index".into()))),
                None => return Err(src.err(&element, Problem::Invalid("missing".into()))),
            }
        }
    }
    Ok(())
}
