//! Meshes and primitives: attributes, indices, morph targets.

use super::Ctx;
use crate::error::{Problem, Res};
use crate::model::{Mesh, MorphTarget, Primitive};
use glam::{Vec2, Vec3, Vec4};
use gltf::mesh::Mode;
use gltf::Semantic;

/// Reads every mesh; primitives that are not triangles are dropped with a warning.
pub(crate) fn read_meshes(ctx: &Ctx) -> Res<Vec<Mesh>> {
    ctx.doc
        .meshes()
        .map(|m| {
            let mut primitives = Vec::new();
            for p in m.primitives() {
                let element = format!("meshes[{}].primitives[{}]", m.index(), p.index());
                if let Some(prim) = read_primitive(ctx, &element, &p)? {
                    primitives.push(prim);
                }
            }
            let weights = m.weights().map(<[f32]>::to_vec).unwrap_or_default();
            if weights.iter().any(|w| !w.is_finite()) {
                return Err(ctx.err(&format!("meshes[{}]", m.index()), Problem::NonFinite("weights".into())));
            }
            Ok(Mesh { name: m.name().map(str::to_string), primitives, weights })
        })
        .collect()
}

fn vec3s(ctx: &Ctx, acc: &gltf::Accessor, what: &str) -> Res<Vec<Vec3>> {
    let d = ctx.read_floats(acc.index(), 3, what)?;
    Ok((0..d.count()).map(|i| Vec3::from(d.element::<3>(i))).collect())
}

/// Checks an optional attribute has one entry per vertex.
fn check_len(ctx: &Ctx, element: &str, what: &str, len: usize, vertices: usize) -> Res<()> {
    if len != 0 && len != vertices {
        return Err(ctx.err(element, Problem::Invalid(format!("{what} has {len} entries for {vertices} vertices"))));
    }
    Ok(())
}

fn read_primitive(ctx: &Ctx, element: &str, p: &gltf::Primitive) -> Res<Option<Primitive>> {
    if matches!(p.mode(), Mode::Points | Mode::Lines | Mode::LineLoop | Mode::LineStrip) {
        ctx.warn(element, format!("mode {:?} is not triangles; skipped", p.mode()));
        return Ok(None);
    }
    let Some(pos) = p.get(&Semantic::Positions) else {
        ctx.warn(element, "no POSITION attribute; skipped".into());
        return Ok(None);
    };
    let positions = vec3s(ctx, &pos, "POSITION")?;
    let n = positions.len();
    let indices = read_indices(ctx, element, p, n)?;
    let (mut normals, quantized) = match p.get(&Semantic::Normals) {
        Some(acc) => (vec3s(ctx, &acc, "NORMAL")?, acc.data_type() != gltf::accessor::DataType::F32),
        None => (Vec::new(), false),
    };
    check_len(ctx, element, "NORMAL", normals.len(), n)?;
    // glTF 2.0 §3.7.2.1: without NORMAL, shading is flat and any TANGENT is ignored. The
    // normals stay empty, which the tracer shades with each triangle's geometric normal of
    // the posed geometry (smooth vertex normals computed here would round every edge that a
    // welding optimiser merged, as gltfpack and glTF-Transform do to Fox).
    let flat = normals.is_empty();
    if flat {
        ctx.warn(element, "no NORMAL attribute; shaded flat, with face normals (glTF 2.0 §3.7.2.1)".into());
    } else {
        fix_normals(ctx, element, &mut normals, quantized);
    }
    let uvs = read_uvs(ctx, element, p, 0, n)?;
    let uvs1 = read_uvs(ctx, element, p, 1, n)?;
    let colors = read_colors(ctx, element, p, n)?;
    let tangents = if flat { Vec::new() } else { read_tangents(ctx, element, p, n)? };
    let mut sets = super::skinning::read_influence_sets(ctx, element, p, n)?;
    let (joints, weights) = if sets.is_empty() {
        (Vec::new(), Vec::new())
    } else {
        {
            let s = sets.remove(0);
            (s.joints, s.weights)
        }
    };
    let extra_influences = sets;
    let targets = read_targets(ctx, element, p, n)?;
    let material = p.material().index();
    Ok(Some(Primitive {
        positions,
        normals,
        uvs,
        uvs1,
        colors,
        tangents,
        indices,
        joints,
        weights,
        extra_influences,
        targets,
        material,
    }))
}

/// TEXCOORD_`set` (VEC2; float or normalised integers), or empty.
fn read_uvs(ctx: &Ctx, element: &str, p: &gltf::Primitive, set: u32, vertices: usize) -> Res<Vec<Vec2>> {
    let Some(acc) = p.get(&Semantic::TexCoords(set)) else { return Ok(Vec::new()) };
    let what = format!("TEXCOORD_{set}");
    let d = ctx.read_floats(acc.index(), 2, &what)?;
    let uvs: Vec<Vec2> = (0..d.count()).map(|i| Vec2::from(d.element::<2>(i))).collect();
    check_len(ctx, element, &what, uvs.len(), vertices)?;
    Ok(uvs)
}

/// COLOR_0 (VEC3 or VEC4; float or normalised integers) as RGBA; values outside [0, 1] are
/// clamped with a warning.
fn read_colors(ctx: &Ctx, element: &str, p: &gltf::Primitive, vertices: usize) -> Res<Vec<Vec4>> {
    let Some(acc) = p.get(&Semantic::Colors(0)) else { return Ok(Vec::new()) };
    let dims = if acc.dimensions() == gltf::accessor::Dimensions::Vec3 { 3 } else { 4 };
    let d = ctx.read_floats(acc.index(), dims, "COLOR_0")?;
    let mut colors: Vec<Vec4> = (0..d.count())
        .map(|i| if dims == 3 { Vec3::from(d.element::<3>(i)).extend(1.0) } else { Vec4::from(d.element::<4>(i)) })
        .collect();
    check_len(ctx, element, "COLOR_0", colors.len(), vertices)?;
    let outside = colors.iter().filter(|c| c.min_element() < 0.0 || c.max_element() > 1.0).count();
    if outside > 0 {
        ctx.warn(element, format!("{outside} COLOR_0 values outside [0, 1]; clamped"));
        colors.iter_mut().for_each(|c| *c = c.clamp(Vec4::ZERO, Vec4::ONE));
    }
    Ok(colors)
}

/// TANGENT (VEC4; float, or normalised integers under KHR_mesh_quantization). Tangents of zero length or without a handedness (`w = 0`) are a
/// warning and drop the whole attribute (shading then derives its own frame); non-finite
/// values are refused by the accessor reader, as for every float attribute.
fn read_tangents(ctx: &Ctx, element: &str, p: &gltf::Primitive, vertices: usize) -> Res<Vec<Vec4>> {
    let Some(acc) = p.get(&Semantic::Tangents) else { return Ok(Vec::new()) };
    let d = ctx.read_floats(acc.index(), 4, "TANGENT")?;
    let mut t: Vec<Vec4> = (0..d.count()).map(|i| Vec4::from(d.element::<4>(i))).collect();
    check_len(ctx, element, "TANGENT", t.len(), vertices)?;
    let mut bad = 0;
    for v in &mut t {
        match v.truncate().try_normalize() {
            Some(xyz) if v.w.is_finite() && v.w != 0.0 => *v = xyz.extend(v.w.signum()),
            _ => bad += 1,
        }
    }
    if bad > 0 {
        ctx.warn(element, format!("{bad} TANGENT values are degenerate or non-finite; TANGENT ignored"));
        t.clear();
    }
    Ok(t)
}

fn read_indices(ctx: &Ctx, element: &str, p: &gltf::Primitive, vertices: usize) -> Res<Vec<[u32; 3]>> {
    let flat: Vec<u32> = match p.indices() {
        Some(acc) => {
            let d = ctx.read_uints(acc.index(), "indices")?;
            if let Some(bad) = d.data.iter().find(|&&i| i as usize >= vertices) {
                return Err(ctx.err(
                    &format!("accessors[{}]", acc.index()),
                    Problem::OutOfRange(format!("index {bad} but {element} has {vertices} vertices")),
                ));
            }
            d.data
        }
        None => (0..vertices as u32).collect(),
    };
    let tris: Vec<[u32; 3]> = match p.mode() {
        Mode::TriangleStrip => (2..flat.len())
            .map(|i| if i % 2 == 0 { [flat[i - 2], flat[i - 1], flat[i]] } else { [flat[i - 1], flat[i - 2], flat[i]] })
            .collect(),
        Mode::TriangleFan => (2..flat.len()).map(|i| [flat[0], flat[i - 1], flat[i]]).collect(),
        _ => {
            if !flat.len().is_multiple_of(3) {
                ctx.warn(
                    element,
                    format!("{} indices is not a multiple of 3; last {} ignored", flat.len(), flat.len() % 3),
                );
            }
            flat.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect()
        }
    };
    Ok(tris)
}

/// Area-weighted vertex normals; vertices on no triangle get +Y.
#[must_use]
pub fn compute_normals(positions: &[Vec3], indices: &[[u32; 3]]) -> Vec<Vec3> {
    let mut acc = vec![Vec3::ZERO; positions.len()];
    for t in indices {
        let [a, b, c] = t.map(|i| positions[i as usize]);
        let n = (b - a).cross(c - a);
        for &i in t {
            acc[i as usize] += n;
        }
    }
    acc.into_iter().map(|n| n.try_normalize().unwrap_or(Vec3::Y)).collect()
}

/// Normalises normals off unit length by more than 1e-3 (a zero normal becomes +Y), with a
/// warning. `quantized` (integer normals, KHR_mesh_quantization): every normal is normalised,
/// silently, since 8- and 16-bit normals are unit only to their precision; only zero ones warn.
fn fix_normals(ctx: &Ctx, element: &str, normals: &mut [Vec3], quantized: bool) {
    let (mut fixed, mut zero) = (0usize, 0usize);
    for n in normals.iter_mut() {
        let off_unit = (n.length() - 1.0).abs() > 1e-3;
        if !quantized && !off_unit {
            continue;
        }
        fixed += usize::from(!quantized);
        match n.try_normalize() {
            Some(unit) => *n = unit,
            None => {
                zero += 1;
                *n = Vec3::Y;
            }
        }
    }
    if fixed > 0 {
        ctx.warn(element, format!("{fixed} normals were not unit length; normalised"));
    } else if zero > 0 {
        ctx.warn(element, format!("{zero} quantised normals were zero; set to +Y"));
    }
}

fn read_targets(ctx: &Ctx, element: &str, p: &gltf::Primitive, n: usize) -> Res<Vec<MorphTarget>> {
    p.morph_targets()
        .enumerate()
        .map(|(t, target)| {
            let el = format!("{element}.targets[{t}]");
            let positions = match target.positions() {
                Some(acc) => vec3s(ctx, &acc, "target POSITION")?,
                None => Vec::new(),
            };
            let normals = match target.normals() {
                Some(acc) => vec3s(ctx, &acc, "target NORMAL")?,
                None => Vec::new(),
            };
            check_len(ctx, &el, "POSITION", positions.len(), n)?;
            check_len(ctx, &el, "NORMAL", normals.len(), n)?;
            Ok(MorphTarget { positions, normals })
        })
        .collect()
}
