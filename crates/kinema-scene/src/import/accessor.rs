//! Bounds-checked accessor decoding (dense and sparse) into flat arrays.

use super::Ctx;
use crate::error::{Problem, Res};
use gltf::accessor::{DataType, Dimensions};

/// Decoded accessor data: `count` elements of `dims` components each.
pub(crate) struct Decoded<T> {
    pub dims: usize,
    pub data: Vec<T>,
}

impl<T: Copy> Decoded<T> {
    /// Element `i` as a fixed-size array (requires `dims == N`).
    pub fn element<const N: usize>(&self, i: usize) -> [T; N] {
        std::array::from_fn(|c| self.data[i * self.dims + c])
    }

    pub fn count(&self) -> usize {
        self.data.len().checked_div(self.dims).unwrap_or(0)
    }
}

fn component_size(t: DataType) -> usize {
    match t {
        DataType::I8 | DataType::U8 => 1,
        DataType::I16 | DataType::U16 => 2,
        DataType::U32 | DataType::F32 => 4,
    }
}

fn dims_of(d: Dimensions) -> usize {
    d.multiplicity()
}

/// An integer component `v` of type `t` as glTF 2.0 §3.11 normalises it (`v` itself for
/// `U32` and `F32`, which are never normalised).
pub(crate) fn normalise(v: f64, t: DataType) -> f64 {
    match t {
        DataType::I8 => (v / 127.0).max(-1.0),
        DataType::U8 => v / 255.0,
        DataType::I16 => (v / 32767.0).max(-1.0),
        DataType::U16 => v / 65535.0,
        DataType::U32 | DataType::F32 => v,
    }
}

/// Reads component `c` of type `t` at `bytes[at..]` as f64, applying glTF
/// normalisation when `normalized`.
fn read_component(bytes: &[u8], at: usize, t: DataType, normalized: bool) -> f64 {
    let b = &bytes[at..at + component_size(t)];
    let v = match t {
        DataType::I8 => f64::from(b[0] as i8),
        DataType::U8 => f64::from(b[0]),
        DataType::I16 => f64::from(i16::from_le_bytes([b[0], b[1]])),
        DataType::U16 => f64::from(u16::from_le_bytes([b[0], b[1]])),
        DataType::U32 => return f64::from(u32::from_le_bytes([b[0], b[1], b[2], b[3]])),
        DataType::F32 => return f64::from(f32::from_le_bytes([b[0], b[1], b[2], b[3]])),
    };
    if normalized {
        normalise(v, t)
    } else {
        v
    }
}

/// Where one element's bytes come from: a view slice, a stride and type.
struct Layout<'b> {
    bytes: &'b [u8],
    stride: usize,
    offset: usize,
    data_type: DataType,
    dims: usize,
    normalized: bool,
}

impl Layout<'_> {
    fn element_size(&self) -> usize {
        component_size(self.data_type) * self.dims
    }

    /// Checks `count` elements fit, returning an error message otherwise.
    fn check(&self, count: usize) -> Result<(), String> {
        if count == 0 {
            return Ok(());
        }
        let last = (count - 1).checked_mul(self.stride).and_then(|x| x.checked_add(self.offset));
        let end = last.and_then(|x| x.checked_add(self.element_size()));
        match end {
            Some(e) if e <= self.bytes.len() => Ok(()),
            _ => Err(format!(
                "{count} elements of {} bytes (stride {}, offset {}) need more than the {} bytes of its buffer view",
                self.element_size(),
                self.stride,
                self.offset,
                self.bytes.len()
            )),
        }
    }

    fn read(&self, i: usize, c: usize) -> f64 {
        let at = self.offset + i * self.stride + c * component_size(self.data_type);
        read_component(self.bytes, at, self.data_type, self.normalized)
    }
}

impl Ctx<'_> {
    /// The bytes of `view` (decoded, for a meshopt-compressed view); `check_views` has checked
    /// the range.
    pub(crate) fn view_bytes(&self, view: &gltf::buffer::View) -> &[u8] {
        if let Some(Some(d)) = self.decoded_views.get(view.index()) {
            return &d[..view.length()];
        }
        let buf = &self.buffers[view.buffer().index()];
        &buf[view.offset()..view.offset() + view.length()]
    }

    /// Decodes accessor `index` as f64 components (dense, then sparse
    /// substitution). Checks every byte range; refuses sizes over the cap.
    pub(crate) fn read_accessor(&self, index: usize) -> Res<Decoded<f64>> {
        let element = format!("accessors[{index}]");
        let Some(acc) = self.doc.accessors().nth(index) else {
            return Err(self.err(&element, Problem::InvalidReference("no such accessor".into())));
        };
        if let Some(decoded) = self.draco.get(&index) {
            return Ok(Decoded { dims: decoded.dims, data: decoded.data.clone() });
        }
        let dims = dims_of(acc.dimensions());
        let count = acc.count();
        let total = count.checked_mul(dims).filter(|&n| (n as u64).saturating_mul(8) <= self.options.max_bytes);
        let Some(total) = total else {
            return Err(self.err(
                &element,
                Problem::TooLarge(format!("count {count} x {dims} components is over the memory cap")),
            ));
        };
        let mut data = vec![0.0f64; total];
        if let Some(view) = acc.view() {
            let size = component_size(acc.data_type()) * dims;
            let layout = Layout {
                bytes: self.view_bytes(&view),
                stride: view.stride().unwrap_or(size),
                offset: acc.offset(),
                data_type: acc.data_type(),
                dims,
                normalized: acc.normalized(),
            };
            layout.check(count).map_err(|m| self.err(&element, Problem::OutOfRange(m)))?;
            for i in 0..count {
                for c in 0..dims {
                    data[i * dims + c] = layout.read(i, c);
                }
            }
        }
        if let Some(sparse) = acc.sparse() {
            self.apply_sparse(&element, &acc, &sparse, dims, &mut data)?;
        }
        Ok(Decoded { dims, data })
    }

    fn apply_sparse(
        &self,
        element: &str,
        acc: &gltf::Accessor,
        sparse: &gltf::accessor::sparse::Sparse,
        dims: usize,
        data: &mut [f64],
    ) -> Res<()> {
        let n = sparse.count();
        let idx = sparse.indices();
        let idx_type = match idx.index_type() {
            gltf::accessor::sparse::IndexType::U8 => DataType::U8,
            gltf::accessor::sparse::IndexType::U16 => DataType::U16,
            gltf::accessor::sparse::IndexType::U32 => DataType::U32,
        };
        let idx_layout = Layout {
            bytes: self.view_bytes(&idx.view()),
            stride: component_size(idx_type),
            offset: idx.offset(),
            data_type: idx_type,
            dims: 1,
            normalized: false,
        };
        let vals = sparse.values();
        let val_layout = Layout {
            bytes: self.view_bytes(&vals.view()),
            stride: component_size(acc.data_type()) * dims,
            offset: vals.offset(),
            data_type: acc.data_type(),
            dims,
            normalized: acc.normalized(),
        };
        let sparse_el = format!("{element}.sparse");
        idx_layout.check(n).map_err(|m| self.err(&sparse_el, Problem::OutOfRange(m)))?;
        val_layout.check(n).map_err(|m| self.err(&sparse_el, Problem::OutOfRange(m)))?;
        let count = acc.count();
        for k in 0..n {
            let target = idx_layout.read(k, 0) as usize;
            if target >= count {
                return Err(self.err(&sparse_el, Problem::OutOfRange(format!("index {target} >= count {count}"))));
            }
            for c in 0..dims {
                data[target * dims + c] = val_layout.read(k, c);
            }
        }
        Ok(())
    }

    /// Decodes a float accessor with `dims` components, refusing NaN/Inf.
    pub(crate) fn read_floats(&self, index: usize, dims: usize, what: &str) -> Res<Decoded<f32>> {
        let d = self.read_accessor(index)?;
        let element = format!("accessors[{index}]");
        if d.dims != dims {
            return Err(self
                .err(&element, Problem::Invalid(format!("{what} needs {dims} components, accessor has {}", d.dims))));
        }
        if let Some(bad) = d.data.iter().position(|v| !v.is_finite()) {
            return Err(
                self.err(&element, Problem::NonFinite(format!("{what} element {} is {}", bad / dims, d.data[bad])))
            );
        }
        Ok(Decoded { dims, data: d.data.iter().map(|&v| v as f32).collect() })
    }

    /// Decodes an integer accessor (indices, joints) as u32.
    pub(crate) fn read_uints(&self, index: usize, what: &str) -> Res<Decoded<u32>> {
        let d = self.read_accessor(index)?;
        let element = format!("accessors[{index}]");
        if let Some(acc) = self.doc.accessors().nth(index) {
            if acc.data_type() == DataType::F32 || acc.normalized() {
                return Err(self.err(&element, Problem::Invalid(format!("{what} must be unsigned integers"))));
            }
        }
        Ok(Decoded { dims: d.dims, data: d.data.iter().map(|&v| v.max(0.0) as u32).collect() })
    }
}
