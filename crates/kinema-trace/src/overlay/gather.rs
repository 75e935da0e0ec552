//! What an overlay draws, in world space: the edges of the chosen node boxes of the TLAS and
//! of every instance's BLAS (under the instance's transform), coloured by growth, a fresh
//! rebuild's boxes to compare with, and the skeletons' bones and joints.

use super::legend::{growth_colour, REBUILT_COLOUR};
use super::{BoxOverlay, Compare, OverlaySpec, Trees};
use crate::world::BlasKind;
use crate::World;
use glam::{Affine3A, Vec3};
use kinema_anim::Skeleton;
use kinema_bvh::{Aabb, NodeBox};

/// Most boxes one overlay draws (every instance of a BLAS counts); past it the rest are
/// skipped and [`OverlayStats::truncated`] is set.
pub const MAX_BOXES: usize = 250_000;

/// One line to draw, world space, sRGB colour.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Segment {
    pub a: Vec3,
    pub b: Vec3,
    pub colour: [u8; 3],
}

/// What an overlay drew, for the report and the tests.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct OverlayStats {
    /// Boxes of the traced trees drawn (each instance's copy of a BLAS box counts).
    pub boxes: usize,
    /// Boxes of fresh rebuilds drawn (compare modes).
    pub rebuilt_boxes: usize,
    /// Growth of the traced boxes drawn (area now / area after the build), sorted; boxes
    /// without a reference are not in it.
    pub growth: Vec<f32>,
    /// Traced boxes drawn without a growth reference (rotated trees).
    pub without_reference: usize,
    /// [`MAX_BOXES`] was reached.
    pub truncated: bool,
    /// Joints drawn.
    pub joints: usize,
    /// Bones drawn.
    pub bones: usize,
    /// Pixels written (solid or dimmed; a pixel two lines cross counts twice). Set by the draw.
    pub pixels: usize,
    /// Depth rays the draw traced (one per traced pixel a line or joint lands on).
    pub depth_rays: usize,
    /// Wall time of [`OverlayLines::gather`] (boxes, fresh rebuilds, bones), ms.
    pub gather_ms: f64,
    /// Wall time of [`crate::overlay::draw_overlay`] (depth rays, lines, legend), ms.
    pub draw_ms: f64,
}

impl OverlayStats {
    /// Median growth of the traced boxes drawn, if any had a reference.
    #[must_use]
    pub fn median_growth(&self) -> Option<f32> {
        self.growth.get(self.growth.len() / 2).copied()
    }

    /// Largest growth of the traced boxes drawn.
    #[must_use]
    pub fn max_growth(&self) -> Option<f32> {
        self.growth.last().copied()
    }
}

/// An overlay's geometry at one pose, ready to be drawn from any camera.
#[derive(Clone, Debug, Default)]
pub struct OverlayLines {
    /// Left (or only) panel, right panel (side-by-side comparison only).
    pub(crate) panels: [Vec<Segment>; 2],
    pub(crate) joints: Vec<Vec3>,
    /// Draw as two panels side by side.
    pub(crate) side_by_side: bool,
    pub(crate) stats: OverlayStats,
}

impl OverlayLines {
    /// The overlay `spec` of `world` at its current pose, with `skeleton`'s bones when the
    /// spec asks for them. Building fresh rebuilds for a comparison costs one BLAS build per
    /// deforming mesh.
    #[must_use]
    pub fn gather(world: &World, skeleton: &Skeleton, spec: &OverlaySpec) -> OverlayLines {
        let start = std::time::Instant::now();
        let mut out = OverlayLines::default();
        if let Some(boxes) = &spec.boxes {
            out.side_by_side = boxes.compare == Compare::Side;
            out.add_boxes(world, boxes);
        }
        if spec.skeleton {
            for panel in 0..if out.side_by_side { 2 } else { 1 } {
                let bones = skeleton.bones.iter().map(|&[a, b]| Segment { a, b, colour: BONE_COLOUR });
                out.panels[panel].extend(bones);
            }
            out.joints.clone_from(&skeleton.joints);
            out.stats.joints = skeleton.joints.len();
            out.stats.bones = skeleton.bones.len();
        }
        out.stats.growth.sort_by(f32::total_cmp);
        out.stats.gather_ms = kinema_anim::ms_since(start);
        out
    }

    /// What was gathered (pixels are counted when drawn).
    #[must_use]
    pub fn stats(&self) -> &OverlayStats {
        &self.stats
    }

    fn add_boxes(&mut self, world: &World, spec: &BoxOverlay) {
        let both_panels = if self.side_by_side { 2 } else { 1 };
        if spec.trees != Trees::Blas {
            for b in world.tlas().node_boxes(spec.level) {
                for panel in 0..both_panels {
                    self.push_box(panel, Affine3A::IDENTITY, &b, growth_colour(b.growth));
                }
                self.count(&b);
            }
        }
        if spec.trees == Trees::Tlas {
            return;
        }
        let fresh = spec.compare != Compare::Off;
        let mut per_blas: Vec<Option<(Vec<NodeBox>, Vec<NodeBox>)>> = vec![None; world.blases.len()];
        for inst in &world.instances {
            let i = inst.blas as usize;
            if spec.blas.is_some_and(|only| only as usize != i) {
                continue;
            }
            let Some(slot) = per_blas.get_mut(i) else { continue };
            let (traced, rebuilt) = slot.get_or_insert_with(|| boxes_of(world, i, spec, fresh));
            for b in traced.iter() {
                if self.stats.boxes + self.stats.rebuilt_boxes >= MAX_BOXES {
                    self.stats.truncated = true;
                    return;
                }
                self.push_box(0, inst.world_from_object, b, growth_colour(b.growth));
                self.count(b);
            }
            let panel = if self.side_by_side { 1 } else { 0 };
            for b in rebuilt.iter() {
                self.push_box(panel, inst.world_from_object, b, REBUILT_COLOUR);
                self.stats.rebuilt_boxes += 1;
            }
        }
    }

    fn count(&mut self, b: &NodeBox) {
        self.stats.boxes += 1;
        match b.growth {
            Some(g) => self.stats.growth.push(g),
            None => self.stats.without_reference += 1,
        }
    }

    fn push_box(&mut self, panel: usize, m: Affine3A, b: &NodeBox, colour: [u8; 3]) {
        let c = corners(m, &b.bounds);
        for i in 0..8 {
            for bit in [1, 2, 4] {
                if i & bit == 0 {
                    self.panels[panel].push(Segment { a: c[i], b: c[i | bit], colour });
                }
            }
        }
    }
}

/// Bones' colour (magenta); joints are white squares.
pub(crate) const BONE_COLOUR: [u8; 3] = [235, 80, 230];

/// The eight corners of `b` under `m`; corner `i` takes max x for bit 0, y for bit 1, z for
/// bit 2.
fn corners(m: Affine3A, b: &Aabb) -> [Vec3; 8] {
    std::array::from_fn(|i| {
        let pick = |bit: usize, lo: f32, hi: f32| if i & bit != 0 { hi } else { lo };
        m.transform_point3(Vec3::new(pick(1, b.min.x, b.max.x), pick(2, b.min.y, b.max.y), pick(4, b.min.z, b.max.z)))
    })
}

/// BLAS `i`'s boxes at the spec's level, and (when `fresh`) a fresh rebuild's. Only a
/// deforming mesh's tree can differ from a rebuild of it: the others are their own rebuild.
fn boxes_of(world: &World, i: usize, spec: &BoxOverlay, fresh: bool) -> (Vec<NodeBox>, Vec<NodeBox>) {
    let Some(blas) = world.blases.get(i) else { return Default::default() };
    let traced = blas.node_boxes(spec.level);
    if !fresh {
        return (traced, Vec::new());
    }
    let deforming = world.meta.get(i).is_some_and(|m| matches!(m.kind, BlasKind::Mesh { deform: Some(_), .. }));
    let rebuilt = match deforming.then(|| blas.fresh_rebuild()) {
        Some(Ok(b)) => b.node_boxes(spec.level),
        _ => traced.clone(),
    };
    (traced, rebuilt)
}
