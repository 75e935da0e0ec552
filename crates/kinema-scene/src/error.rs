//! Import errors: every one names the file, the glTF element and the problem.

use std::fmt;

/// Why a file was refused.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Problem {
    #[error("cannot read file: {0}")]
    Unreadable(String),
    #[error("not a glTF file: {0}")]
    NotGltf(String),
    #[error("truncated GLB: {0}")]
    TruncatedGlb(String),
    #[error("buffer is {actual} bytes but declares byteLength {declared}")]
    BufferTooShort { declared: usize, actual: usize },
    #[error("out of range: {0}")]
    OutOfRange(String),
    #[error("non-finite value (NaN or infinity): {0}")]
    NonFinite(String),
    #[error("required extension {0} is not supported")]
    UnsupportedExtension(String),
    #[error("invalid reference: {0}")]
    InvalidReference(String),
    #[error("keyframe times must be strictly increasing: {0}")]
    KeyframeTimes(String),
    #[error("sampler output has {outputs} values but {inputs} key times need {expected}")]
    SamplerCount { inputs: usize, outputs: usize, expected: usize },
    #[error("invalid node hierarchy: {0}")]
    Hierarchy(String),
    #[error("too large: {0}")]
    TooLarge(String),
    #[error("{0}")]
    Invalid(String),
    /// A panic inside the importer or a library it calls, caught at the entry point: a bug,
    /// reported with the panic's message instead of a crash.
    #[error("internal error (a bug in Kinema or a library it uses, please report it): {0}")]
    Internal(String),
}

/// A refused import: `file: element: problem`.
#[derive(Clone, Debug, PartialEq)]
pub struct ImportError {
    /// The file (or a label for in-memory data).
    pub file: String,
    /// The glTF element, for example `accessors[3]`; empty for the file itself.
    pub element: String,
    pub problem: Problem,
}

impl ImportError {
    /// Builds an error for `element` of `file`.
    #[must_use]
    pub fn new(file: &str, element: impl Into<String>, problem: Problem) -> Self {
        ImportError { file: file.to_string(), element: element.into(), problem }
    }
}

impl fmt::Display for ImportError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.element.is_empty() {
            write!(f, "{}: {}", self.file, self.problem)
        } else {
            write!(f, "{}: {}: {}", self.file, self.element, self.problem)
        }
    }
}

impl std::error::Error for ImportError {}

/// Shorthand inside the importer: an error for an element of the file
/// being imported, filled in with the file name by [`Ctx::err`].
pub(crate) type Res<T> = Result<T, ImportError>;
