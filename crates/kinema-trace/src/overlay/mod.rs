//! Overlays drawn over a finished image: the BVH's node boxes (TLAS and every BLAS at a
//! depth, or the leaves) coloured by how much each grew since its tree was built, a fresh
//! rebuild's boxes blended in or side by side, and the skeletons. Lines are depth-tested
//! against the traced hits: behind a surface they are dimmed.
//!
//! Written as a comma-separated list (`kinema render --overlay`, `kinema view --overlay`):
//! `bvh[:DEPTH|leaves]` (TLAS and BLAS boxes; depth 2 when omitted), `tlas[:..]` or
//! `blas[:..]` (one tree kind), `rebuilt:blend|side` (compare with a fresh rebuild of each
//! deforming BLAS), `only:N` (BLAS N's boxes alone), `skeleton`, `nolegend`, or `none`.

mod gather;
mod legend;
mod raster;

pub use gather::{OverlayLines, OverlayStats, MAX_BOXES};
pub use legend::{growth_colour, LEGEND_MIN_SIZE, RED_GROWTH};

use crate::{Camera, World};
use kinema_bvh::NodeLevel;
use legend::{draw_legend, LegendItems};
use raster::{depth_index, depth_map, dot_centre, walk_line, Canvas};
use std::fmt;
use std::str::FromStr;

/// Which trees' boxes to draw.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Trees {
    /// The TLAS's and every BLAS's.
    Both,
    /// The TLAS's alone (world boxes of groups of instances; its leaves are the instances).
    Tlas,
    /// Every BLAS's, under each instance's transform.
    Blas,
}

/// How a fresh rebuild is shown beside the traced trees.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Compare {
    /// Not shown.
    Off,
    /// Its boxes drawn in cyan over the traced trees' on the same image.
    Blend,
    /// The image twice, side by side: the traced trees' boxes on the left, the rebuild's on
    /// the right. Each panel is traced at half the output's width (see
    /// [`OverlaySpec::traced_size`]).
    Side,
}

/// The box part of an overlay.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BoxOverlay {
    /// Which boxes of each tree.
    pub level: NodeLevel,
    /// Which trees.
    pub trees: Trees,
    /// Whether and how a fresh rebuild is shown.
    pub compare: Compare,
    /// Only this BLAS's boxes (an index into [`World::blases`]); the TLAS's are still drawn
    /// unless `trees` is [`Trees::Blas`].
    pub blas: Option<u32>,
}

impl Default for BoxOverlay {
    fn default() -> Self {
        BoxOverlay { level: NodeLevel::Depth(DEFAULT_DEPTH), trees: Trees::Both, compare: Compare::Off, blas: None }
    }
}

/// The depth drawn when `bvh` names none.
pub const DEFAULT_DEPTH: u32 = 2;
/// Deepest level the grammar accepts (an 8-wide tree of 2^27 primitives is 10 deep).
pub const MAX_DEPTH_LEVEL: u32 = 64;

/// What to draw over an image.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct OverlaySpec {
    /// Node boxes, if any.
    pub boxes: Option<BoxOverlay>,
    /// Bones and joints of every skin.
    pub skeleton: bool,
    /// Draw the legend (on panels of at least [`LEGEND_MIN_SIZE`]).
    pub legend: bool,
}

impl Default for OverlaySpec {
    /// Nothing drawn.
    fn default() -> Self {
        OverlaySpec { boxes: None, skeleton: false, legend: true }
    }
}

impl OverlaySpec {
    /// True when there is nothing to draw.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.boxes.is_none() && !self.skeleton
    }

    /// The traced image size that gives an output of `size`: half as wide side by side.
    #[must_use]
    pub fn traced_size(&self, size: (u32, u32)) -> (u32, u32) {
        if self.side_by_side() {
            ((size.0 / 2).max(1), size.1)
        } else {
            size
        }
    }

    /// The size of the image [`draw_overlay`] makes from a trace of [`OverlaySpec::traced_size`]
    /// for `size`: `size` itself, but an even width side by side.
    #[must_use]
    pub fn output_size(&self, size: (u32, u32)) -> (u32, u32) {
        let t = self.traced_size(size);
        if self.side_by_side() {
            (t.0 * 2, t.1)
        } else {
            t
        }
    }

    /// True when the output is two panels side by side.
    #[must_use]
    pub fn side_by_side(&self) -> bool {
        self.boxes.is_some_and(|b| b.compare == Compare::Side)
    }
}

fn parse_level(s: &str) -> Result<NodeLevel, String> {
    if s == "leaves" {
        return Ok(NodeLevel::Leaves);
    }
    match s.parse::<u32>() {
        Ok(d) if d <= MAX_DEPTH_LEVEL => Ok(NodeLevel::Depth(d)),
        _ => Err(format!("box level {s:?} is not a depth 0..={MAX_DEPTH_LEVEL} or `leaves`")),
    }
}

impl FromStr for OverlaySpec {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let mut spec = OverlaySpec::default();
        let mut boxes: Option<BoxOverlay> = None;
        let (mut compare, mut only) = (None, None);
        for item in s.split(',').map(str::trim).filter(|i| !i.is_empty()) {
            let (key, value) = item.split_once(':').map_or((item, None), |(k, v)| (k, Some(v)));
            match (key, value) {
                ("none", None) => {}
                ("skeleton", None) => spec.skeleton = true,
                ("nolegend", None) => spec.legend = false,
                ("bvh" | "tlas" | "blas", level) => {
                    if boxes.is_some() {
                        return Err(format!("{s:?} names boxes twice; give one of bvh, tlas or blas"));
                    }
                    let trees = match key {
                        "tlas" => Trees::Tlas,
                        "blas" => Trees::Blas,
                        _ => Trees::Both,
                    };
                    let level = level.map_or(Ok(NodeLevel::Depth(DEFAULT_DEPTH)), parse_level)?;
                    boxes = Some(BoxOverlay { level, trees, ..BoxOverlay::default() });
                }
                ("rebuilt", Some("blend")) => compare = Some(Compare::Blend),
                ("rebuilt", Some("side")) => compare = Some(Compare::Side),
                ("only", Some(n)) => {
                    only = Some(n.parse::<u32>().map_err(|_| format!("only:{n} is not a BLAS index"))?)
                }
                _ => {
                    return Err(format!(
                        "unknown overlay item {item:?}: expected bvh[:DEPTH|leaves], tlas[:..], blas[:..], \
                         rebuilt:blend|side, only:N, skeleton, nolegend or none"
                    ))
                }
            }
        }
        if let Some(b) = &mut boxes {
            b.compare = compare.unwrap_or(Compare::Off);
            b.blas = only;
        } else if compare.is_some() || only.is_some() {
            return Err(format!("{s:?}: rebuilt: and only: need boxes (bvh, tlas or blas)"));
        }
        spec.boxes = boxes;
        Ok(spec)
    }
}

impl fmt::Display for OverlaySpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut items = Vec::new();
        if let Some(b) = &self.boxes {
            let tree = match b.trees {
                Trees::Both => "bvh",
                Trees::Tlas => "tlas",
                Trees::Blas => "blas",
            };
            items.push(match b.level {
                NodeLevel::Depth(d) => format!("{tree}:{d}"),
                NodeLevel::Leaves => format!("{tree}:leaves"),
            });
            match b.compare {
                Compare::Off => {}
                Compare::Blend => items.push("rebuilt:blend".into()),
                Compare::Side => items.push("rebuilt:side".into()),
            }
            if let Some(n) = b.blas {
                items.push(format!("only:{n}"));
            }
        }
        if self.skeleton {
            items.push("skeleton".into());
        }
        if !self.legend {
            items.push("nolegend".into());
        }
        if items.is_empty() {
            items.push("none".into());
        }
        f.write_str(&items.join(","))
    }
}

/// Most pixels per side of a panel [`draw_overlay`] upscales to.
pub const MAX_PANEL_SIDE: u32 = 8192;

/// Draws `lines` over `rgba` (sRGB RGBA8, `traced` = width x height, traced from `camera`
/// over `world`) at `panel` size per panel (nearest-neighbour upscaled from the trace when
/// larger, so lines and legend stay one display pixel wide; `panel` is clamped to
/// [`MAX_PANEL_SIDE`], and a zero side means the traced size). Returns the image, its
/// width and height: two panels side by side, the traced image in both. Lines are
/// depth-tested against one pinhole ray per traced pixel through `world`. A zero-sized or
/// short `rgba`, or an empty spec, is returned as it is.
#[must_use]
pub fn draw_overlay(
    lines: &OverlayLines,
    spec: &OverlaySpec,
    world: &World,
    camera: &Camera,
    rgba: Vec<u8>,
    traced: (u32, u32),
    panel: (u32, u32),
) -> (Vec<u8>, (u32, u32), OverlayStats) {
    let start = std::time::Instant::now();
    let mut stats = lines.stats.clone();
    let (tw, th) = traced;
    if tw == 0 || th == 0 || rgba.len() < tw as usize * th as usize * 4 || spec.is_empty() {
        return (rgba, traced, stats);
    }
    let side = |p: u32, t: u32| if p == 0 { t } else { p.min(MAX_PANEL_SIDE) };
    let (width, height) = (side(panel.0, tw), side(panel.1, th));
    let panels = if lines.side_by_side { 2 } else { 1 };
    let mut out = upscale(&rgba, traced, (width, height), panels);
    let rays = camera.rays(tw as f32 / th as f32);
    // Trace the depth only where a line or joint lands (often a small part of the image).
    let mut wanted = vec![false; tw as usize * th as usize];
    let mut want = |x: i64, y: i64| {
        if let Some(w) = wanted.get_mut(depth_index(x, y, (width, height), traced)) {
            *w = true;
        }
    };
    for segments in lines.panels.iter().take(panels) {
        for s in segments {
            walk_line(&rays, (width, height), s.a, s.b, |x, y, _| want(x, y));
        }
    }
    for &j in &lines.joints {
        if let Some((x, y)) = dot_centre(&rays, (width, height), j) {
            want(x, y);
        }
    }
    stats.depth_rays = wanted.iter().filter(|&&w| w).count();
    let depth = depth_map(world, &rays, traced, &wanted);
    for (p, segments) in lines.panels.iter().enumerate().take(panels) {
        let mut canvas = Canvas {
            rgba: &mut out,
            stride: width * panels as u32,
            x0: width * p as u32,
            width,
            height,
            depth: &depth,
            depth_size: traced,
            rays: &rays,
            drawn: 0,
        };
        for s in segments {
            canvas.line(s.a, s.b, s.colour);
        }
        for &j in &lines.joints {
            canvas.dot(j, 4, [255, 255, 255]);
        }
        stats.pixels += canvas.drawn;
        if spec.legend {
            let title = (panels == 2).then_some(if p == 0 { "traced trees" } else { "fresh rebuild" });
            // Side by side, the right panel's BLAS boxes are the rebuild's (cyan, no ramp).
            let right = p == 1;
            let items = LegendItems {
                boxes: spec.boxes.is_some_and(|b| !right || b.trees != Trees::Blas),
                no_reference: lines.stats.without_reference > 0,
                rebuilt: spec.boxes.is_some_and(|b| b.compare == Compare::Blend) || right,
                bones: spec.skeleton,
                title,
            };
            draw_legend(&mut canvas, &items);
        }
    }
    stats.draw_ms = kinema_anim::ms_since(start);
    (out, (width * panels as u32, height), stats)
}

/// `rgba` (`from`) resized by nearest neighbour to `to`, repeated `panels` times across.
fn upscale(rgba: &[u8], from: (u32, u32), to: (u32, u32), panels: usize) -> Vec<u8> {
    let (fw, fh) = (from.0 as usize, from.1 as usize);
    let (w, h) = (to.0 as usize, to.1 as usize);
    let mut out = Vec::with_capacity(w * h * 4 * panels);
    let cols: Vec<usize> = (0..w).map(|x| x * fw / w).collect();
    for y in 0..h {
        let src = &rgba[(y * fh / h) * fw * 4..][..fw * 4];
        for _ in 0..panels {
            for &c in &cols {
                out.extend_from_slice(&src[c * 4..c * 4 + 4]);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn specs_parse_and_print_back() {
        for s in
            ["bvh:2", "tlas:leaves", "blas:0,rebuilt:side,only:3", "bvh:5,rebuilt:blend,skeleton", "skeleton,nolegend"]
        {
            let spec: OverlaySpec = s.parse().unwrap();
            assert_eq!(spec.to_string(), s);
        }
        let bare: OverlaySpec = "bvh".parse().unwrap();
        assert_eq!(bare.boxes.unwrap().level, NodeLevel::Depth(DEFAULT_DEPTH));
        assert!("none".parse::<OverlaySpec>().unwrap().is_empty());
        for bad in ["bvh:x", "bvh:65", "bvh,tlas", "rebuilt:side", "only:1", "boxes", "skeleton:3", "rebuilt:wipe"] {
            assert!(bad.parse::<OverlaySpec>().is_err(), "{bad} parsed");
        }
        let side: OverlaySpec = "bvh:leaves,rebuilt:side".parse().unwrap();
        assert_eq!(
            (side.traced_size((640, 360)), "bvh".parse::<OverlaySpec>().unwrap().traced_size((640, 360))),
            ((320, 360), (640, 360))
        );
    }
}
