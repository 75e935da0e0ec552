//! Playback state: which clip, where in it, how fast, and what happens at
//! the ends. The clips themselves are immutable ([`crate::AnimationSet`]).

/// What happens when playback runs past either end of a clip.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Repeat {
    /// Wrap around: time `duration` is time 0 again.
    #[default]
    Loop,
    /// Stop at the ends (time stays in `[0, duration]`).
    Clamp,
    /// Play forwards, then backwards, then forwards again.
    PingPong,
}

/// Which clips are evaluated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ClipSelection {
    /// One clip by index (an index out of range plays nothing: rest pose).
    One(usize),
    /// Every clip at once, at the same time (for files that split one
    /// motion across clips). Where two clips drive the same property, the
    /// later clip wins.
    All,
    /// The clips whose bits are set (bit k: clip k; only the first [`MAX_MIX_CLIPS`] can be
    /// mixed), all at once as [`ClipSelection::All`] plays them; each can be shifted in time
    /// ([`crate::Animator::set_clip_offset`]). An empty mask plays nothing.
    Mix(u64),
}

/// Clips a [`ClipSelection::Mix`] can name.
pub const MAX_MIX_CLIPS: usize = 64;

impl ClipSelection {
    /// True when clip `k` is among the selected clips of a file with `count` clips.
    #[must_use]
    pub fn includes(self, k: usize, count: usize) -> bool {
        match self {
            ClipSelection::One(i) => i == k && k < count,
            ClipSelection::All => k < count,
            ClipSelection::Mix(mask) => k < count && k < MAX_MIX_CLIPS && mask & (1 << k) != 0,
        }
    }

    /// A [`ClipSelection::Mix`] of `clips` (indices past [`MAX_MIX_CLIPS`] are left out).
    #[must_use]
    pub fn mix(clips: impl IntoIterator<Item = usize>) -> ClipSelection {
        ClipSelection::Mix(clips.into_iter().filter(|&k| k < MAX_MIX_CLIPS).fold(0, |m, k| m | 1 << k))
    }
}

impl Default for ClipSelection {
    fn default() -> Self {
        ClipSelection::One(0)
    }
}

/// Mutable playback state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Player {
    /// The clip(s) played.
    pub clip: ClipSelection,
    /// Playback time in seconds, before [`Repeat`] maps it into the clip.
    /// [`Player::advance`] keeps it within one period so precision does not
    /// degrade over long sessions.
    pub time: f32,
    /// Playback rate (1 = real time; negative plays backwards).
    pub speed: f32,
    /// What happens past the ends of the clip.
    pub repeat: Repeat,
    /// Whether [`Player::advance`] moves time on.
    pub playing: bool,
}

impl Default for Player {
    fn default() -> Self {
        Player { clip: ClipSelection::default(), time: 0.0, speed: 1.0, repeat: Repeat::Loop, playing: true }
    }
}

impl Player {
    /// A playing player for `clip` at time 0, speed 1, looping.
    #[must_use]
    pub fn new(clip: ClipSelection) -> Self {
        Player { clip, ..Default::default() }
    }

    /// Moves time on by `dt * speed` seconds when playing; then wraps it
    /// into one period (Loop: `[0, duration)`, PingPong: `[0, 2 duration)`)
    /// or clamps it (Clamp: `[0, duration]`). A zero or non-finite
    /// `duration` sets time to 0; a non-finite `dt` is ignored.
    pub fn advance(&mut self, dt: f32, duration: f32) {
        if self.playing && dt.is_finite() && self.speed.is_finite() {
            self.time += dt * self.speed;
        }
        self.time = self.wrapped(duration);
    }

    /// Jumps to `t` seconds (mapped like [`Player::advance`]); playing or
    /// paused stays as it was. A non-finite `t` is ignored.
    pub fn scrub(&mut self, t: f32) {
        if t.is_finite() {
            self.time = t;
        }
    }

    /// The time inside the clip, in `[0, duration]`, after [`Repeat`].
    /// 0 for a zero or non-finite duration.
    #[must_use]
    pub fn local_time(&self, duration: f32) -> f32 {
        if !playable(duration, self.time) {
            return 0.0;
        }
        match self.repeat {
            Repeat::Loop => self.time.rem_euclid(duration).min(duration),
            Repeat::Clamp => self.time.clamp(0.0, duration),
            Repeat::PingPong => {
                let p = self.time.rem_euclid(2.0 * duration);
                if p <= duration {
                    p
                } else {
                    2.0 * duration - p
                }
            }
        }
    }

    fn wrapped(&self, duration: f32) -> f32 {
        if !playable(duration, self.time) {
            return 0.0;
        }
        match self.repeat {
            Repeat::Loop => self.time.rem_euclid(duration),
            Repeat::Clamp => self.time.clamp(0.0, duration),
            Repeat::PingPong => self.time.rem_euclid(2.0 * duration),
        }
    }
}

/// True for a positive finite duration and a finite time.
fn playable(duration: f32, time: f32) -> bool {
    duration.is_finite() && duration > 0.0 && time.is_finite()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn loop_clamp_pingpong() {
        let mut p = Player::new(ClipSelection::One(0));
        p.advance(2.5, 2.0);
        assert!((p.local_time(2.0) - 0.5).abs() < 1e-6);
        p.repeat = Repeat::Clamp;
        p.scrub(3.0);
        assert_eq!(p.local_time(2.0), 2.0);
        p.scrub(-1.0);
        assert_eq!(p.local_time(2.0), 0.0);
        p.repeat = Repeat::PingPong;
        p.scrub(3.5);
        assert!((p.local_time(2.0) - 0.5).abs() < 1e-6);
        p.scrub(1.5);
        assert!((p.local_time(2.0) - 1.5).abs() < 1e-6);
        assert_eq!(p.local_time(0.0), 0.0);
    }

    #[test]
    fn speed_pause_and_reverse() {
        let mut p = Player { speed: -0.5, ..Player::default() };
        p.advance(1.0, 4.0);
        assert!((p.local_time(4.0) - 3.5).abs() < 1e-6);
        p.playing = false;
        p.advance(1.0, 4.0);
        assert!((p.local_time(4.0) - 3.5).abs() < 1e-6);
        p.advance(f32::NAN, 4.0);
        assert!((p.time - 3.5).abs() < 1e-6);
    }
}
