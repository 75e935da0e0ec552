//! KHR_animation_pointer: animation channels whose target is a JSON pointer into the document
//! (`"path": "pointer"`, no `node`) rather than a node and a property.
//!
//! The `gltf` crate's model requires `target.node` and knows only the four core paths, so
//! pointer channels are taken out of the JSON before it is parsed ([`take_pointer_channels`])
//! and read here. Pointers to what Kinema animates become ordinary channels: node translation,
//! rotation and scale (`/nodes/N/translation`, ...), node morph weights (`/nodes/N/weights`)
//! and mesh morph weights (`/meshes/M/weights`, applied to every node drawing mesh M that has
//! no weights of its own, as the mesh's are the defaults of such nodes). Pointers to
//! properties Kinema does not animate (materials, lights, cameras, KHR_node_visibility) are
//! skipped with a warning naming the channel and the pointer; the static value is used.

use super::Ctx;
use crate::error::{Problem, Res};
use gltf::animation::Property;
use serde_json::Value;

/// The extension's name.
pub(crate) const POINTER: &str = "KHR_animation_pointer";

/// One pointer channel taken out of the JSON.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct PointerChannel {
    /// The animation it belongs to.
    pub animation: usize,
    /// Its index among the animation's channels in the file.
    pub channel: usize,
    /// The sampler it plays (an index into the animation's samplers; `None` when missing).
    pub sampler: Option<usize>,
    /// The JSON pointer (`None` when the channel has none: an error when read).
    pub pointer: Option<String>,
}

/// Removes every channel whose `target.path` is `"pointer"` from `root` (a glTF JSON value)
/// and returns them in file order. Other channels keep their relative order.
pub(crate) fn take_pointer_channels(root: &mut Value) -> Vec<PointerChannel> {
    let mut out = Vec::new();
    let Some(animations) = root.get_mut("animations").and_then(Value::as_array_mut) else { return out };
    for (a, anim) in animations.iter_mut().enumerate() {
        let Some(channels) = anim.get_mut("channels").and_then(Value::as_array_mut) else { continue };
        let mut kept = Vec::with_capacity(channels.len());
        for (c, ch) in std::mem::take(channels).into_iter().enumerate() {
            let target = ch.get("target");
            if target.and_then(|t| t.get("path")).and_then(Value::as_str) != Some("pointer") {
                kept.push(ch);
                continue;
            }
            let pointer = target
                .and_then(|t| t.pointer(&format!("/extensions/{POINTER}/pointer")))
                .and_then(Value::as_str)
                .map(str::to_owned);
            let sampler = ch.get("sampler").and_then(Value::as_u64).and_then(|s| usize::try_from(s).ok());
            out.push(PointerChannel { animation: a, channel: c, sampler, pointer });
        }
        *channels = kept;
    }
    out
}

/// What a pointer animates, as Kinema models it.
#[derive(Debug, PartialEq, Eq)]
pub(crate) enum Resolved {
    /// The nodes and the property the channel drives.
    Nodes(Vec<usize>, Property),
    /// A property Kinema does not animate; the reason for the warning.
    NotModelled(&'static str),
}

/// Per mesh, the nodes that draw it without weights of their own (whose morph weights a
/// `/meshes/M/weights` pointer drives).
pub(crate) fn nodes_by_mesh(ctx: &Ctx) -> Vec<Vec<usize>> {
    let mut out = vec![Vec::new(); ctx.doc.meshes().len()];
    for n in ctx.doc.nodes().filter(|n| n.weights().is_none()) {
        if let Some(list) = n.mesh().and_then(|m| out.get_mut(m.index())) {
            list.push(n.index());
        }
    }
    out
}

/// Resolves `pointer` against the document (`mesh_nodes` from [`nodes_by_mesh`]); an index
/// past the end, or a malformed pointer, is an error (returned as the message).
pub(crate) fn resolve(ctx: &Ctx, mesh_nodes: &[Vec<usize>], pointer: &str) -> Result<Resolved, String> {
    let parts: Vec<&str> = pointer.strip_prefix('/').ok_or("a JSON pointer starts with '/'")?.split('/').collect();
    // `array` is the document's array (`nodes`, `meshes`), `what` one of its elements.
    let index = |s: &str, count: usize, array: &str, what: &str| -> Result<usize, String> {
        let i: usize = s.parse().map_err(|_| format!("\"{s}\" is not a {what} index"))?;
        if i >= count {
            return Err(format!("{array}[{i}] does not exist ({count} {array})"));
        }
        Ok(i)
    };
    match parts.as_slice() {
        ["nodes", n, rest @ ..] => {
            let n = index(n, ctx.doc.nodes().len(), "nodes", "node")?;
            let property = match rest {
                ["translation"] => Property::Translation,
                ["rotation"] => Property::Rotation,
                ["scale"] => Property::Scale,
                ["weights"] => Property::MorphTargetWeights,
                ["extensions", "KHR_node_visibility", "visible"] => {
                    return Ok(Resolved::NotModelled("node visibility is not modelled: every node stays visible"))
                }
                _ => return Ok(Resolved::NotModelled("not a node property Kinema animates")),
            };
            Ok(Resolved::Nodes(vec![n], property))
        }
        ["meshes", m, "weights"] => {
            let m = index(m, ctx.doc.meshes().len(), "meshes", "mesh")?;
            Ok(Resolved::Nodes(mesh_nodes.get(m).cloned().unwrap_or_default(), Property::MorphTargetWeights))
        }
        ["materials", ..] => Ok(Resolved::NotModelled("animated materials are not modelled")),
        ["cameras", ..] => Ok(Resolved::NotModelled("animated cameras are not modelled")),
        ["extensions", "KHR_lights_punctual", ..] => Ok(Resolved::NotModelled("animated lights are not modelled")),
        _ => Ok(Resolved::NotModelled("a target Kinema does not animate")),
    }
}

/// The element name of a pointer channel, for errors and warnings.
pub(crate) fn element(pc: &PointerChannel) -> String {
    format!("animations[{}].channels[{}]", pc.animation, pc.channel)
}

/// Reads the sampler of a pointer channel, or refuses a channel without a usable pointer or
/// sampler.
pub(crate) fn sampler<'a>(ctx: &Ctx<'a>, pc: &PointerChannel) -> Res<gltf::animation::Sampler<'a>> {
    let anim = ctx.doc.animations().nth(pc.animation);
    let sampler = pc.sampler.and_then(|s| anim.and_then(|a| a.samplers().nth(s)));
    sampler.ok_or_else(|| {
        let what = pc.sampler.map_or_else(|| "no `sampler`".to_string(), |s| format!("sampler {s} does not exist"));
        ctx.err(&element(pc), Problem::InvalidReference(what))
    })
}
