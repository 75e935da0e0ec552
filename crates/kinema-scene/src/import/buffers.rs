//! Container parsing (GLB header and chunks) and buffer loading (GLB
//! binary chunk, base64 data URIs, external files), all bounds-checked.

use super::Source;
use crate::error::{Problem, Res};
use base64::Engine;
use std::path::Path;

/// The JSON chunk and optional BIN chunk of a GLB, after checking that the
/// header and chunk lengths fit the data.
pub(crate) struct GlbParts<'a> {
    pub json: &'a [u8],
    pub bin: Option<&'a [u8]>,
}

fn read_u32(bytes: &[u8], at: usize) -> Option<u32> {
    let b = bytes.get(at..at.checked_add(4)?)?;
    Some(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
}

/// Splits a GLB into chunks, refusing truncated or inconsistent headers.
pub(crate) fn split_glb<'a>(ctx: &Source, bytes: &'a [u8]) -> Res<GlbParts<'a>> {
    let trunc = |msg: String| ctx.err("", Problem::TruncatedGlb(msg));
    if bytes.len() < 20 {
        return Err(trunc(format!("{} bytes, a GLB needs at least 20", bytes.len())));
    }
    let version = read_u32(bytes, 4).unwrap_or(0);
    if version != 2 {
        return Err(ctx.err("", Problem::not_gltf(format!("GLB version {version}, only 2 is supported"))));
    }
    let total = read_u32(bytes, 8).unwrap_or(0) as usize;
    if total > bytes.len() {
        return Err(trunc(format!("header says {total} bytes, file has {}", bytes.len())));
    }
    let bytes = &bytes[..total];
    let json_len = read_u32(bytes, 12).unwrap_or(0) as usize;
    let json_kind = read_u32(bytes, 16).unwrap_or(0);
    if json_kind != 0x4E4F_534A {
        return Err(ctx.err("", Problem::not_gltf("first GLB chunk is not JSON")));
    }
    let json_end = 20usize.checked_add(json_len).filter(|&e| e <= bytes.len());
    let Some(json_end) = json_end else {
        return Err(trunc(format!("JSON chunk of {json_len} bytes runs past the end ({} bytes)", bytes.len())));
    };
    let json = &bytes[20..json_end];
    let mut bin = None;
    let mut at = json_end;
    while at + 8 <= bytes.len() {
        let len = read_u32(bytes, at).unwrap_or(0) as usize;
        let kind = read_u32(bytes, at + 4).unwrap_or(0);
        let start = at + 8;
        let end = start.checked_add(len).filter(|&e| e <= bytes.len());
        let Some(end) = end else {
            return Err(trunc(format!("chunk at byte {at} of {len} bytes runs past the end ({} bytes)", bytes.len())));
        };
        if kind == 0x004E_4942 && bin.is_none() {
            bin = Some(&bytes[start..end]);
        }
        at = end;
    }
    if at != bytes.len() {
        return Err(trunc(format!("{} stray bytes after the last chunk", bytes.len() - at)));
    }
    Ok(GlbParts { json, bin })
}

/// Loaded buffers (one per glTF buffer, in order) and the warnings loading gave.
pub(crate) type LoadedBuffers = (Vec<Vec<u8>>, Vec<String>);

/// Loads every buffer, checking each is at least its declared byteLength. A buffer without a
/// `uri` outside a GLB (or in a GLB without a BIN chunk) that no bufferView refers to is valid
/// glTF and loads as empty, with a warning; referred to, it is an error.
///
/// Buffers flagged in `skipped` (meshopt fallbacks that only compressed views refer to) are not
/// loaded: they stay empty.
pub(crate) fn load_buffers(
    ctx: &Source,
    doc: &gltf::Document,
    bin: Option<&[u8]>,
    skipped: &[bool],
) -> Res<LoadedBuffers> {
    // Saturating: byteLengths near u64::MAX must not overflow the sum (found by the audit).
    let declared: u64 = doc.buffers().fold(0u64, |sum, b| sum.saturating_add(b.length() as u64));
    if declared > ctx.options.max_bytes {
        return Err(ctx.err(
            "buffers",
            Problem::TooLarge(format!(
                "buffers declare {declared} bytes, over the cap of {} bytes",
                ctx.options.max_bytes
            )),
        ));
    }
    let referenced: std::collections::HashSet<usize> = doc.views().map(|v| v.buffer().index()).collect();
    let mut warnings = Vec::new();
    let buffers = doc
        .buffers()
        .map(|buffer| {
            let element = format!("buffers[{}]", buffer.index());
            if skipped.get(buffer.index()).copied().unwrap_or(false) {
                return Ok(Vec::new());
            }
            let data = match buffer.source() {
                gltf::buffer::Source::Bin => match bin {
                    Some(b) => b.to_vec(),
                    None if !referenced.contains(&buffer.index()) => {
                        warnings.push(format!("{element}: no uri and no bufferView refers to it; ignored"));
                        return Ok(Vec::new());
                    }
                    None => {
                        return Err(ctx.err(
                            &element,
                            Problem::InvalidReference("refers to the GLB binary chunk, which is missing".into()),
                        ))
                    }
                },
                gltf::buffer::Source::Uri(uri) => load_uri(ctx, &element, uri)?,
            };
            if data.len() < buffer.length() {
                return Err(
                    ctx.err(&element, Problem::BufferTooShort { declared: buffer.length(), actual: data.len() })
                );
            }
            Ok(data)
        })
        .collect::<Res<Vec<_>>>()?;
    Ok((buffers, warnings))
}

/// Loads a `data:` URI or a file relative to the glTF's folder.
pub(crate) fn load_uri(ctx: &Source, element: &str, uri: &str) -> Res<Vec<u8>> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let Some((_, payload)) = rest.split_once(";base64,") else {
            return Err(ctx.err(element, Problem::Invalid("data URI is not base64".into())));
        };
        return base64::engine::general_purpose::STANDARD
            .decode(payload.trim())
            .map_err(|e| ctx.err(element, Problem::Invalid(format!("bad base64 data URI: {e}"))));
    }
    if uri.contains("://") {
        return Err(ctx.err(element, Problem::unreadable(format!("remote URI {uri} is not fetched"))));
    }
    let decoded = percent_decode(uri);
    let Some(base) = &ctx.base_dir else {
        return Err(
            ctx.err(element, Problem::unreadable(format!("external file {decoded} but no folder to resolve it in")))
        );
    };
    let path = base.join(Path::new(&decoded));
    let meta =
        std::fs::metadata(&path).map_err(|e| ctx.err(element, Problem::io(Some(&path.display().to_string()), e)))?;
    if meta.len() > ctx.options.max_bytes {
        return Err(
            ctx.err(element, Problem::TooLarge(format!("{} is {} bytes, over the cap", path.display(), meta.len())))
        );
    }
    std::fs::read(&path).map_err(|e| ctx.err(element, Problem::io(Some(&path.display().to_string()), e)))
}

fn percent_decode(s: &str) -> String {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() && s.is_char_boundary(i + 1) && s.is_char_boundary(i + 3) {
            if let Ok(v) = u8::from_str_radix(&s[i + 1..i + 3], 16) {
                out.push(v);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Checks every buffer view lies inside its buffer (a decoded meshopt view: that its decoded
/// bytes are its `byteLength`, which its extension object was checked to give).
pub(crate) fn check_views(
    ctx: &Source,
    doc: &gltf::Document,
    buffers: &[Vec<u8>],
    decoded: &[Option<Vec<u8>>],
) -> Res<()> {
    for view in doc.views() {
        let element = format!("bufferViews[{}]", view.index());
        let buf = view.buffer().index();
        let decoded = decoded.get(view.index()).and_then(Option::as_ref);
        let (len, end) = match decoded {
            Some(d) => (d.len(), Some(view.length())),
            None => (buffers.get(buf).map_or(0, Vec::len), view.offset().checked_add(view.length())),
        };
        if end.is_none_or(|e| e > len) {
            return Err(ctx.err(
                &element,
                Problem::OutOfRange(format!(
                    "bytes {}..{} but buffers[{buf}] has {len} bytes",
                    view.offset(),
                    view.offset().saturating_add(view.length())
                )),
            ));
        }
        if let Some(stride) = view.stride() {
            if !(4..=252).contains(&stride) || stride % 4 != 0 {
                return Err(ctx.err(
                    &element,
                    Problem::Invalid(format!("byteStride {stride} is not a multiple of 4 in 4..=252")),
                ));
            }
        }
    }
    Ok(())
}
