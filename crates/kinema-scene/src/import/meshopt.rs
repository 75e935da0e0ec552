//! EXT_meshopt_compression and KHR_meshopt_compression: buffer views stored through
//! meshoptimizer's codecs (what `gltfpack -c` and `gltf-transform meshopt` write).
//!
//! Each compressed view is decoded once, before any accessor is read, by meshoptimizer's own
//! decoder (the `meshopt` crate's bindings; the decoder is written to be safe on untrusted
//! input, see docs/dependencies.md). Every condition the extension's specification puts on
//! the JSON (strides, counts, modes, filters) is checked first, so the decoder never sees a
//! layout it asserts against; a stream that does not decode is an error naming the view.
//!
//! A *fallback* buffer (marked `fallback: true`, or without data of its own) that only
//! compressed views refer to is not loaded: the views' bytes come from decoding.

use super::Source;
use crate::error::{Problem, Res};
use serde_json::Value;

/// The extension names, vendor first.
pub(crate) const EXT: &str = "EXT_meshopt_compression";
/// The Khronos ratification (adds the COLOR filter and version 1 attribute streams).
pub(crate) const KHR: &str = "KHR_meshopt_compression";

/// The bitstream of a compressed view.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Mode {
    /// Vertex attributes (any data), `byteStride` a multiple of 4 up to 256.
    Attributes,
    /// A triangle list's indices (`count` a multiple of 3).
    Triangles,
    /// Any other index sequence.
    Indices,
}

/// The transform applied after decoding an ATTRIBUTES stream.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Filter {
    None,
    Octahedral,
    Quaternion,
    Exponential,
    /// KHR_meshopt_compression only.
    Color,
}

/// One view's extension object, checked against the specification.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Compressed {
    /// Which of the two extensions it is.
    pub ext: &'static str,
    /// The buffer holding the compressed bytes.
    pub buffer: usize,
    /// Byte range of the compressed bytes in `buffer`.
    pub offset: usize,
    pub length: usize,
    /// Decoded element size in bytes.
    pub stride: usize,
    /// Decoded elements.
    pub count: usize,
    pub mode: Mode,
    pub filter: Filter,
}

impl Mode {
    /// The name the specification uses.
    pub(crate) fn name(self) -> &'static str {
        match self {
            Mode::Attributes => "ATTRIBUTES",
            Mode::Triangles => "TRIANGLES",
            Mode::Indices => "INDICES",
        }
    }
}

impl Filter {
    /// The name the specification uses.
    pub(crate) fn name(self) -> &'static str {
        match self {
            Filter::None => "NONE",
            Filter::Octahedral => "OCTAHEDRAL",
            Filter::Quaternion => "QUATERNION",
            Filter::Exponential => "EXPONENTIAL",
            Filter::Color => "COLOR",
        }
    }
}

impl Compressed {
    /// Decoded bytes (`count * stride`; checked not to overflow when read).
    pub fn decoded_len(&self) -> usize {
        self.count * self.stride
    }
}

/// The extension object of every buffer view (`None` where a view is stored plainly).
pub(crate) fn compressed_views(src: &Source, doc: &gltf::Document) -> Res<Vec<Option<Compressed>>> {
    doc.views()
        .map(|view| {
            let found = [EXT, KHR].into_iter().find_map(|ext| view.extension_value(ext).map(|v| (ext, v)));
            let Some((ext, value)) = found else { return Ok(None) };
            let element = format!("bufferViews[{}].extensions.{ext}", view.index());
            let c = parse(&element, ext, value).map_err(|m| src.err(&element, Problem::Invalid(m)))?;
            check(&c, view.stride(), view.length()).map_err(|m| src.err(&element, Problem::Invalid(m)))?;
            Ok(Some(c))
        })
        .collect()
}

fn parse(element: &str, ext: &'static str, value: &Value) -> Result<Compressed, String> {
    let int = |key: &str, default: Option<u64>| -> Result<usize, String> {
        match value.get(key) {
            None => default.map(|d| d as usize).ok_or_else(|| format!("required `{key}` is missing")),
            Some(v) => v
                .as_u64()
                .and_then(|n| usize::try_from(n).ok())
                .ok_or_else(|| format!("`{key}` is {v}, not a non-negative integer")),
        }
    };
    let text = |key: &str| value.get(key).map(|v| v.as_str().ok_or_else(|| format!("`{key}` is {v}, not a string")));
    let mode = match text("mode").transpose()? {
        Some("ATTRIBUTES") => Mode::Attributes,
        Some("TRIANGLES") => Mode::Triangles,
        Some("INDICES") => Mode::Indices,
        Some(other) => return Err(format!("unknown mode \"{other}\" (ATTRIBUTES, TRIANGLES or INDICES)")),
        None => return Err("required `mode` is missing".into()),
    };
    let filter = match text("filter").transpose()? {
        None | Some("NONE") => Filter::None,
        Some("OCTAHEDRAL") => Filter::Octahedral,
        Some("QUATERNION") => Filter::Quaternion,
        Some("EXPONENTIAL") => Filter::Exponential,
        Some("COLOR") if ext == KHR => Filter::Color,
        Some(other) => return Err(format!("unknown filter \"{other}\" for {ext} ({element})")),
    };
    Ok(Compressed {
        ext,
        buffer: int("buffer", None)?,
        offset: int("byteOffset", Some(0))?,
        length: int("byteLength", None)?,
        stride: int("byteStride", None)?,
        count: int("count", None)?,
        mode,
        filter,
    })
}

/// The specification's conditions on the extension object (its "must hold" list).
fn check(c: &Compressed, view_stride: Option<usize>, view_length: usize) -> Result<(), String> {
    let s = c.stride;
    if view_stride.is_some_and(|v| v != s) {
        return Err(format!("byteStride {s} differs from the bufferView's byteStride {}", view_stride.unwrap_or(0)));
    }
    if c.count.checked_mul(s) != Some(view_length) {
        return Err(format!("count {} x byteStride {s} is not the bufferView's byteLength {view_length}", c.count));
    }
    let ok = match c.mode {
        Mode::Attributes => s.is_multiple_of(4) && (4..=256).contains(&s),
        Mode::Triangles | Mode::Indices => s == 2 || s == 4,
    };
    if !ok {
        let need = if c.mode == Mode::Attributes { "a multiple of 4 in 4..=256" } else { "2 or 4" };
        return Err(format!("byteStride {s} for mode {} must be {need}", c.mode.name()));
    }
    if c.mode == Mode::Triangles && !c.count.is_multiple_of(3) {
        return Err(format!("TRIANGLES count {} is not a multiple of 3", c.count));
    }
    if c.mode != Mode::Attributes && c.filter != Filter::None {
        return Err(format!("filter {} is only allowed with mode ATTRIBUTES", c.filter.name()));
    }
    let filter_ok = match c.filter {
        Filter::None | Filter::Exponential => true,
        Filter::Octahedral | Filter::Color => s == 4 || s == 8,
        Filter::Quaternion => s == 8,
    };
    if !filter_ok {
        return Err(format!("filter {} does not allow byteStride {s}", c.filter.name()));
    }
    Ok(())
}

/// Buffers that need not be loaded: compressed views refer to it and no plain one does, no
/// compressed view takes its bytes from it, and it is marked a fallback or has no data of its
/// own (no `uri`, and not a GLB's binary chunk). A buffer marked fallback that a plain view refers to
/// is an error.
pub(crate) fn fallback_buffers(
    src: &Source,
    doc: &gltf::Document,
    compressed: &[Option<Compressed>],
    has_bin: bool,
) -> Res<Vec<bool>> {
    let mut plain_use = vec![None; doc.buffers().len()];
    let mut source_use = vec![false; doc.buffers().len()];
    let mut compressed_use = vec![false; doc.buffers().len()];
    for (view, c) in doc.views().zip(compressed) {
        let own = view.buffer().index();
        match c {
            None => {
                plain_use[own].get_or_insert(view.index());
            }
            Some(c) => {
                compressed_use[own] = true;
                if let Some(u) = source_use.get_mut(c.buffer) {
                    *u = true;
                }
            }
        }
    }
    doc.buffers()
        .map(|b| {
            let i = b.index();
            let marked = [EXT, KHR]
                .iter()
                .any(|e| b.extension_value(e).and_then(|v| v.get("fallback")).and_then(Value::as_bool) == Some(true));
            if let (true, Some(view)) = (marked, plain_use[i]) {
                let element = format!("buffers[{i}]");
                return Err(src.err(
                    &element,
                    Problem::Invalid(format!(
                        "marked as a meshopt fallback buffer, but bufferViews[{view}] is not compressed and reads it"
                    )),
                ));
            }
            let no_data = matches!(b.source(), gltf::buffer::Source::Bin) && !(i == 0 && has_bin);
            Ok(plain_use[i].is_none() && !source_use[i] && compressed_use[i] && (marked || no_data))
        })
        .collect()
}

/// Decodes every compressed view; `None` for plain views.
pub(crate) fn decode_views(
    src: &Source,
    compressed: &[Option<Compressed>],
    buffers: &[Vec<u8>],
    skipped: &[bool],
) -> Res<Vec<Option<Vec<u8>>>> {
    let mut total = 0u64;
    compressed
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let Some(c) = c else { return Ok(None) };
            let element = format!("bufferViews[{i}].extensions.{}", c.ext);
            let err = |m: String| src.err(&element, Problem::Invalid(m));
            total = total.saturating_add(c.decoded_len() as u64);
            if total > src.options.max_bytes {
                return Err(src.err(
                    &element,
                    Problem::TooLarge(format!(
                        "decoded views reach {total} bytes, over the cap of {}",
                        src.options.max_bytes
                    )),
                ));
            }
            let Some(buf) = buffers.get(c.buffer).filter(|_| !skipped.get(c.buffer).copied().unwrap_or(true)) else {
                return Err(src.err(&element, Problem::InvalidReference(format!("buffer {} does not exist", c.buffer))));
            };
            let end = c.offset.checked_add(c.length).filter(|&e| e <= buf.len());
            let Some(end) = end else {
                return Err(src.err(
                    &element,
                    Problem::OutOfRange(format!(
                        "compressed bytes {}..{} but buffers[{}] has {} bytes",
                        c.offset,
                        c.offset.saturating_add(c.length),
                        c.buffer,
                        buf.len()
                    )),
                ));
            };
            super::meshopt_decode::decode(c, &buf[c.offset..end]).map(Some).map_err(err)
        })
        .collect()
}
