//! KHR_draco_mesh_compression: a primitive whose indices and attributes are one Draco
//! bitstream in a buffer view (what `gltf-transform draco` and Blender's exporter with
//! compression write).
//!
//! Every Draco primitive is decoded once, before meshes are read, by `draco-core` (a pure-Rust
//! decoder with limits on what a stream may make it allocate; see docs/dependencies.md). The
//! decoded indices and attributes stand in for the accessors the primitive names (which the
//! extension requires to describe the decoded data, usually without a buffer view), so the
//! rest of the importer reads them like any accessor. Attributes the extension does not list
//! (morph targets, for one) are read from their own accessors.

use super::accessor::{self, Decoded};
use super::Ctx;
use crate::error::{Problem, Res};
use draco_core::decode_limits::DecodeLimits;
use draco_core::decoder_buffer::DecoderBuffer;
use draco_core::draco_types::DataType;
use draco_core::mesh::Mesh;
use draco_core::mesh_decoder::MeshDecoder;
use std::collections::HashMap;

/// The extension's name.
pub(crate) const DRACO: &str = "KHR_draco_mesh_compression";

/// Decoded data by accessor index.
pub(crate) type DracoAccessors = HashMap<usize, Decoded<f64>>;

/// Decodes every Draco primitive of the file into the data of the accessors it names.
pub(crate) fn decode_all(ctx: &Ctx) -> Res<DracoAccessors> {
    let mut out = DracoAccessors::new();
    for mesh in ctx.doc.meshes() {
        for p in mesh.primitives() {
            let Some(ext) = p.extension_value(DRACO) else { continue };
            let element = format!("meshes[{}].primitives[{}].extensions.{DRACO}", mesh.index(), p.index());
            for (index, data) in decode_primitive(ctx, &element, &p, ext)? {
                match out.get(&index) {
                    Some(old) if old.dims != data.dims || old.data != data.data => {
                        return Err(ctx.err(
                            &element,
                            Problem::Invalid(format!(
                                "accessors[{index}] is also named by another Draco primitive that decodes to different data"
                            )),
                        ))
                    }
                    _ => {
                        out.insert(index, data);
                    }
                }
            }
        }
    }
    Ok(out)
}

fn decode_primitive(
    ctx: &Ctx,
    element: &str,
    p: &gltf::Primitive,
    ext: &serde_json::Value,
) -> Res<Vec<(usize, Decoded<f64>)>> {
    let invalid = |m: String| ctx.err(element, Problem::Invalid(m));
    if p.mode() != gltf::mesh::Mode::Triangles {
        return Err(invalid(format!("mode {:?}: a Draco mesh is a triangle list", p.mode())));
    }
    let view = ext.get("bufferView").and_then(serde_json::Value::as_u64);
    let view = view.and_then(|v| ctx.doc.views().nth(usize::try_from(v).ok()?));
    let Some(view) = view else {
        return Err(ctx.err(element, Problem::InvalidReference("`bufferView` is missing or does not exist".into())));
    };
    let Some(attributes) = ext.get("attributes").and_then(serde_json::Value::as_object) else {
        return Err(invalid("no `attributes` object".into()));
    };
    let mesh = decode_mesh(ctx.view_bytes(&view), ctx.options.max_bytes)
        .map_err(|e| invalid(format!("the Draco stream in bufferViews[{}] does not decode: {e}", view.index())))?;
    let points = mesh.num_points();
    let mut out = Vec::new();
    if let Some(acc) = p.indices() {
        let data: Vec<f64> = mesh.faces().iter().flatten().map(|i| f64::from(i.0)).collect();
        if data.len() != acc.count() {
            return Err(invalid(format!(
                "the stream has {} faces ({} indices) but accessors[{}] (indices) has count {}",
                mesh.num_faces(),
                data.len(),
                acc.index(),
                acc.count()
            )));
        }
        out.push((acc.index(), Decoded { dims: 1, data }));
    }
    for (semantic, id) in attributes {
        let Some(id) = id.as_u64().and_then(|i| u32::try_from(i).ok()) else {
            return Err(invalid(format!("attributes.{semantic} is {id}, not a Draco attribute id")));
        };
        let acc = p.attributes().find(|(s, _)| s.to_string() == *semantic).map(|(_, a)| a);
        let Some(acc) = acc else {
            return Err(invalid(format!("attributes.{semantic}: the primitive has no {semantic} attribute")));
        };
        let Some(attr) = mesh.attribute_by_unique_id(id) else {
            return Err(invalid(format!("attributes.{semantic}: the stream has no attribute with id {id}")));
        };
        if acc.count() != points {
            return Err(invalid(format!(
                "attributes.{semantic}: the stream has {points} points but accessors[{}] has count {}",
                acc.index(),
                acc.count()
            )));
        }
        let dims = acc.dimensions().multiplicity();
        if usize::from(attr.num_components()) < dims {
            return Err(invalid(format!(
                "attributes.{semantic}: the stream's attribute has {} components, accessors[{}] needs {dims}",
                attr.num_components(),
                acc.index()
            )));
        }
        let integer = !matches!(attr.data_type(), DataType::Float32 | DataType::Float64);
        let normalise = acc.normalized() && integer;
        let t = acc.data_type();
        let data = attr.read_f32s(points, dims).into_iter().map(|v| {
            let v = f64::from(v);
            if normalise {
                accessor::normalise(v, t)
            } else {
                v
            }
        });
        out.push((acc.index(), Decoded { dims, data: data.collect() }));
    }
    Ok(out)
}

/// Decodes one Draco mesh, allowing it at most `max_bytes` of attribute data.
fn decode_mesh(bytes: &[u8], max_bytes: u64) -> Result<Mesh, String> {
    let limits = DecodeLimits::default().with_max_decoded_bytes(max_bytes);
    let mut buffer = DecoderBuffer::new(bytes).with_limits(limits);
    let mut mesh = Mesh::new();
    MeshDecoder::new().decode(&mut buffer, &mut mesh).map_err(|e| e.to_string())?;
    Ok(mesh)
}
