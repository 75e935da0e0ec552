//! Import errors: every one names the file, the glTF element and the problem.
//!
//! Messages are self-contained: a [`Problem`] whose cause is another library's error (an
//! [`std::io::Error`], a JSON syntax error, an [`image::ImageError`], a glTF schema error)
//! includes that error's text in its own message and also keeps the typed error as its
//! [`std::error::Error::source`], for callers that inspect it (`io::ErrorKind::NotFound`, ...).
//! A printer of the whole cause chain therefore skips a cause whose text the message already
//! holds, as the `kinema` binary does.

use std::error::Error as StdError;
use std::fmt;

/// Why a file was refused.
#[derive(Debug, thiserror::Error)]
pub enum Problem {
    /// The file (or an external buffer or image it names) could not be read.
    #[error("cannot read file: {what}")]
    Unreadable {
        /// What could not be read and why, for example `No such file or directory (os error 2)`
        /// or `is a directory`; it includes the text of `source` when there is one.
        what: String,
        /// The I/O error, when the operating system gave one.
        #[source]
        source: Option<std::io::Error>,
    },
    /// The bytes are neither GLB nor glTF JSON.
    #[error("not a glTF file: {what}")]
    NotGltf {
        /// What is wrong; it includes the text of `source` when there is one.
        what: String,
        /// The JSON syntax or shape error, when the JSON parser gave one.
        #[source]
        source: Option<gltf::json::Error>,
    },
    /// A GLB container whose header or chunks are cut short.
    #[error("truncated GLB: {0}")]
    TruncatedGlb(String),
    /// A buffer holds fewer bytes than its `byteLength` says.
    #[error("buffer is {actual} bytes but declares byteLength {declared}")]
    BufferTooShort {
        /// The `byteLength` in the file.
        declared: usize,
        /// The bytes there are.
        actual: usize,
    },
    /// An offset, count or index past the end of what it refers to.
    #[error("out of range: {0}")]
    OutOfRange(String),
    /// A NaN or infinite number where a finite one is needed.
    #[error("non-finite value (NaN or infinity): {0}")]
    NonFinite(String),
    /// An extension in `extensionsRequired` that Kinema does not read (the name).
    #[error("required extension {0} is not supported")]
    UnsupportedExtension(String),
    /// An index to an element that does not exist or has the wrong kind.
    #[error("invalid reference: {0}")]
    InvalidReference(String),
    /// Animation key times that are not strictly increasing (or not finite).
    #[error("keyframe times must be strictly increasing: {0}")]
    KeyframeTimes(String),
    /// An animation sampler whose output count does not fit its input count.
    #[error("sampler output has {outputs} values but {inputs} key times need {expected}")]
    SamplerCount {
        /// Key times (input accessor count).
        inputs: usize,
        /// Values (output accessor count).
        outputs: usize,
        /// Values the interpolation needs for `inputs` key times.
        expected: usize,
    },
    /// A node graph that is not a forest (a cycle, or a node with two parents).
    #[error("invalid node hierarchy: {0}")]
    Hierarchy(String),
    /// Over one of the [`crate::ImportOptions`] caps.
    #[error("too large: {0}")]
    TooLarge(String),
    /// An embedded or external image that the image decoder refuses.
    #[error("cannot decode image: {source}")]
    Image {
        /// The decoder's error (its text is in the message).
        #[source]
        source: image::ImageError,
    },
    /// A value the glTF schema check of the `gltf` crate refuses (the element names where).
    #[error("{source}")]
    Schema {
        /// The schema check's verdict (its text is the message).
        #[source]
        source: gltf::json::validation::Error,
    },
    /// Anything else the glTF 2.0 specification rules out.
    #[error("{0}")]
    Invalid(String),
    /// A panic inside the importer or a library it calls, caught at the entry point: a bug,
    /// reported with the panic's message instead of a crash.
    #[error("internal error (a bug in Kinema or a library it uses, please report it): {0}")]
    Internal(String),
}

impl Problem {
    /// [`Problem::Unreadable`] without an I/O error.
    pub(crate) fn unreadable(what: impl Into<String>) -> Self {
        Problem::Unreadable { what: what.into(), source: None }
    }

    /// [`Problem::Unreadable`] for `e`; the message is `prefix` (if any), then `e`'s text.
    pub(crate) fn io(prefix: Option<&str>, e: std::io::Error) -> Self {
        let what = match prefix {
            Some(p) => format!("{p}: {e}"),
            None => e.to_string(),
        };
        Problem::Unreadable { what, source: Some(e) }
    }

    /// [`Problem::NotGltf`] without a parser error.
    pub(crate) fn not_gltf(what: impl Into<String>) -> Self {
        Problem::NotGltf { what: what.into(), source: None }
    }
}

/// A refused import: `file: element: problem`.
#[derive(Debug)]
pub struct ImportError {
    /// The file (or a label for in-memory data).
    pub file: String,
    /// The glTF element, for example `accessors[3]`; empty for the file itself.
    pub element: String,
    /// What is wrong with it.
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

/// The source is the problem's typed cause (an I/O, JSON, image or schema error), not the
/// problem itself: the problem's text is already part of this error's message.
impl StdError for ImportError {
    fn source(&self) -> Option<&(dyn StdError + 'static)> {
        self.problem.source()
    }
}

/// Shorthand inside the importer: an error for an element of the file
/// being imported, filled in with the file name by [`Ctx::err`].
pub(crate) type Res<T> = Result<T, ImportError>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn typed_causes_are_sources_and_messages_are_unchanged() {
        let io = std::io::Error::new(std::io::ErrorKind::NotFound, "gone");
        let e = ImportError::new("a.gltf", "buffers[0]", Problem::io(Some("/x/a.bin"), io));
        assert_eq!(e.to_string(), "a.gltf: buffers[0]: cannot read file: /x/a.bin: gone");
        let source = e.source().and_then(|s| s.downcast_ref::<std::io::Error>());
        assert_eq!(source.map(|s| s.kind()), Some(std::io::ErrorKind::NotFound));
        let plain = ImportError::new("a.gltf", "", Problem::unreadable("is a directory"));
        assert!(plain.source().is_none());
    }
}
