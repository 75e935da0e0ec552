//! EXT_mesh_gpu_instancing: a node's mesh drawn once per instance transform, each under the
//! node's own (world = node world x instance). Maps onto the two-level BVH as one BLAS with a
//! TLAS instance per transform.

use super::Ctx;
use crate::error::{Problem, Res};
use glam::{Mat4, Quat, Vec3};
use serde_json::Value;

/// The extension's name.
pub(crate) const GPU_INSTANCING: &str = "EXT_mesh_gpu_instancing";

/// The instance transforms of node `n`, empty when it has none. Attributes TRANSLATION
/// (VEC3), ROTATION (VEC4, float or normalised integers, renormalised) and SCALE (VEC3) are
/// each optional; those given must have one element per instance, finite, and a rotation of
/// non-zero length. An extension on a node without a mesh, or on a skinned one (the
/// extension leaves skins undefined), is ignored with a warning.
pub(crate) fn read_instances(ctx: &Ctx, n: &gltf::Node) -> Res<Vec<Mat4>> {
    let Some(ext) = n.extension_value(GPU_INSTANCING) else { return Ok(Vec::new()) };
    let element = format!("nodes[{}].extensions.{GPU_INSTANCING}", n.index());
    if n.mesh().is_none() || n.skin().is_some() {
        let what = if n.mesh().is_none() { "the node has no mesh" } else { "the node's mesh is skinned" };
        ctx.warn(&element, format!("ignored: {what}"));
        return Ok(Vec::new());
    }
    let attrs = ext.get("attributes").and_then(Value::as_object);
    let Some(attrs) = attrs else {
        return Err(ctx.err(&element, Problem::Invalid("no `attributes` object".into())));
    };
    let index = |name: &str| -> Res<Option<usize>> {
        match attrs.get(name) {
            None => Ok(None),
            Some(v) => v.as_u64().map(|i| Some(i as usize)).ok_or_else(|| {
                ctx.err(&element, Problem::Invalid(format!("attributes.{name} is not an accessor index")))
            }),
        }
    };
    let read = |name: &str, dims: usize| -> Res<Option<Vec<f32>>> {
        match index(name)? {
            None => Ok(None),
            Some(i) => Ok(Some(ctx.read_floats(i, dims, &format!("{GPU_INSTANCING} {name}"))?.data)),
        }
    };
    let (t, r, s) = (read("TRANSLATION", 3)?, read("ROTATION", 4)?, read("SCALE", 3)?);
    let counts: Vec<(&str, usize)> = [("TRANSLATION", &t, 3), ("ROTATION", &r, 4), ("SCALE", &s, 3)]
        .into_iter()
        .filter_map(|(name, v, dims)| v.as_ref().map(|v| (name, v.len() / dims)))
        .collect();
    let Some(&(_, count)) = counts.first() else {
        return Err(ctx.err(&element, Problem::Invalid("none of TRANSLATION, ROTATION, SCALE is given".into())));
    };
    if let Some((name, other)) = counts.iter().find(|c| c.1 != count) {
        let first = counts[0].0;
        return Err(ctx.err(&element, Problem::Invalid(format!("{first} has {count} instances, {name} has {other}"))));
    }
    if count > ctx.options.max_nodes {
        let cap = ctx.options.max_nodes;
        return Err(ctx.err(&element, Problem::TooLarge(format!("{count} instances, over the cap of {cap}"))));
    }
    let mut out = Vec::with_capacity(count);
    for i in 0..count {
        let tr = t.as_ref().map_or(Vec3::ZERO, |v| Vec3::from_slice(&v[3 * i..]));
        let sc = s.as_ref().map_or(Vec3::ONE, |v| Vec3::from_slice(&v[3 * i..]));
        let q = r.as_ref().map_or(Quat::IDENTITY, |v| Quat::from_slice(&v[4 * i..]));
        if q.length() < 1e-12 {
            return Err(ctx.err(&element, Problem::Invalid(format!("instance {i}: rotation has zero length"))));
        }
        out.push(Mat4::from_scale_rotation_translation(sc, q.normalize(), tr));
    }
    Ok(out)
}
