//! Errors for building and refitting from caller data.

/// What was wrong with the geometry handed to a build or refit.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum BvhError {
    /// A position (or sphere centre/radius) at this index is NaN or infinite.
    #[error("vertex or primitive {index} is not finite (NaN or infinity)")]
    NonFinite {
        /// Index into the caller's position (or sphere) slice.
        index: usize,
    },
    /// A triangle references a vertex past the end of the position slice.
    #[error("triangle {triangle} references vertex {index}, but there are only {vertex_count}")]
    IndexOutOfRange {
        /// Triangle index.
        triangle: usize,
        /// The offending vertex index.
        index: u32,
        /// Length of the position slice.
        vertex_count: usize,
    },
    /// A refit got a different number of positions than the build did.
    #[error("expected {expected} positions, got {got}")]
    CountMismatch {
        /// Count at build time.
        expected: usize,
        /// Count handed in.
        got: usize,
    },
    /// A sphere radius is negative.
    #[error("sphere {index} has a negative radius")]
    NegativeRadius {
        /// Sphere index.
        index: usize,
    },
    /// More primitives than the node encoding can address (2^27 - 1).
    #[error("{count} primitives exceed the limit of {limit}")]
    TooManyPrimitives {
        /// Primitive count handed in.
        count: usize,
        /// The limit.
        limit: usize,
    },
    /// `refit` of a triangle BLAS with sphere data or the reverse.
    #[error("this BLAS holds {actual}, not {requested}")]
    WrongPrimitiveKind {
        /// What the call needed.
        requested: &'static str,
        /// What the BLAS holds.
        actual: &'static str,
    },
    /// A preset name that is not "fast", "balanced" or "high".
    #[error("unknown preset {0:?} (expected fast, balanced or high)")]
    UnknownPreset(String),
}
