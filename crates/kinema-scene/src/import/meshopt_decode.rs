//! The calls into meshoptimizer's decoder (through the `meshopt` crate's `ffi`), on layouts
//! [`super::meshopt`] has checked.
//!
//! The output is decoded into `u32` words (so the 2- and 4-byte index writes and the filters'
//! 16- and 32-bit lanes are aligned), then returned as the bytes those words hold in memory
//! (what the decoder wrote, in the order it wrote them).

use super::meshopt::{Compressed, Filter, Mode};
use meshopt::ffi;

/// Decodes `encoded` into `c.count * c.stride` bytes, then applies the filter.
///
/// The layout must satisfy the specification's conditions ([`super::meshopt`] checks them):
/// meshoptimizer asserts on them rather than returning an error.
pub(crate) fn decode(c: &Compressed, encoded: &[u8]) -> Result<Vec<u8>, String> {
    let bytes = c.decoded_len();
    let mut words = vec![0u32; bytes.div_ceil(4)];
    let out = words.as_mut_ptr().cast::<std::ffi::c_void>();
    // SAFETY: `out` points to at least `count * stride` writable, 4-byte-aligned bytes;
    // `encoded` is a live slice and its length is passed; the mode's stride and count
    // conditions were checked (ATTRIBUTES: stride a multiple of 4 in 4..=256; TRIANGLES and
    // INDICES: stride 2 or 4, TRIANGLES count a multiple of 3). The decoder reads at most
    // `encoded.len()` bytes and writes at most `count * stride` bytes for any input.
    let rc = unsafe {
        match c.mode {
            Mode::Attributes => {
                ffi::meshopt_decodeVertexBuffer(out, c.count, c.stride, encoded.as_ptr(), encoded.len())
            }
            Mode::Triangles => ffi::meshopt_decodeIndexBuffer(out, c.count, c.stride, encoded.as_ptr(), encoded.len()),
            Mode::Indices => ffi::meshopt_decodeIndexSequence(out, c.count, c.stride, encoded.as_ptr(), encoded.len()),
        }
    };
    if rc != 0 {
        let why = match rc {
            -1 => "unsupported version or bad header",
            -2 => "the stream is shorter than its contents need",
            _ => "corrupt stream",
        };
        return Err(format!(
            "the compressed {} stream of {} bytes does not decode to {} elements of {} bytes: {why} (meshoptimizer code {rc})",
            c.mode.name(),
            encoded.len(),
            c.count,
            c.stride
        ));
    }
    if c.filter != Filter::None {
        // SAFETY: as above, `out` holds `count` elements of `stride` bytes, aligned to 4; the
        // filter's stride condition was checked (OCTAHEDRAL and COLOR 4 or 8, QUATERNION 8,
        // EXPONENTIAL a multiple of 4), and a filter is only given with mode ATTRIBUTES.
        unsafe {
            match c.filter {
                Filter::Octahedral => ffi::meshopt_decodeFilterOct(out, c.count, c.stride),
                Filter::Quaternion => ffi::meshopt_decodeFilterQuat(out, c.count, c.stride),
                Filter::Exponential => ffi::meshopt_decodeFilterExp(out, c.count, c.stride),
                Filter::Color => ffi::meshopt_decodeFilterColor(out, c.count, c.stride),
                Filter::None => {}
            }
        }
    }
    let mut out: Vec<u8> = words.iter().flat_map(|w| w.to_ne_bytes()).collect();
    out.truncate(bytes);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn layout(mode: Mode, filter: Filter, stride: usize, count: usize) -> Compressed {
        Compressed { ext: super::super::meshopt::KHR, buffer: 0, offset: 0, length: 0, stride, count, mode, filter }
    }

    /// INDICES (no tool of the test set writes it: gltfpack uses it for points and lines).
    #[test]
    fn index_sequences_round_trip_at_both_widths() {
        let indices: Vec<u32> = (0..300u32).map(|i| (i * 7919) % 1000).collect();
        let encoded = meshopt::encode_index_sequence(&indices, 1000).expect("encodes");
        let four = decode(&layout(Mode::Indices, Filter::None, 4, indices.len()), &encoded).expect("decodes");
        let back: Vec<u32> = four.chunks(4).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect();
        assert_eq!(back, indices);
        let two = decode(&layout(Mode::Indices, Filter::None, 2, indices.len()), &encoded).expect("decodes");
        assert_eq!(two.len(), 600, "count * stride bytes, even for an odd number of words");
        let back: Vec<u32> = two.chunks(2).map(|b| u32::from(u16::from_le_bytes([b[0], b[1]]))).collect();
        assert_eq!(back, indices);
    }

    /// COLOR (KHR only): colours survive the YCoCg filter to within its quantisation.
    #[test]
    fn color_filter_decodes_to_the_colours_encoded() {
        let colours: Vec<[f32; 4]> = (0..64)
            .map(|i| [i as f32 / 63.0, 1.0 - i as f32 / 63.0, 0.25, if i % 2 == 0 { 1.0 } else { 0.5 }])
            .collect();
        let filtered: Vec<[u8; 4]> = meshopt::encode_filter_color(&colours, 8);
        let encoded = meshopt::encode_vertex_buffer(&filtered).expect("encodes");
        let out = decode(&layout(Mode::Attributes, Filter::Color, 4, colours.len()), &encoded).expect("decodes");
        for (rgba, want) in out.chunks(4).zip(&colours) {
            for (got, want) in rgba.iter().zip(want) {
                let got = f32::from(*got) / 255.0;
                assert!((got - want).abs() <= 2.5 / 255.0, "{rgba:?} vs {want:?}");
            }
        }
    }

    /// The exponential filter is exact integer arithmetic: `2^e * m` (specification, Appendix B).
    #[test]
    fn exponential_filter_follows_the_specification() {
        let words: [i32; 4] = [(-3 << 24) | 5, (2 << 24) | (0x00ff_ffff & -7), 0, (-20 << 24) | 12345];
        let raw: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
        let as_elements: Vec<[u8; 16]> = vec![raw.try_into().expect("16 bytes")];
        let encoded = meshopt::encode_vertex_buffer(&as_elements).expect("encodes");
        let out = decode(&layout(Mode::Attributes, Filter::Exponential, 16, 1), &encoded).expect("decodes");
        for (b, w) in out.chunks(4).zip(words) {
            let got = f32::from_le_bytes([b[0], b[1], b[2], b[3]]);
            let (e, m) = (w >> 24, (w << 8) >> 8);
            assert_eq!(got, 2f32.powi(e) * m as f32, "word {w:#x}");
        }
    }

    #[test]
    fn garbage_is_an_error_not_a_crash() {
        for mode in [Mode::Attributes, Mode::Triangles, Mode::Indices] {
            let stride = if mode == Mode::Attributes { 12 } else { 2 };
            for bytes in [&[][..], &[0xa0][..], &[0xff; 40][..], &[0xe1, 1, 2, 3][..]] {
                let r = decode(&layout(mode, Filter::None, stride, 30), bytes);
                assert!(r.is_err(), "{mode:?} {bytes:?}");
            }
        }
    }
}
