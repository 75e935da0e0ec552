//! The triangles of a benchmark mesh file.

use glam::Vec3;
use std::path::Path;

/// Every triangle of every mesh primitive in the `.glb` file at `path`, in file order: the
/// positions as stored (node transforms are not applied; the benchmark meshes have none) and
/// one index triple per triangle (a primitive without indices is a plain triangle list).
///
/// # Errors
/// The file cannot be read or is not a binary glTF with its buffer in the BIN chunk, or a
/// primitive has no positions; the message names the file.
pub fn glb_triangles(path: &Path) -> Result<(Vec<Vec3>, Vec<[u32; 3]>), String> {
    let what = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let bytes = std::fs::read(path).map_err(|e| what(&e))?;
    let g = gltf::Gltf::from_slice(&bytes).map_err(|e| what(&e))?;
    let blob = g.blob.as_deref().ok_or_else(|| what(&"no BIN chunk"))?;
    let (mut pos, mut idx) = (Vec::new(), Vec::new());
    for prim in g.meshes().flat_map(|m| m.primitives().collect::<Vec<_>>()) {
        let reader = prim.reader(|_| Some(blob));
        let base = pos.len() as u32;
        pos.extend(reader.read_positions().ok_or_else(|| what(&"a primitive without POSITION"))?.map(Vec3::from));
        let n = pos.len() as u32 - base;
        let flat: Vec<u32> = reader.read_indices().map_or_else(|| (0..n).collect(), |i| i.into_u32().collect());
        idx.extend(flat.chunks_exact(3).map(|t| [base + t[0], base + t[1], base + t[2]]));
    }
    Ok((pos, idx))
}
