//! Materials (metallic-roughness plus transmission, IOR, volume) and
//! decoded textures.

use super::Ctx;
use crate::error::{Problem, Res};
use crate::model::{AlphaMode, Material, Texture, TextureRef, UvTransform, Wrap};
use glam::{Vec2, Vec3, Vec4};
use serde_json::Value;
use std::sync::Arc;

const TEXTURE_TRANSFORM: &str = "KHR_texture_transform";

/// Whether texture `t` has an image Kinema decodes; warns (naming `element`) when not.
fn decodable(ctx: &Ctx, element: &str, t: usize) -> bool {
    let root = ctx.doc.as_json();
    if super::precheck::texture_image(root, t).is_some() {
        return true;
    }
    let ext = super::precheck::undecoded_source(root, t).unwrap_or("an extension");
    ctx.warn(element, format!("textures[{t}] has only an image through {ext}, which Kinema does not decode; ignored"));
    false
}

fn texref(ctx: &Ctx, element: &str, info: Option<gltf::texture::Info>) -> Option<TextureRef> {
    let i = info.filter(|i| decodable(ctx, element, i.texture().index()))?;
    let (transform, tex_coord) = texture_transform(ctx, element, i.extension_value(TEXTURE_TRANSFORM), i.tex_coord());
    Some(TextureRef { texture: i.texture().index(), tex_coord, scale: 1.0, transform })
}

fn normal_texref(ctx: &Ctx, element: &str, n: Option<gltf::material::NormalTexture>) -> Option<TextureRef> {
    let n = n.filter(|n| decodable(ctx, element, n.texture().index()))?;
    let (transform, tex_coord) = texture_transform(ctx, element, n.extension_value(TEXTURE_TRANSFORM), n.tex_coord());
    let scale = if n.scale().is_finite() {
        n.scale()
    } else {
        ctx.warn(element, format!("normalTexture.scale {} is not finite; 1 used", n.scale()));
        1.0
    };
    Some(TextureRef { texture: n.texture().index(), tex_coord, scale, transform })
}

/// KHR_texture_transform of a textureInfo (and its texCoord override). A malformed one (not
/// an object, non-finite or wrongly shaped numbers) is dropped with a warning.
fn texture_transform(ctx: &Ctx, element: &str, ext: Option<&Value>, tex_coord: u32) -> (Option<UvTransform>, u32) {
    let Some(ext) = ext else { return (None, tex_coord) };
    let pair = |key: &str, default: Vec2| -> Option<Vec2> {
        match ext.get(key) {
            None => Some(default),
            Some(Value::Array(a)) if a.len() == 2 => {
                let v = Vec2::new(a[0].as_f64()? as f32, a[1].as_f64()? as f32);
                v.is_finite().then_some(v)
            }
            Some(_) => None,
        }
    };
    let rotation = match ext.get("rotation") {
        None => Some(0.0),
        Some(v) => v.as_f64().map(|r| r as f32).filter(|r| r.is_finite()),
    };
    let coord = match ext.get("texCoord") {
        None => Some(tex_coord),
        Some(v) => v.as_u64().and_then(|c| u32::try_from(c).ok()),
    };
    match (ext.is_object(), pair("offset", Vec2::ZERO), rotation, pair("scale", Vec2::ONE), coord) {
        (true, Some(offset), Some(rotation), Some(scale), Some(coord)) => {
            (Some(UvTransform { offset, rotation, scale }), coord)
        }
        _ => {
            ctx.warn(&format!("{element}.extensions.{TEXTURE_TRANSFORM}"), "malformed; ignored".into());
            (None, tex_coord)
        }
    }
}

fn finite_or(v: f32, default: f32) -> f32 {
    if v.is_finite() {
        v
    } else {
        default
    }
}

/// Reads every material; non-finite factors fall back to glTF defaults.
pub(crate) fn read_materials(ctx: &Ctx) -> Vec<Material> {
    ctx.doc
        .materials()
        .enumerate()
        .map(|(k, m)| {
            let el = format!("materials[{k}]");
            let pbr = m.pbr_metallic_roughness();
            let volume = m.volume();
            let base = Vec4::from(pbr.base_color_factor());
            Material {
                name: m.name().map(str::to_string),
                base_color: if base.is_finite() { base } else { Vec4::ONE },
                base_color_texture: texref(ctx, &format!("{el}.baseColorTexture"), pbr.base_color_texture()),
                metallic: finite_or(pbr.metallic_factor(), 1.0).clamp(0.0, 1.0),
                roughness: finite_or(pbr.roughness_factor(), 1.0).clamp(0.0, 1.0),
                metallic_roughness_texture: texref(
                    ctx,
                    &format!("{el}.metallicRoughnessTexture"),
                    pbr.metallic_roughness_texture(),
                ),
                normal_texture: normal_texref(ctx, &format!("{el}.normalTexture"), m.normal_texture()),
                emissive: Vec3::from(m.emissive_factor()),
                emissive_strength: finite_or(m.emissive_strength().unwrap_or(1.0), 1.0),
                emissive_texture: texref(ctx, &format!("{el}.emissiveTexture"), m.emissive_texture()),
                transmission: m.transmission().map_or(0.0, |t| finite_or(t.transmission_factor(), 0.0).clamp(0.0, 1.0)),
                ior: finite_or(m.ior().unwrap_or(1.5), 1.5).max(1.0),
                thickness: volume.as_ref().map_or(0.0, |v| finite_or(v.thickness_factor(), 0.0).max(0.0)),
                attenuation_distance: volume.as_ref().map_or(f32::INFINITY, |v| v.attenuation_distance().max(0.0)),
                attenuation_color: volume.as_ref().map_or(Vec3::ONE, |v| Vec3::from(v.attenuation_color())),
                alpha_mode: match m.alpha_mode() {
                    gltf::material::AlphaMode::Opaque => AlphaMode::Opaque,
                    gltf::material::AlphaMode::Mask => AlphaMode::Mask,
                    gltf::material::AlphaMode::Blend => AlphaMode::Blend,
                },
                alpha_cutoff: finite_or(m.alpha_cutoff().unwrap_or(0.5), 0.5),
                double_sided: m.double_sided(),
            }
        })
        .map(|mut m| {
            if !m.emissive.is_finite() {
                m.emissive = Vec3::ZERO;
            }
            m
        })
        .collect()
}

fn wrap(mode: gltf::texture::WrappingMode) -> Wrap {
    match mode {
        gltf::texture::WrappingMode::ClampToEdge => Wrap::ClampToEdge,
        gltf::texture::WrappingMode::MirroredRepeat => Wrap::MirroredRepeat,
        gltf::texture::WrappingMode::Repeat => Wrap::Repeat,
    }
}

/// A decoded image: width, height and its RGBA8 texels (shared by every texture using it).
type DecodedImage = (u32, u32, Arc<[u8]>);

/// Decodes every texture's image to RGBA8 (PNG, JPEG and WebP, the last through
/// `EXT_texture_webp`), refusing images
/// over the texel cap before decoding.
pub(crate) fn read_textures(ctx: &Ctx) -> Res<Vec<Texture>> {
    let mut decoded: Vec<Option<DecodedImage>> = vec![None; ctx.doc.images().len()];
    ctx.doc
        .textures()
        .map(|t| {
            let Some(i) = super::precheck::texture_image(ctx.doc.as_json(), t.index()) else {
                // Only an image Kinema does not decode: a placeholder no material refers to
                // (`decodable` dropped the references), so texture indices stay the file's.
                return Ok(Texture::placeholder(t.name().map(str::to_string)));
            };
            let Some(image) = ctx.doc.images().nth(i) else {
                return Err(
                    ctx.err(&format!("textures[{}]", t.index()), Problem::InvalidReference(format!("images[{i}]")))
                );
            };
            if decoded[i].is_none() {
                decoded[i] = Some(decode_image(ctx, &image)?);
            }
            let Some((width, height, rgba8)) = decoded[i].clone() else {
                return Err(ctx.err(&format!("images[{i}]"), Problem::Invalid("image could not be decoded".into())));
            };
            let sampler = t.sampler();
            Ok(Texture {
                name: t.name().or(image.name()).map(str::to_string),
                width,
                height,
                rgba8,
                wrap_s: wrap(sampler.wrap_s()),
                wrap_t: wrap(sampler.wrap_t()),
            })
        })
        .collect()
}

fn decode_image(ctx: &Ctx, image: &gltf::Image) -> Res<DecodedImage> {
    let element = format!("images[{}]", image.index());
    let bytes: Vec<u8> = match image.source() {
        gltf::image::Source::View { view, .. } => ctx.view_bytes(&view).to_vec(),
        gltf::image::Source::Uri { uri, .. } => super::buffers::load_uri(ctx.src, &element, uri)?,
    };
    let bad = |e: image::ImageError| ctx.err(&element, Problem::Image { source: e });
    let io = |e: std::io::Error| bad(image::ImageError::IoError(e));
    let reader = image::ImageReader::new(std::io::Cursor::new(&bytes)).with_guessed_format().map_err(io)?;
    let (w, h) = reader.into_dimensions().map_err(bad)?;
    if u64::from(w) * u64::from(h) > ctx.options.max_texels {
        return Err(
            ctx.err(&element, Problem::TooLarge(format!("{w}x{h} texels, over the cap of {}", ctx.options.max_texels)))
        );
    }
    let mut reader = image::ImageReader::new(std::io::Cursor::new(&bytes)).with_guessed_format().map_err(io)?;
    let mut limits = image::Limits::default();
    limits.max_alloc = Some(ctx.options.max_texels.saturating_mul(8));
    reader.limits(limits);
    let img = reader.decode().map_err(bad)?.to_rgba8();
    Ok((img.width(), img.height(), img.into_raw().into()))
}
