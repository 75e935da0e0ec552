//! Skin influences: every `JOINTS_n`/`WEIGHTS_n` pair of a primitive, normalised per vertex
//! over all sets (as three.js does), with warnings only for sums that were clearly off.

use super::Ctx;
use crate::error::{Problem, Res};
use crate::model::Influences;
use gltf::Semantic;

/// A weight sum further than this from 1 is reported (it is normalised either way).
const SUM_TOLERANCE: f32 = 2e-3;

/// A weight sum within this of 1 is left as it is: already normalised up to f32 rounding
/// (dividing again would move the bits and nothing else, and import -> export -> import would
/// not be a fixed point).
const ROUNDING: f32 = 4.0 * f32::EPSILON;

/// The influence sets `JOINTS_0`/`WEIGHTS_0`, `JOINTS_1`/`WEIGHTS_1`, ... of `p` (`n` vertices),
/// in order, stopping at the first `n` without both; empty when the primitive has no
/// `JOINTS_0`/`WEIGHTS_0`. A set with only one of the pair, or sets past a gap, are ignored
/// with a warning.
///
/// Each vertex's weights are divided by their sum over all sets (negative weights are set to
/// 0 first); a vertex whose weights sum to 0 keeps them and stays at its bind position.
///
/// # Errors
/// A set whose accessors are not VEC4 unsigned integers / floats, or whose counts differ
/// from the vertex count.
pub(crate) fn read_influence_sets(ctx: &Ctx, element: &str, p: &gltf::Primitive, n: usize) -> Res<Vec<Influences>> {
    let mut sets = Vec::new();
    for k in 0u32.. {
        let (j, w) = (p.get(&Semantic::Joints(k)), p.get(&Semantic::Weights(k)));
        let (Some(j), Some(w)) = (j, w) else { break };
        sets.push(read_set(ctx, element, k, j.index(), w.index(), n)?);
    }
    warn_ignored(ctx, element, p, sets.len() as u32);
    if !sets.is_empty() {
        normalise(ctx, element, &mut sets);
    }
    Ok(sets)
}

fn read_set(ctx: &Ctx, element: &str, k: u32, joints: usize, weights: usize, n: usize) -> Res<Influences> {
    let (jname, wname) = (format!("JOINTS_{k}"), format!("WEIGHTS_{k}"));
    let jd = ctx.read_uints(joints, &jname)?;
    let wd = ctx.read_floats(weights, 4, &wname)?;
    if jd.dims != 4 {
        return Err(ctx.err(&format!("accessors[{joints}]"), Problem::Invalid(format!("{jname} must be VEC4"))));
    }
    // Exact counts: skinning data cannot be empty for a skinned primitive (an empty set was
    // once read past its end).
    for (what, len) in [(&jname, jd.count()), (&wname, wd.count())] {
        if len != n {
            return Err(ctx.err(element, Problem::Invalid(format!("{what} has {len} entries for {n} vertices"))));
        }
    }
    Ok(Influences {
        joints: (0..n).map(|i| jd.element::<4>(i).map(|v| v.min(u32::from(u16::MAX)) as u16)).collect(),
        weights: (0..n).map(|i| wd.element::<4>(i)).collect(),
    })
}

/// Warns about influence attributes that are not read: half pairs and sets after a gap.
fn warn_ignored(ctx: &Ctx, element: &str, p: &gltf::Primitive, read: u32) {
    let ignored: Vec<String> = p
        .attributes()
        .filter_map(|(s, _)| match s {
            Semantic::Joints(k) | Semantic::Weights(k) if k >= read => Some(s.to_string()),
            _ => None,
        })
        .collect();
    if !ignored.is_empty() {
        let msg = format!(
            "{} ignored (influence sets must come in JOINTS_n/WEIGHTS_n pairs from 0 without gaps)",
            ignored.join(", ")
        );
        ctx.warn(element, msg);
    }
}

/// Divides every vertex's weights by their sum over all sets, warning about sums off by more
/// than [`SUM_TOLERANCE`], negative weights and vertices with no weight at all.
fn normalise(ctx: &Ctx, element: &str, sets: &mut [Influences]) {
    let n = sets[0].weights.len();
    let (mut off, mut negative, mut unweighted) = (0usize, 0usize, 0usize);
    let mut worst = 1.0f32;
    for v in 0..n {
        let mut sum = 0.0f32;
        for s in sets.iter_mut() {
            let w = &mut s.weights[v];
            if w.iter().any(|&x| x < 0.0) {
                negative += 1;
                *w = w.map(|x| x.max(0.0));
            }
            // One running sum over all sets, in order: sets split from one sum exactly alike.
            for &x in w.iter() {
                sum += x;
            }
        }
        if sum <= 0.0 {
            unweighted += 1;
            continue;
        }
        if (sum - 1.0).abs() > SUM_TOLERANCE {
            off += 1;
            if (sum - 1.0).abs() > (worst - 1.0).abs() {
                worst = sum;
            }
        }
        if (sum - 1.0).abs() > ROUNDING {
            for s in sets.iter_mut() {
                s.weights[v] = s.weights[v].map(|x| x / sum);
            }
        }
    }
    let influences = sets.len() * 4;
    if off > 0 {
        ctx.warn(
            element,
            format!("{off} vertices had skin weights not summing to 1 over their {influences} influences (worst sum {worst:.3}); normalised"),
        );
    }
    if negative > 0 {
        ctx.warn(element, format!("{negative} vertex influence sets had negative skin weights; set to 0"));
    }
    if unweighted > 0 {
        ctx.warn(element, format!("{unweighted} vertices have no skin weight; they stay at their bind position"));
    }
}
