//! Deterministic corruption for robustness tests: a small generator, flipped bits, and what an
//! import of the result did (std and kinema-scene only, so test crates include it with `#[path]`).
#![allow(dead_code)]

use kinema_scene::{import_slice, ImportOptions, Problem};
use std::ops::Range;

/// xorshift64: the same noise on every machine.
pub struct XorShift(u64);

impl XorShift {
    /// A generator from a non-zero seed.
    pub fn new(seed: u64) -> Self {
        Self(seed.max(1))
    }

    /// The next 64 random bits.
    pub fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }

    /// A number in `0..n` (`n > 0`).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

/// Flips between 1 and `max` random bits of `bytes[range]`.
pub fn flip_bits(bytes: &mut [u8], range: Range<usize>, max: usize, rng: &mut XorShift) {
    for _ in 0..1 + rng.below(max) {
        let at = range.start + rng.below(range.len());
        bytes[at] ^= 1 << rng.below(8);
    }
}

/// Imports `bytes` (a GLB or glTF JSON): true when it imported, false when it was refused
/// with an error. A caught panic (`Problem::Internal`) fails the test.
#[track_caller]
pub fn imports(bytes: &[u8]) -> bool {
    match import_slice(bytes, "corrupted.glb", None, &ImportOptions::default()) {
        Ok(_) => true,
        Err(e) => {
            assert!(!matches!(e.problem, Problem::Internal(_)), "a panic was caught: {e}");
            false
        }
    }
}
