//! A rendered frame as the image written out: the film tone-mapped, with the `--overlay`
//! (node boxes, fresh-rebuild comparison, skeletons) drawn over it.

use kinema_trace::overlay::{draw_overlay, OverlayLines, OverlaySpec, OverlayStats};
use kinema_trace::{Animator, Camera, Display, Film, World};

/// An sRGB RGBA8 image, `width * height * 4` bytes.
pub(crate) struct Picture {
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<u8>,
}

/// `film` shown through `display`, with `spec` drawn over it as seen from `camera` at the
/// pose `animator` and `world` are in. Returns the overlay's statistics when it drew one.
pub(crate) fn compose(
    film: &Film,
    display: &Display,
    spec: &OverlaySpec,
    (animator, world, camera): (&Animator, &World, &Camera),
) -> (Picture, Option<OverlayStats>) {
    let (w, h) = (film.width(), film.height());
    let rgba = film.to_rgba8(display);
    if spec.is_empty() {
        return (Picture { width: w, height: h, rgba }, None);
    }
    let skeleton =
        if spec.skeleton { kinema_anim::Skeleton::of_animator(animator) } else { kinema_anim::Skeleton::default() };
    let lines = OverlayLines::gather(world, &skeleton, spec);
    let (rgba, (width, height), stats) = draw_overlay(&lines, spec, world, camera, rgba, (w, h), (w, h));
    (Picture { width, height, rgba }, Some(stats))
}

/// One line on what the overlay drew.
pub(crate) fn describe(spec: &OverlaySpec, s: &OverlayStats) -> String {
    let mut line = format!("overlay {spec}: {} boxes", s.boxes);
    if s.rebuilt_boxes > 0 {
        line += &format!(" and {} of fresh rebuilds", s.rebuilt_boxes);
    }
    if let (Some(median), Some(max)) = (s.median_growth(), s.max_growth()) {
        line += &format!(", growth since build median {median:.2}x, max {max:.2}x");
    }
    if s.without_reference > 0 {
        line += &format!(", {} without a reference (rotated)", s.without_reference);
    }
    if s.truncated {
        line += &format!(" (stopped at {} boxes)", kinema_trace::overlay::MAX_BOXES);
    }
    if s.joints > 0 || spec.skeleton {
        line += &format!(", {} joints, {} bones", s.joints, s.bones);
    }
    line + &format!(
        ", {} pixels drawn, {} depth rays; {:.2} ms gathering, {:.2} ms drawing",
        s.pixels, s.depth_rays, s.gather_ms, s.draw_ms
    )
}
